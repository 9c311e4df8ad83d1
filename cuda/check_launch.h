// Host launchers for the configuration-check kernels (layer 3 of style section 4): they validate
// the inputs, size the grid from the cached device properties, check the shared-memory budget,
// launch on the caller's stream and check the launch.
#pragma once

#include <cuda_runtime_api.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "chain_math.h"

namespace manipcd::gpu::detail {

/// Per-architecture tuning, the one place these numbers live. The kernel keeps kPointsPerThread
/// points in registers per thread; a block of kThreads threads owns one tile of kTilePoints points
/// and loops over its chunk of configurations, whose boxes sit in shared memory.
struct Tuning {
  static constexpr int kThreads = 256;
  static constexpr int kPointsPerThread = 8;
  static constexpr int kWarpPoints = 32 * kPointsPerThread;
  static constexpr int kTilePoints = kThreads * kPointsPerThread;
  /// At most this many configurations per block (bounds shared memory and the FK phase).
  int max_configs_per_block = 64;
  /// Blocks of the check kernel resident per SM (tuningFor reads it from the occupancy API).
  /// Small batches get fewer configurations per block so that the grid is one full wave: every
  /// block then pays the forward-kinematics phase once, concurrently.
  int blocks_per_sm = 2;
  /// Batches up to this size copy their verdicts back from inside the kernel (last block done),
  /// larger ones through a device-to-host copy.
  int max_in_kernel_finalize = 8192;
  /// Dynamic shared memory per block of the fused kernel (tuningFor opts in to 100 KB where the
  /// device allows: 64 configurations' FK poses and boxes; two such blocks fit an sm_90 SM).
  int shared_bytes_limit = 48 * 1024;
};

/// Tuning for a device (sm_90: the defaults above, the shared-memory opt-in, occupancy read from
/// the runtime). Sets the fused kernels' dynamic shared-memory attribute as a side effect.
Tuning tuningFor(const cudaDeviceProp& prop);

/// Scene sample points as the kernel reads them (device pointers).
struct DeviceScene {
  const float* x = nullptr;  ///< num_tiles * kTilePoints entries, padded with NaN
  const float* y = nullptr;
  const float* z = nullptr;
  const float* warp_bounds = nullptr;   ///< per warp of each tile: lo xyz, hi xyz (world, metres)
  const int* obstacle_begin = nullptr;  ///< num_obstacles + 1 prefix offsets into the points
  const float* obstacle_bounds = nullptr;  ///< per obstacle: lo xyz, hi xyz of its points
  int num_obstacles = 0;
  int num_points = 0;
  int num_tiles = 1;
};

/// One configuration passed by value, so a single check needs no host-to-device copy.
struct InlineQ {
  double v[kMaxDof];
};

/// Link boxes computed on the host (one configuration): with them the kernel skips forward
/// kinematics, so a single check's critical path is only the point tests.
inline constexpr int kMaxInlineBoxes = 8;
struct InlineBoxes {
  float scaled[kMaxInlineBoxes][12];  ///< ScaledBoxW rows
  float sat[kMaxInlineBoxes][15];     ///< raw::BoxW<float>
  float bounds[kMaxInlineBoxes][6];   ///< world bounds, lo xyz then hi xyz
};

/// Fills InlineBoxes for configuration q (double FK on the host, same math as the device).
void hostBoxes(const ChainModel& model, const double* q, double margin, InlineBoxes& out);

/// Block rows of a one-configuration launch with inline boxes (see BatchLaunch::host_slots).
inline int slotCount(int num_tiles, bool self_collision) { return num_tiles + (self_collision ? 1 : 0); }

struct BatchLaunch {
  const ChainModel* model = nullptr;  ///< device copy
  int num_dof = 0, num_boxes = 0, num_steps = 0;  ///< host copies of the model's sizes
  /// Row-major num_configs x num_dof, device or mapped pinned host memory (read once per
  /// configuration and block); null: q_inline.
  const double* q = nullptr;
  InlineQ q_inline{};
  bool use_inline_boxes = false;  ///< one configuration whose boxes are in `boxes`
  InlineBoxes boxes{};
  /// With use_inline_boxes: read the boxes from this device copy instead of `boxes`, so that a
  /// captured graph (a copy node, then this kernel) serves every single check unchanged.
  const InlineBoxes* boxes_dev = nullptr;
  int num_configs = 0;
  double margin = 0.0;
  bool self_collision = true;
  /// true: each key is the CPU's first colliding pair (exact scan order); false: any colliding
  /// pair, and configurations already known to collide are skipped (verdict only).
  bool exact_first_hit = true;
  bool cull = false;  ///< fused kernel: skip a warp's points when their bounds miss the box's
  /// Obstacle-culled kernel instead of the fused one: one warp per configuration, only the points
  /// of obstacles whose bounds reach a link box are tested (same keys as brute force).
  bool obstacle_cull = false;
  std::uint64_t* keys = nullptr;  ///< device, num_configs entries holding kNoHit on entry
  /// With a ticket, the last block copies keys to host_keys (mapped pinned memory) and resets
  /// keys to kNoHit and *ticket to 0, so one launch is the whole round trip. Without, the caller
  /// copies and resets.
  unsigned int* ticket = nullptr;
  std::uint64_t* host_keys = nullptr;
  /// Mapped pinned flag the last block sets to 1 after the keys (system-scope fence between),
  /// so the host can spin on it instead of waiting for the kernel's completion event.
  unsigned int* host_done = nullptr;
  /// One configuration only (fused kernel): block row t writes its key into host_slots[t]
  /// (mapped pinned) and resets keys[t]; the host takes the minimum once every slot is written.
  /// There is one row per point tile, plus one for the self pairs when use_inline_boxes and
  /// self_collision (slotCount()); keys must hold that many entries. Shortest round trip: no
  /// ticket, no fence.
  std::uint64_t* host_slots = nullptr;
};

/// The resident single-check kernel (GpuChecker::setResident): it stays launched and polls a
/// mailbox in device memory, so a check costs no launch. The host posts a query with two
/// stream-ordered copies from a pinned staging ResidentMailbox: the body (self flag and boxes),
/// then the seq that publishes it, so a block that sees the new seq finds the body already
/// written. Each block answers in its own slot in mapped pinned memory, key first, then (after a
/// system fence) the seq it answered. A device read of host memory costs more on the lent VMs
/// than the launch it would save (v8 in docs/gpu-notes.md); a host-to-device copy does not.
struct ResidentMailbox {
  unsigned int seq = 0;   ///< query n is posted by writing n (starting at 1)
  unsigned int stop = 0;  ///< 1: every block returns
  int self_collision = 1;
  int pad = 0;
  float scaled[kMaxInlineBoxes][12];  ///< InlineBoxes::scaled of the query
  float sat[kMaxInlineBoxes][15];     ///< InlineBoxes::sat of the query
};
/// Bytes of a query's body (self flag and boxes, after seq and stop) for `num_boxes` boxes.
inline std::size_t residentBodyBytes(int num_boxes) {
  return offsetof(ResidentMailbox, sat) - offsetof(ResidentMailbox, self_collision) +
         sizeof(float) * 15 * static_cast<std::size_t>(num_boxes);
}
struct alignas(16) ResidentSlot {
  unsigned long long key = ~0ull;
  unsigned int seq = 0;
  unsigned int pad = 0;
};
struct ResidentLaunch {
  const ChainModel* model = nullptr;  ///< device copy (self pairs)
  int num_boxes = 0;
  ResidentMailbox* mailbox = nullptr;  ///< device memory, zeroed before the launch
  ResidentSlot* slots = nullptr;       ///< device address of the mapped slots, one per block
};

/// Blocks of the resident kernel: one per point tile plus one for the self pairs.
inline int residentBlocks(const DeviceScene& s) { return std::max(1, s.num_tiles) + 1; }

/// Launches the resident kernel (it returns only when the device mailbox's stop is set). Throws GpuError
/// when its blocks could not all be resident at once (they would wait on each other forever).
void launchResident(const ResidentLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count,
                    cudaStream_t stream);

/// Grid and shared memory a launch would use (exposed for the benchmark's reports).
struct LaunchShape {
  int configs_per_block = 0;
  int chunks = 0;
  int tiles = 0;
  int shared_bytes = 0;
};

LaunchShape launchShape(const BatchLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count);

/// Raises the device's per-thread stack limit to what the check kernels need (never lowers it),
/// so that launches do not resize local memory each time. Call once per process and device.
void reserveKernelStack();

/// Launches the fused kernel (FK, link boxes, self-collision SAT, point tests). Throws GpuError
/// on bad arguments or a failed launch. Does not synchronise.
void launchCheckBatch(const BatchLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count,
                      cudaStream_t stream);

}  // namespace manipcd::gpu::detail
