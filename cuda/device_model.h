// Flattening of the CPU-side robot and scene into the plain arrays the kernels read (no CUDA
// here: the tests use it on machines without a GPU).
#pragma once

#include <cstdint>
#include <vector>

#include "chain_math.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::gpu::detail {

/// Joints in link order with parents first, boxes in collisionLinks() order, pairs of I as box
/// slots. Throws Error when the robot exceeds the fixed capacities of ChainModel.
ChainModel flattenRobot(const RobotModel& robot);

/// All obstacles' samples concatenated in obstacle order, as float, padded with NaN to whole
/// tiles; bounds of each warp's points (empty warps get inverted bounds that touch nothing).
struct HostPoints {
  std::vector<float> x, y, z;
  std::vector<float> warp_bounds;  ///< 6 per warp: lo xyz, hi xyz
  std::vector<int> obstacle_begin;  ///< num_obstacles + 1
  std::vector<float> obstacle_bounds;  ///< 6 per obstacle: lo xyz, hi xyz (inverted when empty)
  int num_points = 0;
  int num_tiles = 1;
};

HostPoints flattenScene(const Scene& scene, int tile_points, int warp_points);
/// The same into `out`, reusing its buffers (a cloud replaced every frame: no fresh allocation,
/// whose page faults would cost more than the copy).
void flattenScene(const Scene& scene, int tile_points, int warp_points, HostPoints& out);

}  // namespace manipcd::gpu::detail
