// Host launcher of the box-against-point-set candidate kernel (PointSetQuery, layer 3).
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

namespace manipcd::gpu::detail {

/// One box against one range of points, the box in the scaled form of chain_math.h (row k =
/// axis_k / h_k, w = -axis_k . c / h_k), already grown by the query's reach and pad.
struct PairItem {
  float4 r0, r1, r2;
  int begin = 0;  ///< first point of the range in the concatenated arrays
  int count = 0;  ///< points in the range
  int query = 0;  ///< the caller's query index
  int pad = 0;
};

/// The kernel accepts a point when max_k |row_k . (p, 1)| <= this (the relative slack of
/// PointSetQuery's conservative test).
inline constexpr float kCandidateAccept = 1.0f + 1e-4f;

struct CandidateLaunch {
  const PairItem* items = nullptr;  ///< device
  int num_items = 0;
  int max_count = 0;  ///< largest PairItem::count
  const float* x = nullptr;  ///< device, concatenated sets
  const float* y = nullptr;
  const float* z = nullptr;
  /// (item, index within the item's range) of each accepted point, in no particular order;
  /// mapped pinned host memory, capacity entries.
  uint2* out = nullptr;
  unsigned int capacity = 0;
  unsigned int* count = nullptr;  ///< device counter, zero on entry; may exceed capacity
};

/// Launches the candidate kernel on `stream` (does not synchronise). Throws GpuError on bad
/// arguments or a failed launch.
void launchCandidates(const CandidateLaunch& a, cudaStream_t stream);

}  // namespace manipcd::gpu::detail
