// parallelChunks: every index exactly once in the documented chunks, errors rethrown after every
// chunk ran, and nested and concurrent calls that finish although the pool is busy.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "manipcd/core/parallel.h"

namespace manipcd {
namespace {

TEST(ParallelChunks, EveryIndexOnceInTheDocumentedChunks) {
  for (std::size_t n : {1u, 2u, 7u, 1000u, 100003u})
    for (int parts : {0, 1, 2, 3, 8, 64}) {
      std::vector<std::atomic<int>> seen(n);
      std::atomic<int> chunks{0};
      std::atomic<bool> bounds_ok{true};
      const std::size_t p = std::min<std::size_t>(parts > 0 ? parts : hardwareThreads(), n);
      parallelChunks(n, parts, [&](std::size_t lo, std::size_t hi) {
        ++chunks;
        // lo must be the start of some chunk k, hi its end.
        bool found = false;
        for (std::size_t k = 0; k < p; ++k) found |= n * k / p == lo && n * (k + 1) / p == hi;
        if (!found) bounds_ok = false;
        for (std::size_t i = lo; i < hi; ++i) ++seen[i];
      });
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << "n " << n << " parts " << parts;
      EXPECT_TRUE(bounds_ok) << "n " << n << " parts " << parts;
      EXPECT_EQ(static_cast<std::size_t>(chunks), p);
    }
  int calls = 0;
  parallelChunks(0, 4, [&](std::size_t, std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelChunks, RethrowsAfterEveryChunkRan) {
  std::atomic<int> ran{0};
  EXPECT_THROW(parallelChunks(16, 16,
                              [&](std::size_t lo, std::size_t) {
                                ++ran;
                                if (lo % 4 == 1) throw std::runtime_error("chunk");
                              }),
               std::runtime_error);
  EXPECT_EQ(ran, 16);
}

TEST(ParallelChunks, NestedAndConcurrentCallsFinish) {
  // Every pool thread busy in an outer call that itself splits: the inner calls must still
  // finish (their callers take their own chunks), from several threads at once.
  std::atomic<long> sum{0};
  auto outer = [&] {
    parallelChunks(8, 8, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t k = lo; k < hi; ++k)
        parallelChunks(100, 4, [&](std::size_t a, std::size_t b) {
          sum += static_cast<long>(b - a);
        });
    });
  };
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) callers.emplace_back(outer);
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(sum, 3L * 8 * 100);
}

}  // namespace
}  // namespace manipcd
