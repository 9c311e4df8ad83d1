// Host launcher of the exact-mode batch kernel (layer 3 of style section 4): validates the
// inputs, sizes the grid, checks the shared-memory budget, launches on the caller's stream and
// checks the launch.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

#include "chain_math.h"
#include "exact_model.h"

namespace manipcd::gpu::detail {

/// The scene's exact shapes on the device (HostExactScene uploaded).
struct DeviceExactScene {
  const ExactObstacle* obstacles = nullptr;
  int num_obstacles = 0;
  ExactArrays<float> f;
  ExactArrays<double> d;
};

/// Configurations per block of the exact kernel (one warp each).
inline constexpr int kExactWarps = 8;

/// Variants of the kernel, timed against each other by the benchmark (same keys required);
/// GpuChecker uses the defaults, and the test hook MANIPCD_GPU_EXACT_VARIANT (GpuChecker) selects
/// another so the device tests can check each one.
/// - min_blocks: the register budget as a minimum of resident blocks per SM (__launch_bounds__):
///   1 leaves ptxas free (108 registers on sm_90: 2 blocks of 256 threads, 16 warps per SM), 3
///   caps it at 80 (24 warps, some spills), 4 at 64 (32 warps, more spills).
/// - warp_chain: the forward kinematics' chain step (each link's pose = parent's pose x its own
///   transform) by 12 lanes, one entry of the 3x4 result each, instead of lane 0 alone.
inline constexpr int kExactMinBlocksVariants[] = {1, 3, 4};
// 4w: the fastest on every built-in scene of the H100 run of 2026-12-22 (scene 2: 341 M
// configurations/s against 232 for 1w; docs/gpu-notes.md), spills and all.
inline constexpr int kExactDefaultMinBlocks = 4;
inline constexpr bool kExactDefaultWarpChain = true;

struct ExactLaunch {
  const ChainModel* model = nullptr;  ///< device copy
  int num_dof = 0, num_boxes = 0, num_steps = 0, num_pairs = 0;  ///< host copies of its sizes
  /// Device, row-major num_configs x num_dof: exactly one of q (double) and q_f32 (float) is set.
  const double* q = nullptr;
  const float* q_f32 = nullptr;
  int num_configs = 0;
  double margin = 0.0;
  bool self_collision = true;
  /// Device, num_configs entries, each written once: the first colliding pair in the CPU
  /// checker's order as (pair code << 32) | 0xffffffff (codes as envKey/selfKey), or kNoHit.
  std::uint64_t* keys = nullptr;
  /// Device, num_configs bytes: 1 where the configuration collides, else 0 (an eighth of the
  /// keys' bytes back over PCIe when no first pair is asked). keys, verdicts or both.
  std::uint8_t* verdicts = nullptr;
  /// Device counter, incremented by the pairs re-decided in double (the caller zeroes it).
  unsigned long long* double_passes = nullptr;
  /// One of kExactMinBlocksVariants.
  int min_blocks = kExactDefaultMinBlocks;
  bool warp_chain = kExactDefaultWarpChain;
};

/// Launches the exact kernel. Throws GpuError on bad arguments or a failed launch; does not
/// synchronise.
void launchExactBatch(const ExactLaunch& a, const DeviceExactScene& s, cudaStream_t stream);

}  // namespace manipcd::gpu::detail
