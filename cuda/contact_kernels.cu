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
__device__ __forceinline__ int classifyAt(const ClassifyLaunch& a, const ClassifyBox& box, int begin,
                                          int count, int local, float* slack) {
  if (local >= count) return kOutside;
  const int p = begin + local;
  return classifyPoint(box, __ldg(a.x + p), __ldg(a.y + p), __ldg(a.z + p), slack);
}

// One tile's points in registers: pass k covers points [k * kThreads, (k + 1) * kThreads) of the
// tile, one per thread in thread order, so a kept point's rank in the tile is the kept points of
// earlier passes, of earlier warps in its pass and of earlier lanes in its warp.
struct TilePoints {
  int local0 = 0;  // this thread's point in pass 0, within the item
  int cls[T::kPointsPerThread];
  float slack[T::kPointsPerThread];
  unsigned mask[T::kPointsPerThread];  // the warp's kept lanes in each pass
};
using WarpKept = unsigned[T::kPointsPerThread][kWarps];

// Classifies the tile and fills kept[k][warp]; the caller synchronises before reading kept.
__device__ __forceinline__ void classifyTile(const ClassifyLaunch& a, const ClassifyItem& it, int tile,
                                             TilePoints& t, WarpKept& kept) {
  const ClassifyBox box = it.box;
  const int warp = static_cast<int>(threadIdx.x) >> 5, lane = static_cast<int>(threadIdx.x) & 31;
  t.local0 = (tile - it.first_tile) * T::kTilePoints + static_cast<int>(threadIdx.x);
#pragma unroll
  for (int k = 0; k < T::kPointsPerThread; ++k) {
    t.slack[k] = 0.0f;
    t.cls[k] = classifyAt(a, box, it.begin, it.count, t.local0 + k * T::kThreads, &t.slack[k]);
    t.mask[k] = __ballot_sync(kFull, t.cls[k] != kOutside);
    if (lane == 0) kept[k][warp] = static_cast<unsigned>(__popc(t.mask[k]));
  }
}

__device__ __forceinline__ unsigned tileTotal(const WarpKept& kept) {
  unsigned total = 0;
#pragma unroll
  for (int k = 0; k < T::kPointsPerThread; ++k)
#pragma unroll
    for (int w = 0; w < kWarps; ++w) total += kept[k][w];
  return total;
}

// Writes the tile's kept points from record `base` on (after the synchronisation of kept).
__device__ __forceinline__ void writeTile(const ClassifyLaunch& a, const TilePoints& t, const WarpKept& kept,
                                          std::uint32_t base) {
  const int warp = static_cast<int>(threadIdx.x) >> 5, lane = static_cast<int>(threadIdx.x) & 31;
  const unsigned lanes_before = (1u << lane) - 1u;
#pragma unroll
  for (int k = 0; k < T::kPointsPerThread; ++k) {
    unsigned before = 0, pass_total = 0;
#pragma unroll
    for (int w = 0; w < kWarps; ++w) {
      before += w < warp ? kept[k][w] : 0u;
      pass_total += kept[k][w];
    }
    if (t.cls[k] != kOutside) {
      const std::uint32_t idx = base + before + static_cast<unsigned>(__popc(t.mask[k] & lanes_before));
      // One 8-byte store of RawRecord {bits, slack}.
      if (idx < a.capacity)
        reinterpret_cast<uint2*>(a.out)[idx] =
            make_uint2(static_cast<std::uint32_t>(t.local0 + k * T::kThreads) | (t.cls[k] == kBand ? kBandBit : 0u),
                       __float_as_uint(t.slack[k]));
    }
    base += pass_total;
  }
}

// The header entries a tile owns: its item's first record, and the total after the last tile.
__device__ __forceinline__ void writeHeader(const ClassifyLaunch& a, const ClassifyItem& it, int item, int tile,
                                            std::uint32_t base, std::uint32_t count) {
  if (tile == it.first_tile) a.header[1 + item] = base;
  if (tile == a.num_tiles - 1) {
    a.header[0] = base + count;
    a.header[1 + a.num_items] = base + count;
  }
}

__global__ void __launch_bounds__(T::kThreads) classifyCountKernel(const __grid_constant__ ClassifyLaunch a) {
  const int tile = static_cast<int>(blockIdx.x);
  const int item = itemOfTile(a.item_first_tile, a.num_items, tile);
  __shared__ WarpKept kept;
  TilePoints t;
  classifyTile(a, a.items[item], tile, t, kept);
  __syncthreads();
  if (threadIdx.x == 0) a.tile_count[tile] = tileTotal(kept);
}

__global__ void __launch_bounds__(T::kThreads) classifyWriteKernel(const __grid_constant__ ClassifyLaunch a) {
  const int tile = static_cast<int>(blockIdx.x);
  const int item = itemOfTile(a.item_first_tile, a.num_items, tile);
  const ClassifyItem& it = a.items[item];
  __shared__ WarpKept kept;
  TilePoints t;
  classifyTile(a, it, tile, t, kept);
  __syncthreads();
  const std::uint32_t base = a.tile_offset[tile];
  if (threadIdx.x == 0) writeHeader(a, it, item, tile, base, a.tile_count[tile]);
  writeTile(a, t, kept, base);
}

constexpr unsigned long long kTileOwn = 1ull << 32, kTileUpTo = 2ull << 32;

// The records before `tile`: its predecessors' states, read backward until one holds the count up
// to it. Every predecessor took its tile id earlier, so it runs, and publishes its own count
// before it looks back itself: the wait ends.
__device__ std::uint32_t lookBack(const ClassifyLaunch& a, int tile) {
  const volatile unsigned long long* state = a.tile_state;
  std::uint32_t before = 0;
  for (int p = tile - 1; p >= 0;) {
    const unsigned long long s = state[p];
    if (static_cast<std::uint32_t>(s >> 34) != a.epoch) continue;  // not yet published
    before += static_cast<std::uint32_t>(s);
    if ((s & kTileUpTo) != 0) break;
    --p;
  }
  return before;
}

__global__ void __launch_bounds__(T::kThreads) classifyOnePassKernel(const __grid_constant__ ClassifyLaunch a) {
  __shared__ int tile_id;
  __shared__ std::uint32_t tile_base;
  __shared__ WarpKept kept;
  if (threadIdx.x == 0) {
    const int id = static_cast<int>(atomicAdd(a.tile_counter, 1u));
    if (id == a.num_tiles - 1) atomicExch(a.tile_counter, 0u);  // every id is taken: ready for the next launch
    tile_id = id;
  }
  __syncthreads();
  const int tile = tile_id;
  const int item = itemOfTile(a.item_first_tile, a.num_items, tile);
  const ClassifyItem& it = a.items[item];
  TilePoints t;
  classifyTile(a, it, tile, t, kept);
  __syncthreads();
  if (threadIdx.x == 0) {
    const std::uint32_t count = tileTotal(kept);
    const unsigned long long epoch = static_cast<unsigned long long>(a.epoch) << 34;
    unsigned long long* state = a.tile_state + tile;
    std::uint32_t base = 0;
    if (tile == 0) {
      atomicExch(state, epoch | kTileUpTo | count);
    } else {
      atomicExch(state, epoch | kTileOwn | count);
      base = lookBack(a, tile);
      atomicExch(state, epoch | kTileUpTo | (base + count));
    }
    tile_base = base;
    writeHeader(a, it, item, tile, base, count);
  }
  __syncthreads();
  writeTile(a, t, kept, tile_base);
}

void checkArgs(const ClassifyLaunch& a, const char* what) {
  auto bad = [&](const std::string& why) {
    throw GpuError(cudaErrorInvalidValue, std::string(what) + ": " + why);
  };
  if (a.num_items <= 0 || a.num_tiles <= 0) bad("nothing to classify");
  if (!a.items || !a.item_first_tile || !a.x || !a.y || !a.z) bad("null array");
}

// The three-step path's own arrays (the one-pass path has none: its offsets come by look-back).
void checkTileArrays(const ClassifyLaunch& a, const char* what) {
  if (!a.tile_count || !a.tile_offset)
    throw GpuError(cudaErrorInvalidValue, std::string(what) + ": null tile count or offset array");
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
  checkTileArrays(a, "launchClassifyCount");
  if (!a.scan_temp || a.scan_temp_bytes < classifyScanBytes(a.num_tiles))
    throw GpuError(cudaErrorInvalidValue, "launchClassifyCount: scan scratch too small");
  classifyCountKernel<<<static_cast<unsigned>(a.num_tiles), T::kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
  std::size_t bytes = a.scan_temp_bytes;
  MANIPCD_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(a.scan_temp, bytes, a.tile_count, a.tile_offset,
                                                   a.num_tiles, stream));
}

void launchClassifyOnePass(const ClassifyLaunch& a, cudaStream_t stream) {
  checkArgs(a, "launchClassifyOnePass");
  if (!a.header || (!a.out && a.capacity > 0) || !a.tile_state || !a.tile_counter)
    throw GpuError(cudaErrorInvalidValue, "launchClassifyOnePass: null output or tile state");
  if (a.epoch == 0 || a.epoch >= (1u << 30)) throw GpuError(cudaErrorInvalidValue, "launchClassifyOnePass: bad epoch");
  classifyOnePassKernel<<<static_cast<unsigned>(a.num_tiles), T::kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

void launchClassifyWrite(const ClassifyLaunch& a, cudaStream_t stream) {
  checkArgs(a, "launchClassifyWrite");
  checkTileArrays(a, "launchClassifyWrite");
  if (!a.header || (!a.out && a.capacity > 0))
    throw GpuError(cudaErrorInvalidValue, "launchClassifyWrite: null output");
  classifyWriteKernel<<<static_cast<unsigned>(a.num_tiles), T::kThreads, 0, stream>>>(a);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
