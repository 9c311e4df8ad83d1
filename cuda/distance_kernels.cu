// Batched signed distances, link boxes against every obstacle sample (math of
// collision/distance.h, in float). Two kernels:
//   fkBoxes        one thread per configuration: forward kinematics in double (chain_math.h),
//                  each link box into its float row form (rows computed in double, then rounded)
//   distanceKernel one block = one tile of samples in registers x one chunk of configurations
//                  (their boxes in shared memory); per (configuration, box) the least
//                  (distance, sample) key of the block's samples, merged warp -> block (shared
//                  atomicMin) -> grid (global atomicMin). Keys order (distance, index)
//                  lexicographically, so the result does not depend on the order blocks run in.
#include <cuda_runtime.h>

#include <string>

#include "cuda_check.h"
#include "distance_launch.h"

namespace manipcd::gpu::detail {

namespace {

using T = DistanceTuning;

__global__ void __launch_bounds__(T::kFkThreads)
    fkBoxes(const ChainModel* __restrict__ model, const double* __restrict__ q, int num_configs,
            double margin, float* __restrict__ boxes) {
  const int cfg = blockIdx.x * blockDim.x + threadIdx.x;
  if (cfg >= num_configs) return;
  const ChainModel& m = *model;
  Pose X_WL[kMaxLinks];
  forwardChain(m, q + static_cast<long long>(cfg) * m.num_dof, X_WL);
  for (int b = 0; b < m.num_boxes; ++b) {
    const raw::BoxW<double> box = worldBox(m, b, X_WL[m.box_link[b]], margin);
    float* out = boxes + (static_cast<long long>(cfg) * m.num_boxes + b) * T::kBoxFloats;
    for (int k = 0; k < 3; ++k) {
      double w = 0.0;
      for (int j = 0; j < 3; ++j) {
        out[4 * k + j] = static_cast<float>(box.axis[k][j]);
        w -= box.axis[k][j] * box.c[j];
      }
      out[4 * k + 3] = static_cast<float>(w);
      out[12 + k] = static_cast<float>(box.h[k]);
    }
    out[15] = 0.0f;
  }
}

/// distance.h's closed form: norm of the clamped excess outside, the largest (negative) excess
/// inside; both terms at once, since one of them is always zero.
__device__ __forceinline__ float boxDistance(const float* __restrict__ r, float px, float py, float pz) {
  const float u0 = fmaf(r[0], px, fmaf(r[1], py, fmaf(r[2], pz, r[3])));
  const float u1 = fmaf(r[4], px, fmaf(r[5], py, fmaf(r[6], pz, r[7])));
  const float u2 = fmaf(r[8], px, fmaf(r[9], py, fmaf(r[10], pz, r[11])));
  const float e0 = fabsf(u0) - r[12], e1 = fabsf(u1) - r[13], e2 = fabsf(u2) - r[14];
  const float x0 = fmaxf(e0, 0.0f), x1 = fmaxf(e1, 0.0f), x2 = fmaxf(e2, 0.0f);
  return sqrtf(fmaf(x0, x0, fmaf(x1, x1, x2 * x2))) + fminf(fmaxf(e0, fmaxf(e1, e2)), 0.0f);
}

__global__ void __launch_bounds__(T::kThreads)
    distanceKernel(const float* __restrict__ boxes, int num_configs, int num_boxes,
                   const float* __restrict__ xs, const float* __restrict__ ys,
                   const float* __restrict__ zs, int num_points, unsigned long long* keys) {
  constexpr int P = T::kPointsPerThread;
  constexpr int C = T::kConfigsPerBlock;
  __shared__ float sbox[C * kMaxBoxes * T::kBoxFloats];
  __shared__ unsigned long long skey[C * kMaxBoxes];
  const int S = num_boxes;
  const int cfg0 = blockIdx.x * C;
  const int nc = min(C, num_configs - cfg0);
  const int tile = blockIdx.y;
  const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;

  for (int i = threadIdx.x; i < nc * S * T::kBoxFloats; i += blockDim.x)
    sbox[i] = boxes[static_cast<long long>(cfg0) * S * T::kBoxFloats + i];
  for (int i = threadIdx.x; i < nc * S; i += blockDim.x) skey[i] = ~0ull;

  // Sample index = tile, warp, then k * 32 + lane (coalesced loads); padding beyond num_points
  // never wins (its distance is +inf).
  const int base = tile * T::kTilePoints + warp * T::kWarpPoints + lane;
  float px[P], py[P], pz[P];
  bool valid[P];
#pragma unroll
  for (int k = 0; k < P; ++k) {
    const int i = base + 32 * k;
    valid[k] = i < num_points;
    px[k] = valid[k] ? __ldg(xs + i) : 0.0f;
    py[k] = valid[k] ? __ldg(ys + i) : 0.0f;
    pz[k] = valid[k] ? __ldg(zs + i) : 0.0f;
  }
  __syncthreads();

  for (int c = 0; c < nc; ++c) {
    for (int b = 0; b < S; ++b) {
      const float* r = sbox + (c * S + b) * T::kBoxFloats;
      float best = __int_as_float(0x7f800000);  // +inf
      int best_k = -1;
#pragma unroll
      for (int k = 0; k < P; ++k) {
        const float d = boxDistance(r, px[k], py[k], pz[k]);
        // Strict <: the smallest k (smallest index of this lane) wins ties.
        if (valid[k] && d < best) {
          best = d;
          best_k = k;
        }
      }
      unsigned long long key = ~0ull;
      if (best_k >= 0)
        key = (static_cast<unsigned long long>(orderedBits(__float_as_uint(best))) << 32) |
              static_cast<unsigned int>(base + 32 * best_k);
#pragma unroll
      for (int off = 16; off > 0; off /= 2) {
        const unsigned long long other = __shfl_xor_sync(0xffffffffu, key, off);
        key = other < key ? other : key;
      }
      if (lane == 0 && key != ~0ull) atomicMin(skey + c * S + b, key);
    }
  }
  __syncthreads();
  for (int i = threadIdx.x; i < nc * S; i += blockDim.x)
    if (skey[i] != ~0ull) atomicMin(keys + static_cast<long long>(cfg0) * S + i, skey[i]);
}

}  // namespace

void launchDistanceBatch(const DistanceLaunch& a, cudaStream_t stream) {
  auto bad = [](const std::string& why) {
    throw GpuError(cudaErrorInvalidValue, "launchDistanceBatch: " + why);
  };
  if (!a.model || !a.q || !a.boxes || !a.keys) bad("model, q, boxes and keys must be device pointers");
  if (a.num_configs <= 0) bad("num_configs must be > 0");
  if (a.num_boxes <= 0 || a.num_boxes > kMaxBoxes) bad("num_boxes out of range");
  if (a.num_dof < 0 || a.num_dof > kMaxDof) bad("num_dof out of range");
  if (a.num_points > 0 && (!a.x || !a.y || !a.z)) bad("scene arrays missing");
  if (a.num_points > 0 && static_cast<long long>(a.num_tiles) * T::kTilePoints < a.num_points)
    bad("tiles do not cover the samples");
  if (a.num_tiles > 65535) bad("too many sample tiles for gridDim.y (65535)");
  MANIPCD_CUDA_CHECK(cudaMemsetAsync(a.keys, 0xff,
                                     static_cast<std::size_t>(a.num_configs) * a.num_boxes *
                                         sizeof(unsigned long long),
                                     stream));
  if (a.num_points == 0) return;  // every key stays "no sample"
  const unsigned fk_blocks = static_cast<unsigned>((a.num_configs + T::kFkThreads - 1) / T::kFkThreads);
  fkBoxes<<<fk_blocks, T::kFkThreads, 0, stream>>>(a.model, a.q, a.num_configs, a.margin, a.boxes);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
  const dim3 grid(static_cast<unsigned>((a.num_configs + T::kConfigsPerBlock - 1) / T::kConfigsPerBlock),
                  static_cast<unsigned>(a.num_tiles));
  distanceKernel<<<grid, T::kThreads, 0, stream>>>(a.boxes, a.num_configs, a.num_boxes, a.x, a.y, a.z,
                                                   a.num_points, a.keys);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
