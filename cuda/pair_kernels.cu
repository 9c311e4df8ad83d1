// Candidate kernel of PointSetQuery: one block row per (box, point range) item, one thread per
// point, accepted points appended to a compacted list with one atomic per warp.
#include <cuda_runtime.h>

#include <string>

#include "cuda_check.h"
#include "pair_launch.h"
#include "point_test.cuh"

namespace manipcd::gpu::detail {

namespace {

constexpr int kThreads = 256;

__global__ void __launch_bounds__(kThreads)
    candidateKernel(const __grid_constant__ CandidateLaunch a) {
  const PairItem& it = a.items[blockIdx.y];
  const int count = it.count;
  const int local = blockIdx.x * kThreads + threadIdx.x;
  // Whole blocks past the range leave together; inside a block every lane reaches the ballot.
  if (static_cast<int>(blockIdx.x) * kThreads >= count) return;
  bool hit = false;
  if (local < count) {
    const int p = it.begin + local;
    hit = scaledNorm(it.r0, it.r1, it.r2, __ldg(a.x + p), __ldg(a.y + p), __ldg(a.z + p)) <= kCandidateAccept;
  }
  const unsigned mask = __ballot_sync(0xffffffffu, hit);
  if (mask == 0u) return;
  const int lane = threadIdx.x & 31;
  unsigned base = 0;
  if (lane == 0) base = atomicAdd(a.count, static_cast<unsigned>(__popc(mask)));
  base = __shfl_sync(0xffffffffu, base, 0);
  if (hit) {
    const unsigned idx = base + static_cast<unsigned>(__popc(mask & ((1u << lane) - 1u)));
    if (idx < a.capacity) a.out[idx] = make_uint2(blockIdx.y, static_cast<unsigned>(local));
  }
}

}  // namespace

void launchCandidates(const CandidateLaunch& a, cudaStream_t stream) {
  auto bad = [](const std::string& why) { throw GpuError(cudaErrorInvalidValue, "launchCandidates: " + why); };
  if (a.num_items <= 0 || a.max_count <= 0) bad("nothing to test");
  if (a.num_items > 65535) bad("more than 65535 items in one launch");
  if (!a.items || !a.x || !a.y || !a.z || !a.count || (!a.out && a.capacity > 0)) bad("null array");
  const dim3 grid(static_cast<unsigned>((a.max_count + kThreads - 1) / kThreads), static_cast<unsigned>(a.num_items));
  candidateKernel<<<grid, kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
