// Device-only inner loop: points held in registers against one box in its scaled form
// (ScaledBoxW of chain_math.h, three float4 rows). Shared by the check kernel and the benchmark's roofline
// kernel so that both run the same instructions: per point 9 FFMA and 3 FMNMX (two for the
// max over the axes, one for the min over the points).
#pragma once

#include <cuda_runtime.h>

namespace manipcd::gpu::detail {

/// max_k |row_k . (p, 1)| with explicit fmaf, so the hit path recomputes bit-identical values.
__device__ __forceinline__ float scaledNorm(const float4& r0, const float4& r1, const float4& r2,
                                            float px, float py, float pz) {
  const float u0 = fmaf(r0.x, px, fmaf(r0.y, py, fmaf(r0.z, pz, r0.w)));
  const float u1 = fmaf(r1.x, px, fmaf(r1.y, py, fmaf(r1.z, pz, r1.w)));
  const float u2 = fmaf(r2.x, px, fmaf(r2.y, py, fmaf(r2.z, pz, r2.w)));
  return fmaxf(fabsf(u0), fmaxf(fabsf(u1), fabsf(u2)));
}

/// min over the P points of scaledNorm: <= 1 when at least one point is inside. NaN points
/// (padding) drop out because fminf ignores NaN.
template <int P>
__device__ __forceinline__ float minScaledNorm(const float4& r0, const float4& r1, const float4& r2,
                                               const float (&px)[P], const float (&py)[P],
                                               const float (&pz)[P]) {
  float m = __int_as_float(0x7f800000);  // +inf
#pragma unroll
  for (int k = 0; k < P; ++k) m = fminf(m, scaledNorm(r0, r1, r2, px[k], py[k], pz[k]));
  return m;
}

}  // namespace manipcd::gpu::detail
