// RAII owners for device memory, pinned host memory, streams, events and graphs. No managed
// memory anywhere (the device README: it can hang a shared GPU). Releases in destructors are not
// checked: a destructor cannot throw, and a failed free leaves nothing to recover.
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <utility>

#include "cuda_check.h"

namespace manipcd::gpu::detail {

template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(std::size_t n) { resize(n); }
  ~DeviceBuffer() { release(); }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  DeviceBuffer(DeviceBuffer&& o) noexcept : ptr_(std::exchange(o.ptr_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  DeviceBuffer& operator=(DeviceBuffer&& o) noexcept {
    if (this != &o) {
      release();
      ptr_ = std::exchange(o.ptr_, nullptr);
      n_ = std::exchange(o.n_, 0);
    }
    return *this;
  }

  /// Reallocates (contents are lost) when n differs from the current size.
  void resize(std::size_t n) {
    if (n == n_) return;
    release();
    if (n > 0) MANIPCD_CUDA_CHECK(cudaMalloc(reinterpret_cast<void**>(&ptr_), n * sizeof(T)));
    n_ = n;
  }
  T* get() const { return ptr_; }
  std::size_t size() const { return n_; }
  std::size_t bytes() const { return n_ * sizeof(T); }

 private:
  void release() {
    if (ptr_) cudaFree(ptr_);
    ptr_ = nullptr;
    n_ = 0;
  }
  T* ptr_ = nullptr;
  std::size_t n_ = 0;
};

/// Copies src into dst (synchronously), first growing dst to src.size() + slack when it is
/// smaller (a grown buffer's old contents are lost: they are overwritten here anyway). The one
/// upload of a host vector for the checkers, the distance query and the benchmark.
template <typename T, typename V>
void uploadVector(DeviceBuffer<T>& dst, const V& src, std::size_t slack = 0) {
  if (dst.size() < src.size()) dst.resize(src.size() + slack);
  if (!src.empty())
    MANIPCD_CUDA_CHECK(cudaMemcpy(dst.get(), src.data(), src.size() * sizeof(T), cudaMemcpyHostToDevice));
}

/// Page-locked host memory, mapped into the device address space so kernels can write results
/// straight into it (no copy back for small outputs).
template <typename T>
class PinnedBuffer {
 public:
  PinnedBuffer() = default;
  explicit PinnedBuffer(std::size_t n) { resize(n); }
  ~PinnedBuffer() { release(); }
  PinnedBuffer(const PinnedBuffer&) = delete;
  PinnedBuffer& operator=(const PinnedBuffer&) = delete;
  PinnedBuffer(PinnedBuffer&& o) noexcept : ptr_(std::exchange(o.ptr_, nullptr)), n_(std::exchange(o.n_, 0)) {}

  void resize(std::size_t n) {
    if (n == n_) return;
    release();
    if (n > 0)
      MANIPCD_CUDA_CHECK(cudaHostAlloc(reinterpret_cast<void**>(&ptr_), n * sizeof(T), cudaHostAllocMapped));
    n_ = n;
  }
  T* get() const { return ptr_; }
  /// The device-side address of the same memory.
  T* device() const {
    T* d = nullptr;
    if (ptr_) MANIPCD_CUDA_CHECK(cudaHostGetDevicePointer(reinterpret_cast<void**>(&d), ptr_, 0));
    return d;
  }
  std::size_t size() const { return n_; }

 private:
  void release() {
    if (ptr_) cudaFreeHost(ptr_);
    ptr_ = nullptr;
    n_ = 0;
  }
  T* ptr_ = nullptr;
  std::size_t n_ = 0;
};

class Stream {
 public:
  Stream() { MANIPCD_CUDA_CHECK(cudaStreamCreateWithFlags(&s_, cudaStreamNonBlocking)); }
  ~Stream() {
    if (s_) cudaStreamDestroy(s_);
  }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  cudaStream_t get() const { return s_; }
  void sync() const { MANIPCD_CUDA_CHECK(cudaStreamSynchronize(s_)); }

 private:
  cudaStream_t s_ = nullptr;
};

class Event {
 public:
  /// cudaEventDisableTiming for events that only order work (cheaper to record and wait on).
  explicit Event(unsigned flags = cudaEventDefault) { MANIPCD_CUDA_CHECK(cudaEventCreateWithFlags(&e_, flags)); }
  ~Event() {
    if (e_) cudaEventDestroy(e_);
  }
  Event(const Event&) = delete;
  Event& operator=(const Event&) = delete;
  cudaEvent_t get() const { return e_; }

 private:
  cudaEvent_t e_ = nullptr;
};

/// An instantiated graph (captured once, replayed per query).
class GraphExec {
 public:
  GraphExec() = default;
  ~GraphExec() { reset(); }
  GraphExec(const GraphExec&) = delete;
  GraphExec& operator=(const GraphExec&) = delete;
  void reset() {
    if (exec_) cudaGraphExecDestroy(exec_);
    if (graph_) cudaGraphDestroy(graph_);
    exec_ = nullptr;
    graph_ = nullptr;
  }
  /// Takes ownership of a captured graph and instantiates it.
  void adopt(cudaGraph_t g) {
    reset();
    graph_ = g;
    MANIPCD_CUDA_CHECK(cudaGraphInstantiate(&exec_, graph_, 0));
  }
  /// Captures what `enqueue(s)` puts on stream s (thread-local capture mode) and adopts it. When
  /// enqueue throws, the capture is ended and discarded, so the stream is usable again.
  template <class Enqueue>
  void capture(cudaStream_t s, Enqueue&& enqueue) {
    MANIPCD_CUDA_CHECK(cudaStreamBeginCapture(s, cudaStreamCaptureModeThreadLocal));
    try {
      enqueue(s);
    } catch (...) {
      cudaGraph_t g = nullptr;
      cudaStreamEndCapture(s, &g);
      if (g) cudaGraphDestroy(g);
      throw;
    }
    cudaGraph_t g = nullptr;
    MANIPCD_CUDA_CHECK(cudaStreamEndCapture(s, &g));
    adopt(g);
  }
  bool valid() const { return exec_ != nullptr; }
  void launch(cudaStream_t s) const { MANIPCD_CUDA_CHECK(cudaGraphLaunch(exec_, s)); }

 private:
  cudaGraph_t graph_ = nullptr;
  cudaGraphExec_t exec_ = nullptr;
};

}  // namespace manipcd::gpu::detail
