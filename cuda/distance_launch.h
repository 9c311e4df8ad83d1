// Host launcher of the batched distance kernels (layer 3 of style section 4): validates inputs,
// sizes the grid, launches on the caller's stream and checks the launch.
#pragma once

#include <cuda_runtime_api.h>

#include "chain_math.h"

namespace manipcd::gpu::detail {

/// The one place the distance kernels' shape lives. A block owns one tile of kTilePoints samples
/// (kPointsPerThread per thread, in registers) and a chunk of kConfigsPerBlock configurations
/// whose boxes sit in shared memory.
struct DistanceTuning {
  static constexpr int kThreads = 256;
  static constexpr int kPointsPerThread = 8;
  static constexpr int kWarpPoints = 32 * kPointsPerThread;
  static constexpr int kTilePoints = kThreads * kPointsPerThread;
  static constexpr int kConfigsPerBlock = 16;
  static constexpr int kFkThreads = 128;
  /// Floats per box: rows (axis_k, -axis_k . c) for k = 0..2, then h_0..h_2 and one pad.
  static constexpr int kBoxFloats = 16;
};

struct DistanceLaunch {
  const ChainModel* model = nullptr;  ///< device copy
  int num_dof = 0, num_boxes = 0;     ///< host copies of the model's sizes
  const double* q = nullptr;          ///< device, num_configs x num_dof, row-major
  int num_configs = 0;
  double margin = 0.0;
  float* boxes = nullptr;  ///< device scratch: num_configs x num_boxes x kBoxFloats
  const float* x = nullptr;  ///< device samples, num_tiles * kTilePoints (NaN padding)
  const float* y = nullptr;
  const float* z = nullptr;
  int num_points = 0;
  int num_tiles = 1;
  /// Device, num_configs x num_boxes: per entry (order-preserving bits of the float distance) << 32
  /// | global sample index; the least key is the least (distance, index). ~0: no sample.
  unsigned long long* keys = nullptr;
};

/// Resets keys to ~0, runs forward kinematics and the distance kernel. Throws GpuError on bad
/// arguments or a failed launch. Does not synchronise.
void launchDistanceBatch(const DistanceLaunch& a, cudaStream_t stream);

/// Order-preserving map of a float's bits to an unsigned integer (and back): a < b iff
/// orderedBits(a) < orderedBits(b), for every non-NaN float.
MANIPCD_HD inline unsigned int orderedBits(unsigned int bits) {
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}
MANIPCD_HD inline unsigned int unorderedBits(unsigned int ordered) {
  return (ordered & 0x80000000u) ? (ordered & 0x7fffffffu) : ~ordered;
}

}  // namespace manipcd::gpu::detail
