// `manipcd validate`: every method against Bullet's GJK + EPA on the exact geometry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::sim {

/// Rows of ValidationReport::obstacle and ::self.
inline constexpr int kObstacleRows = 4, kSelfRows = 3;

struct ValidationOptions {
  std::size_t configs = 2000;  ///< random configurations, uniform within the joint limits
  std::uint64_t seed = 1;      ///< configuration i is drawn from its own stream (seed, i)
  int threads = 1;             ///< results do not depend on it
  /// Pairs whose reference distance has |d| < band are compared, but a disagreement there is
  /// counted as in_band, not as FP/FN (GJK/EPA and the LP both resolve contact only to ~1e-12).
  double band = 1e-9;
  /// Sampling-density study (points and certified against the reference) at these subdivision
  /// levels n; empty: none. n = 10 is the paper's 11 x 11 grid per face.
  std::vector<int> density_subdivisions;
  /// Configurations for the density study (the first ones of the main run), 0 = all.
  std::size_t density_configs = 0;
  /// Mesh obstacles: FCL's BVH collision as the reference (when built with FCL), the referee
  /// settling its disagreements with the exact method; false: the referee decides every pair
  /// (what a build without FCL does; slower on large meshes, same verdicts).
  bool use_fcl = true;
};

/// A confusion matrix against the reference; "positive" = colliding.
struct Confusion {
  std::uint64_t tp = 0, fp = 0, fn = 0, tn = 0;
  std::uint64_t in_band = 0;  ///< disagreements with |d_ref| < band (not in fp/fn)
  void merge(const Confusion& o);
  std::uint64_t total() const { return tp + fp + fn + tn + in_band; }
};

struct MethodStats {
  std::string name;
  Confusion pairs, configs;
  /// Largest |d_ref| (metres) over pairs where the method disagrees with the reference (0 if
  /// none): for the exact methods, the signed-distance width of their disagreement.
  double max_disagreement_distance = 0.0;
  /// Over false-negative pairs: the deepest reference penetration (-d_ref, metres) and the sum.
  double max_fn_depth = 0.0, sum_fn_depth = 0.0;
  /// Over false-positive pairs: the largest reference separation d_ref (metres).
  double max_fp_distance = 0.0;
  void merge(const MethodStats& o);
};

/// How the reference decided the pairs of non-convex (mesh) obstacles.
struct MeshReferenceCounts {
  /// Pairs (past the AABB prefilter) queried with FCL 0.7's box against the surface's BVH.
  std::uint64_t fcl_calls = 0;
  /// Of those, pairs where FCL and the exact method disagreed: each settled by the referee
  /// (sim/referee.h: every triangle clipped by the box, containment by ray parity for closed
  /// meshes), whose verdict is the reference.
  std::uint64_t settled = 0;
  /// Settled pairs that only containment decided (a box wholly inside a closed mesh: FCL sees
  /// surfaces, so these disagree with it by construction).
  std::uint64_t containment = 0;
  /// Settled pairs where the referee overruled FCL.
  std::uint64_t fcl_overruled = 0;
  /// Pairs decided by the referee alone (a build without FCL).
  std::uint64_t referee_calls = 0;
  /// Pairs where FCL and the exact method agreed but the referee's distance, taken because
  /// another method disagreed, says the opposite by more than the band (0 unless a reference
  /// is wrong; counted, reported, and failing `manipcd validate`).
  std::uint64_t inconsistent = 0;
  void merge(const MeshReferenceCounts& o);
};

struct DensityRow {
  int subdivisions = 0;
  std::size_t points = 0;          ///< samples in the scene
  double covering_radius = 0.0;    ///< largest ρ over the obstacles (metres)
  MethodStats points_method, certified;
};

struct ValidationReport {
  std::string scene;
  std::size_t configs = 0;
  std::uint64_t seed = 0;
  std::size_t links = 0, obstacles = 0, self_pairs = 0;
  double band = 0.0;
  /// Pairs where GJK+EPA in the two argument orders disagreed on the verdict, or reported a
  /// separation whose own normal does not separate the vertices; each was decided by an exact
  /// certificate checked by arithmetic (a common point, or a Farkas vector).
  std::uint64_t reference_conflicts = 0;
  /// Conflicts without a checkable certificate (counted as colliding).
  std::uint64_t reference_failures = 0;
  std::uint64_t gjk_calls = 0;  ///< pairs that passed the exact AABB prefilter (2 GJK queries each)
  /// Mesh obstacles' reference: "fcl-bvh+referee", "referee" (built without FCL), "" (no mesh).
  std::string mesh_reference;
  MeshReferenceCounts mesh;
  std::vector<MethodStats> obstacle;     ///< exact, lp, points, certified
  std::vector<MethodStats> self;         ///< exact, lp, sat
  std::vector<DensityRow> density;
  double seconds = 0.0;

  const MethodStats& obstacleMethod(const std::string& name) const;
};

/// Runs the comparison. Per configuration and link–obstacle pair: for a convex obstacle the
/// reference is GJK + EPA (margins 0) between the link box and the obstacle's exact convex solid,
/// queried in both argument orders (see reference_conflicts for what happens when they
/// disagree); for a non-convex (mesh) obstacle it is FCL's box-against-BVH collision, with every
/// disagreement between FCL and the exact method settled by the referee of sim/referee.h (see
/// MeshReferenceCounts; without FCL the referee decides every pair), and the distance of a mesh
/// pair is its box-growth distance (boxGrowthDistance). References are taken only for pairs
/// whose world AABBs, the obstacle's grown by its ρ + 1e-6 m, overlap; every other pair is
/// separated by more than ρ, so the reference says free without a query (an exact prefilter:
/// no method may report such a pair, and one that does is counted as a false positive). Method 1
/// (lp) sees a non-convex obstacle's convex hull, so its false alarms there are expected.
/// Methods run through Checker: exact (the default), lp (method 1), points (method 2, IV-B),
/// points certified (self-collision off). Self pairs in I against GJK on the same boxes: exact
/// (Checker's exact self pairs), method 1 and the paper's SAT on the link boxes.
ValidationReport runValidation(const RobotModel& robot, const Scene& scene,
                               const ValidationOptions& options);

}  // namespace manipcd::sim
