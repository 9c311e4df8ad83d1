// The exact-mode batch kernel (issue 12) and its launcher; the decision itself lives in
// exact_model.h (shared with the CPU-side tests), the SAT in collision/narrow_phase/sat.h.
//
// One warp per configuration: the lanes compute the joints' local transforms (sincos in
// parallel), lane 0 chains them, the first lanes build the link boxes (double, float, bounds) in
// shared memory. Then the warp walks the pairs in the CPU checker's order, (link, obstacle)
// link-major, then the self pairs of I, 32 at a time, one pair per lane: the first chunk with a
// colliding pair ends the configuration, and its lowest colliding lane is the CPU's first pair.
#include <cuda_runtime.h>

#include <string>

#include "cuda_check.h"
#include "exact_launch.h"

namespace manipcd::gpu::detail {

namespace {

/// chainLocalPoses by the warp: X[i] = X[parent] X[i] for every step, parents first; lane k < 12
/// computes entry k of the 3x4 result (R row-major, then t: Pose's layout), reading both factors
/// before any lane writes.
__device__ inline void chainLocalPosesWarp(const ChainModel& m, Pose* X, int lane) {
  const int r = lane < 9 ? lane / 3 : lane - 9, c = lane % 3;
  for (int i = 0; i < m.num_steps; ++i) {
    const int p = m.steps[i].parent;
    const Pose& A = p < 0 ? m.X_WB : X[p];
    double v = 0.0;
    if (lane < 9)
      v = A.R[3 * r] * X[i].R[c] + A.R[3 * r + 1] * X[i].R[3 + c] + A.R[3 * r + 2] * X[i].R[6 + c];
    else if (lane < 12)
      v = A.R[3 * r] * X[i].t[0] + A.R[3 * r + 1] * X[i].t[1] + A.R[3 * r + 2] * X[i].t[2] + A.t[r];
    __syncwarp();
    if (lane < 12) reinterpret_cast<double*>(&X[i])[lane] = v;
    __syncwarp();
  }
}

/// Shared memory of one warp: poses, then the link boxes (8-byte aligned throughout).
__host__ __device__ constexpr int exactBytesPerWarp(int num_boxes, int num_steps) {
  return (num_steps * static_cast<int>(sizeof(Pose)) + num_boxes * static_cast<int>(sizeof(ExactLinkBox)) + 15) /
         16 * 16;
}

template <int kMinBlocks, bool kWarpChain>
__global__ void __launch_bounds__(kExactWarps * 32, kMinBlocks)
    exactBatchKernel(const __grid_constant__ ExactLaunch a, const __grid_constant__ DeviceExactScene s) {
  extern __shared__ float4 smem4[];
  const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;
  const int cfg = blockIdx.x * kExactWarps + warp;
  if (cfg >= a.num_configs) return;  // warp-uniform; no block-wide barrier follows
  const ChainModel& m = *a.model;
  const int S = a.num_boxes;
  char* mine = reinterpret_cast<char*>(smem4) + warp * exactBytesPerWarp(S, a.num_steps);
  Pose* X_WL = reinterpret_cast<Pose*>(mine);
  ExactLinkBox* boxes = reinterpret_cast<ExactLinkBox*>(X_WL + a.num_steps);

  const long long row = static_cast<long long>(cfg) * a.num_dof;
  if (a.q_f32) {
    for (int i = lane; i < a.num_steps; i += 32) X_WL[i] = localStepPose(m, i, a.q_f32 + row);
  } else {
    for (int i = lane; i < a.num_steps; i += 32) X_WL[i] = localStepPose(m, i, a.q + row);
  }
  __syncwarp();
  if constexpr (kWarpChain) {
    chainLocalPosesWarp(m, X_WL, lane);
  } else {
    if (lane == 0) chainLocalPoses(m, X_WL);
    __syncwarp();
  }
  for (int b = lane; b < S; b += 32) makeExactLinkBox(worldBox(m, b, X_WL[m.box_link[b]], a.margin), boxes[b]);
  __syncwarp();

  const int O = s.num_obstacles;
  const int env = S * O;
  const int total = env + (a.self_collision ? a.num_pairs : 0);
  std::uint64_t key = kNoHit;
  for (int i0 = 0; i0 < total; i0 += 32) {
    const int i = i0 + lane;
    ExactPair r;
    if (i < env) {
      const int b = i / O, o = i - (i / O) * O;
      r = decideExactObstacle(boxes[b], s.obstacles[o], s.f, s.d);
    } else if (i < total) {
      const int p = i - env;
      r = decideExactSelf(boxes[m.pair_a[p]], boxes[m.pair_b[p]]);
    }
    const unsigned dbl = __ballot_sync(0xffffffffu, r.used_double);
    if (lane == 0 && dbl != 0u) atomicAdd(a.double_passes, static_cast<unsigned long long>(__popc(dbl)));
    const unsigned hit = __ballot_sync(0xffffffffu, r.hit);
    if (hit != 0u) {
      key = (static_cast<std::uint64_t>(i0 + __ffs(hit) - 1) << 32) | 0xffffffffu;
      break;
    }
  }
  if (lane == 0) {
    if (a.keys) a.keys[cfg] = key;
    if (a.verdicts) a.verdicts[cfg] = key != kNoHit ? 1 : 0;
  }
}

}  // namespace

void launchExactBatch(const ExactLaunch& a, const DeviceExactScene& s, cudaStream_t stream) {
  auto bad = [](const std::string& why) { throw GpuError(cudaErrorInvalidValue, "launchExactBatch: " + why); };
  if (!a.model || !a.double_passes) bad("model and double_passes must be device pointers");
  if ((a.q == nullptr) == (a.q_f32 == nullptr)) bad("exactly one of q and q_f32 must be set");
  if (!a.keys && !a.verdicts) bad("keys, verdicts or both must be set");
  if (a.num_configs <= 0) bad("num_configs must be > 0");
  if (a.num_dof < 0 || a.num_dof > kMaxDof) bad("num_dof out of range");
  if (a.num_boxes <= 0 || a.num_boxes > kMaxBoxes) bad("num_boxes out of range");
  if (a.num_steps <= 0 || a.num_steps > kMaxLinks) bad("num_steps out of range");
  if (a.num_pairs < 0 || a.num_pairs > kMaxPairs) bad("num_pairs out of range");
  if (s.num_obstacles < 0 || (s.num_obstacles > 0 && !s.obstacles)) bad("obstacles missing");
  if ((s.f.nv + s.f.nf + s.f.ne > 0) && (!s.f.data || !s.d.data)) bad("convex arrays missing");
  // Pair codes live in the key's high 32 bits.
  if (static_cast<long long>(a.num_boxes) * s.num_obstacles + a.num_pairs >= (1ll << 31)) bad("too many pairs");
  const int shared = kExactWarps * exactBytesPerWarp(a.num_boxes, a.num_steps);
  if (shared > 48 * 1024)
    bad("one block's poses and boxes need " + std::to_string(shared) +
        " bytes of shared memory, over 48 KB; lower kMaxBoxes or kMaxLinks");
  const unsigned blocks = static_cast<unsigned>((a.num_configs + kExactWarps - 1) / kExactWarps);
  auto launch = [&](auto kernel) { kernel<<<blocks, kExactWarps * 32, shared, stream>>>(a, s); };
  switch (a.min_blocks * 2 + (a.warp_chain ? 1 : 0)) {
    case 2: launch(exactBatchKernel<1, false>); break;
    case 3: launch(exactBatchKernel<1, true>); break;
    case 6: launch(exactBatchKernel<3, false>); break;
    case 7: launch(exactBatchKernel<3, true>); break;
    case 8: launch(exactBatchKernel<4, false>); break;
    case 9: launch(exactBatchKernel<4, true>); break;
    default: bad("min_blocks must be one of kExactMinBlocksVariants");
  }
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
