// Host launchers of the classification kernels of PointSetQuery (layer 3 of style section 4):
// one ordered compaction of every (box query, point) pair that is not surely outside into one
// flat array of 8-byte records, in query order and, within a query, in point order. Two
// variants, the same records (the device tests check both against the host emulation):
//  three steps:
//   1. count: one block per tile of ClassifyTuning::kTilePoints points of one item, its count of
//      kept points;
//   2. scan: exclusive prefix sums of the tile counts (CUB), the tiles' first records;
//   3. write: the same classification again, each kept point written at its tile's offset plus
//      its rank in the tile, into mapped page-locked host memory (the one transfer), with the
//      header (total, items' first records);
//  one pass: one kernel, tiles taken in order from a counter, each tile's offset from its
//   predecessors' published counts (decoupled look-back, as CUB's single-pass scan), then
//   written as in step 3. One launch instead of four: less latency per call.
// A record past the capacity is dropped and the total still counted: the caller grows the
// buffer and reruns step 3 (three steps) or the pass (one pass).
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <cstdint>

#include "contact_classify.h"

namespace manipcd::gpu::detail {

/// The one place the classification kernels' shape lives.
struct ClassifyTuning {
  static constexpr int kThreads = 256;
  static constexpr int kPointsPerThread = 4;
  static constexpr int kTilePoints = kThreads * kPointsPerThread;
  /// Points tested per launch at most (sum of the items' counts), so that counts and offsets fit
  /// 32 bits with room to spare; PointSetQuery splits larger calls.
  static constexpr std::int64_t kMaxLaunchPoints = std::int64_t{1} << 30;
};

/// One box query against one set's range of the concatenated points.
struct ClassifyItem {
  ClassifyBox box;
  int begin = 0;       ///< first point of the set in the concatenated arrays
  int count = 0;       ///< points in the set (> 0)
  int first_tile = 0;  ///< this item's first tile in the launch
  int pad = 0;
};

struct ClassifyLaunch {
  const ClassifyItem* items = nullptr;   ///< device, num_items
  const int* item_first_tile = nullptr;  ///< device, num_items: items[i].first_tile, ascending
  int num_items = 0;
  int num_tiles = 0;         ///< sum over items of ceil(count / kTilePoints)
  const float* x = nullptr;  ///< device, concatenated sets, each in its own frame (SetFrame)
  const float* y = nullptr;
  const float* z = nullptr;
  std::uint32_t* tile_count = nullptr;   ///< device, num_tiles
  std::uint32_t* tile_offset = nullptr;  ///< device, num_tiles
  void* scan_temp = nullptr;             ///< device, classifyScanBytes(num_tiles) bytes
  std::size_t scan_temp_bytes = 0;
  RawRecord* out = nullptr;  ///< device address of mapped host memory, capacity records
  std::uint32_t capacity = 0;
  /// Device address of mapped host memory, num_items + 2 entries: [0] = total records (may
  /// exceed capacity), [1 + i] = item i's first record, [1 + num_items] = total.
  std::uint32_t* header = nullptr;
  /// One pass only: per tile, (epoch << 34 | flag << 32 | count), flag 1 = the tile's own count,
  /// 2 = the count of every tile up to it; a state of another epoch is not yet written, so the
  /// array is never cleared (the caller clears it when the 30-bit epoch wraps).
  unsigned long long* tile_state = nullptr;  ///< device, num_tiles
  std::uint32_t* tile_counter = nullptr;     ///< device, 0 between launches (the last tile resets it)
  std::uint32_t epoch = 0;                   ///< 1 .. 2^30 - 1, a new one per launch
};

/// Device scratch bytes the scan of num_tiles counts needs.
std::size_t classifyScanBytes(int num_tiles);

/// Steps 1 and 2 on `stream` (no synchronisation). Throws GpuError on bad arguments or a failed
/// launch.
void launchClassifyCount(const ClassifyLaunch& a, cudaStream_t stream);
/// Step 3 on `stream`, after launchClassifyCount on the same arguments (no synchronisation).
void launchClassifyWrite(const ClassifyLaunch& a, cudaStream_t stream);
/// The one-pass variant on `stream` (no synchronisation; tile_count and tile_offset unused).
void launchClassifyOnePass(const ClassifyLaunch& a, cudaStream_t stream);

}  // namespace manipcd::gpu::detail
