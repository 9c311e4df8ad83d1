#include "manipcd/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace manipcd {

std::size_t hardwareThreads() {
  // glibc answers from sysfs, about 10 us a call, which a small batch would pay each time.
  static const std::size_t n = std::max(1u, std::thread::hardware_concurrency());
  return n;
}

namespace {

// One parallelChunks call: its chunks are taken by index, by the caller and by pool threads.
struct Job {
  std::size_t n = 0, parts = 0;
  const std::function<void(std::size_t, std::size_t)>* fn = nullptr;
  std::atomic<std::size_t> next{0};  // the next chunk to take
  std::size_t done = 0;              // chunks finished (under the pool's mutex)
  std::exception_ptr error;          // the first one (under the pool's mutex)
  std::condition_variable finished;

  // Runs chunk k; returns false when there was none left.
  bool runOne(std::mutex& m) {
    const std::size_t k = next.fetch_add(1);
    if (k >= parts) return false;
    std::exception_ptr e;
    try {
      (*fn)(n * k / parts, n * (k + 1) / parts);
    } catch (...) {
      e = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(m);
    if (e && !error) error = e;
    if (++done == parts) finished.notify_all();
    return true;
  }
};

class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  void run(std::size_t n, std::size_t parts,
           const std::function<void(std::size_t, std::size_t)>& fn) {
    auto job = std::make_shared<Job>();
    job->n = n;
    job->parts = parts;
    job->fn = &fn;
    {
      std::lock_guard<std::mutex> lock(m_);
      grow(parts - 1);
      jobs_.push_back(job);
    }
    wake_.notify_all();
    while (job->runOne(m_)) {
    }
    std::unique_lock<std::mutex> lock(m_);
    // No chunk is left to take: drop the job from the queue if no pool thread has yet.
    const auto it = std::find(jobs_.begin(), jobs_.end(), job);
    if (it != jobs_.end()) jobs_.erase(it);
    job->finished.wait(lock, [&] { return job->done == job->parts; });
    if (job->error) std::rethrow_exception(job->error);
  }

  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  // At least `want` pool threads (under m_): a call for more parts than ever before adds some.
  void grow(std::size_t want) {
    while (threads_.size() < want) threads_.emplace_back([this] { work(); });
  }

  void work() {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      std::shared_ptr<Job> job = jobs_.front();
      lock.unlock();
      while (job->runOne(m_)) {
      }
      lock.lock();
      // Exhausted: off the queue (unless the caller or another thread removed it already).
      const auto it = std::find(jobs_.begin(), jobs_.end(), job);
      if (it != jobs_.end()) jobs_.erase(it);
    }
  }

  std::mutex m_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Job>> jobs_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
};

}  // namespace

void parallelChunks(std::size_t n, int parts,
                    const std::function<void(std::size_t lo, std::size_t hi)>& fn) {
  if (n == 0) return;
  std::size_t p = parts > 0 ? static_cast<std::size_t>(parts) : hardwareThreads();
  p = std::min(p, n);
  if (p <= 1) {
    fn(0, n);
    return;
  }
  Pool::instance().run(n, p, fn);
}

}  // namespace manipcd
