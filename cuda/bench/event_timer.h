// The benchmark's one device-time loop: CUDA events around each launch, on one stream.
#pragma once

#include <cuda_runtime_api.h>

#include <vector>

#include "cuda_check.h"
#include "device_buffer.h"

namespace manipcd::gpu::bench {

/// Device milliseconds of `reps` calls of launch() on stream s (null: the legacy default
/// stream), each between two events, after `warmup` untimed calls. before() enqueues what a
/// launch needs (a reset of its outputs, say) ahead of it, outside the events.
template <class Before, class Launch>
std::vector<double> eventTimesMs(cudaStream_t s, int warmup, int reps, Before&& before, Launch&& launch) {
  detail::Event e0, e1;
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(reps));
  for (int r = 0; r < warmup + reps; ++r) {
    before();
    MANIPCD_CUDA_CHECK(cudaEventRecord(e0.get(), s));
    launch();
    MANIPCD_CUDA_CHECK(cudaGetLastError());
    MANIPCD_CUDA_CHECK(cudaEventRecord(e1.get(), s));
    MANIPCD_CUDA_CHECK(cudaEventSynchronize(e1.get()));
    float t = 0;
    MANIPCD_CUDA_CHECK(cudaEventElapsedTime(&t, e0.get(), e1.get()));
    if (r >= warmup) ms.push_back(t);
  }
  return ms;
}

template <class Launch>
std::vector<double> eventTimesMs(cudaStream_t s, int warmup, int reps, Launch&& launch) {
  return eventTimesMs(s, warmup, reps, [] {}, launch);
}

}  // namespace manipcd::gpu::bench
