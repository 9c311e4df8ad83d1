// Classification kernels of PointSetQuery (contact_launch.h says what each step does): thin
// loops around classifyPoint (contact_classify.h), whose float arithmetic the host tests run
// too.
#include <cuda_runtime.h>

#include <cub/device/device_scan.cuh>
#include <string>

#include "contact_launch.h"
#include "cuda_check.h"

namespace manipcd::gpu::detail {

namespace {

using T = ClassifyTuning;
constexpr int kWarps = T::kThreads / 32;
constexpr unsigned kFull = 0xffffffffu;

// The item owning `tile`: the last one whose first tile is <= tile (every item has a tile).
__device__ __forceinline__ int itemOfTile(const int* first_tile, int num_items, int tile) {
  int lo = 0, hi = num_items - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) >> 1;
    if (__ldg(first_tile + mid) <= tile)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

// Point `local` of the item (k-th pass of this thread over its tile), classified; kOutside past
// the item's end.
__device__ __forceinline__ int classifyAt(const ClassifyLaunch& a, const ClassifyBox& box,
                                          int begin, int count, int local, float* slack) {
  if (local >= count) return kOutside;
  const int p = begin + local;
  return classifyPoint(box, __ldg(a.x + p), __ldg(a.y + p), __ldg(a.z + p), slack);
}

__global__ void __launch_bounds__(T::kThreads)
    classifyCountKernel(const __grid_constant__ ClassifyLaunch a) {
  const int tile = static_cast<int>(blockIdx.x);
  const int item = itemOfTile(a.item_first_tile, a.num_items, tile);
  const ClassifyItem& it = a.items[item];
  const ClassifyBox box = it.box;
  const int local0 = (tile - it.first_tile) * T::kTilePoints + static_cast<int>(threadIdx.x);
  unsigned kept = 0;
#pragma unroll
  for (int k = 0; k < T::kPointsPerThread; ++k) {
    float slack;
    kept += classifyAt(a, box, it.begin, it.count, local0 + k * T::kThreads, &slack) != kOutside;
  }
  for (int off = 16; off > 0; off >>= 1) kept += __shfl_down_sync(kFull, kept, off);
  __shared__ unsigned warp_kept[kWarps];
  const int warp = static_cast<int>(threadIdx.x) >> 5, lane = static_cast<int>(threadIdx.x) & 31;
  if (lane == 0) warp_kept[warp] = kept;
  __syncthreads();
  if (threadIdx.x == 0) {
    unsigned total = 0;
    for (int w = 0; w < kWarps; ++w) total += warp_kept[w];
    a.tile_count[tile] = total;
  }
}

// Records in point order: pass k covers points [k * kThreads, (k + 1) * kThreads) of the tile,
// one per thread in thread order, so the rank of a kept point is the kept points of earlier
// passes, earlier warps of this pass and earlier lanes of its warp.
__global__ void __launch_bounds__(T::kThreads)
    classifyWriteKernel(const __grid_constant__ ClassifyLaunch a) {
  const int tile = static_cast<int>(blockIdx.x);
  const int item = itemOfTile(a.item_first_tile, a.num_items, tile);
  const ClassifyItem& it = a.items[item];
  const ClassifyBox box = it.box;
  const int local0 = (tile - it.first_tile) * T::kTilePoints + static_cast<int>(threadIdx.x);
  const int warp = static_cast<int>(threadIdx.x) >> 5, lane = static_cast<int>(threadIdx.x) & 31;
  const unsigned lanes_before = (1u << lane) - 1u;
  std::uint32_t base = a.tile_offset[tile];
  if (threadIdx.x == 0) {
    if (tile == it.first_tile) a.header[1 + item] = base;
    if (tile == a.num_tiles - 1) {
      const std::uint32_t total = base + a.tile_count[tile];
      a.header[0] = total;
      a.header[1 + a.num_items] = total;
    }
  }
  __shared__ unsigned warp_kept[kWarps];
#pragma unroll
  for (int k = 0; k < T::kPointsPerThread; ++k) {
    const int local = local0 + k * T::kThreads;
    float slack = 0.0f;
    const int cls = classifyAt(a, box, it.begin, it.count, local, &slack);
    const bool keep = cls != kOutside;
    const unsigned mask = __ballot_sync(kFull, keep);
    if (lane == 0) warp_kept[warp] = static_cast<unsigned>(__popc(mask));
    __syncthreads();
    unsigned before = 0, pass_total = 0;
#pragma unroll
    for (int w = 0; w < kWarps; ++w) {
      const unsigned c = warp_kept[w];
      before += w < warp ? c : 0u;
      pass_total += c;
    }
    if (keep) {
      const std::uint32_t idx = base + before + static_cast<unsigned>(__popc(mask & lanes_before));
      // One 8-byte store of RawRecord {bits, slack}.
      if (idx < a.capacity)
        reinterpret_cast<uint2*>(a.out)[idx] =
            make_uint2(static_cast<std::uint32_t>(local) | (cls == kBand ? kBandBit : 0u),
                       __float_as_uint(slack));
    }
    base += pass_total;
    __syncthreads();  // warp_kept is rewritten by the next pass
  }
}

void checkArgs(const ClassifyLaunch& a, const char* what) {
  auto bad = [&](const std::string& why) {
    throw GpuError(cudaErrorInvalidValue, std::string(what) + ": " + why);
  };
  if (a.num_items <= 0 || a.num_tiles <= 0) bad("nothing to classify");
  if (!a.items || !a.item_first_tile || !a.x || !a.y || !a.z || !a.tile_count || !a.tile_offset)
    bad("null array");
}

}  // namespace

std::size_t classifyScanBytes(int num_tiles) {
  std::size_t bytes = 0;
  MANIPCD_CUDA_CHECK(
      cub::DeviceScan::ExclusiveSum(nullptr, bytes, static_cast<const std::uint32_t*>(nullptr),
                                    static_cast<std::uint32_t*>(nullptr), num_tiles));
  return bytes;
}

void launchClassifyCount(const ClassifyLaunch& a, cudaStream_t stream) {
  checkArgs(a, "launchClassifyCount");
  if (!a.scan_temp || a.scan_temp_bytes < classifyScanBytes(a.num_tiles))
    throw GpuError(cudaErrorInvalidValue, "launchClassifyCount: scan scratch too small");
  classifyCountKernel<<<static_cast<unsigned>(a.num_tiles), T::kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
  std::size_t bytes = a.scan_temp_bytes;
  MANIPCD_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(a.scan_temp, bytes, a.tile_count, a.tile_offset,
                                                   a.num_tiles, stream));
}

void launchClassifyWrite(const ClassifyLaunch& a, cudaStream_t stream) {
  checkArgs(a, "launchClassifyWrite");
  if (!a.header || (!a.out && a.capacity > 0))
    throw GpuError(cudaErrorInvalidValue, "launchClassifyWrite: null output");
  classifyWriteKernel<<<static_cast<unsigned>(a.num_tiles), T::kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
