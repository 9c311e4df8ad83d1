// The batch path: exact verdicts for several configurations at once, one per SIMD lane (the way
// VAMP vectorises over configurations, not over points). Forward kinematics, the stage-1 AABB
// cull of the point index and the box-box SAT run in lanes with the very templates the scalar
// Checker::check runs (link_box_chain.h, sat_lanes.h), so every lane's values are the scalar
// ones (bit for bit, but for the sign of a zero from lanes::absOf, which no comparison sees) and a
// lane's verdict is check()'s. Culls in float lanes (where the ISA has them) only reject what the
// double cull rejects (batch_lanes_impl.h). What the lanes cannot decide (a pair whose
// AABBs meet with an obstacle that is not a box: convex hull, mesh, point cloud) is handed back
// as undecided, and the caller asks check() for that configuration.
//
// Kernels exist for 2 (SSE2), 4 (AVX2) and 8 (AVX-512F) lanes of double, each compiled in a
// translation unit of its own with that ISA and everything in an anonymous namespace, so that no
// shared inline function is emitted with instructions another CPU lacks; the widest one the CPU
// runs is chosen at run time (MANIPCD_BATCH_LANES=1, 2, 4 or 8 overrides: 1 is check() per row).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "collision/link_box_chain.h"
#include "collision/point_box_kernel.h"

namespace manipcd::lanes {

inline constexpr int kMaxDof = 32;
inline constexpr int kMaxWidth = 8;  ///< the widest kernel
/// Rows per kernel call: enough registers of configurations for their rare obstacle pairs to fill
/// a SAT's lanes, and for the call's last, partly filled SAT to be a small share of them
/// (batch_lanes_impl.h's PairQueue; 256 rows ran 2 % faster than 64 on scene 2).
inline constexpr std::size_t kMaxRows = 256;
inline constexpr std::size_t kMaxSteps = 64;
inline constexpr std::size_t kMaxBoxes = 32;

/// Everything a kernel reads, as raw pointers into the Checker's own storage.
struct Plan {
  ChainView chain;
  int dof = 0;
  std::size_t num_obstacles = 0;
  const double* aabb[6] = {};                ///< PointIndex::aabbArrays
  /// Obstacles in small groups of neighbours (a cull before their own AABBs): group g holds
  /// group_members[group_first[g] .. group_first[g + 1]), its AABB is the union of theirs
  /// (group_aabb: min x, y, z, max x, y, z of group g at 6 g ...).
  std::size_t num_groups = 0;
  const std::uint32_t* group_first = nullptr;
  const std::uint32_t* group_members = nullptr;
  const double* group_aabb = nullptr;
  /// The same bounds as floats rounded outward (floatDown, floatUp below), 6 per obstacle
  /// (aabb_f) and per group (group_aabb_f) in group_aabb's order: where a kernel has float lanes
  /// it rejects pairs on these first (batch_lanes_impl.h says why that is exact).
  const float* aabb_f = nullptr;
  const float* group_aabb_f = nullptr;
  const std::uint8_t* box_obstacle = nullptr;  ///< per obstacle: 1 = a box, decided in lanes
  const raw::BoxW<double>* obstacle_box = nullptr;
  const double* obstacle_tol = nullptr;  ///< ObstacleShape::tolerance()
  double margin = 0.0;
  bool self_collision = true;
  std::size_t num_self = 0;
  const std::uint32_t* self_slots = nullptr;  ///< 2 per pair: box indices
  const double* self_reach2 = nullptr;        ///< per pair at `margin`, as checkSelfIndexed's
};

/// Floats with floatDown(x) <= x <= floatUp(x), the nearest such within float range: cull
/// bounds that hold the double ones. NaN gives the bound that rejects nothing (-inf below, +inf
/// above). Used where the plan is made, never in a kernel (so never built with a kernel's ISA).
inline float floatDown(double x) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (!(x >= -kMax)) return -std::numeric_limits<float>::infinity();  // NaN too
  if (x > kMax) return std::numeric_limits<float>::max();
  const float f = static_cast<float>(x);  // in range: one of the two neighbours of x
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity())
                                    : f;
}
inline float floatUp(double x) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (!(x <= kMax)) return std::numeric_limits<float>::infinity();  // NaN too
  if (x < -kMax) return -std::numeric_limits<float>::max();
  const float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

/// A configuration's verdict from a kernel.
enum : std::uint8_t { kFree = 0, kColliding = 1, kUndecided = 2 };

/// Decides `count` (1 .. kMaxRows) configurations, row-major at q (plan.dof values each, already
/// validated), into out[0 .. count). When `first` is given, first[i] receives the first
/// colliding pair of a kColliding lane in check()'s order as a code: b * num_obstacles + o for
/// box b against obstacle o, num_boxes * num_obstacles + s for self pair s; -1 otherwise.
using Kernel = void (*)(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
                        std::int32_t* first);

struct KernelInfo {
  int width = 1;              ///< lanes of double; 1: no kernel (check() per row)
  const char* isa = "scalar";
  Kernel run = nullptr;
};

/// The kernel for `width` lanes (2, 4, 8), or {1, "scalar", nullptr} when this CPU or this build
/// lacks its ISA.
KernelInfo kernelFor(int width);
/// The widest kernel this CPU runs, unless MANIPCD_BATCH_LANES names another (read once).
KernelInfo bestKernel();
/// Whether a plan with these sizes fits the kernels' stack arrays.
inline bool fits(int dof, std::size_t steps, std::size_t boxes) {
  return dof <= kMaxDof && steps <= kMaxSteps && boxes <= kMaxBoxes;
}

// One per ISA translation unit (batch_lanes_<isa>.cpp).
void runLanes2(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
               std::int32_t* first);
void runLanes4(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
               std::int32_t* first);
void runLanes8(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
               std::int32_t* first);

}  // namespace manipcd::lanes
