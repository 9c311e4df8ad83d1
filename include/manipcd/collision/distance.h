// Signed distances for planners: each link box against the obstacles' sample points, and link
// boxes against each other over the self-collision set I (issue 8; the paper's future work).
//
// What the sampled distance means. Let L be a link box (grown by the margin), ∂O the surface of
// obstacle O and S ⊂ ∂O its samples, with covering radius ρ: every x ∈ ∂O has a sample s with
// |x - s| <= ρ (SurfaceSamples::covering_radius; a bound when covering_radius_is_bound, i.e.
// subdivision sampling). The sampled distance is d_s = min over s ∈ S of dist(s, L). If L lies
// outside the obstacle solid, the true distance d_true = dist(L, O) = min over x ∈ ∂O of
// dist(x, L) (the closest point of a solid to a set outside it lies on its surface) satisfies
//     d_s - ρ <= d_true <= d_s.
// Upper bound: S ⊂ ∂O, so the minimum over ∂O is at most the minimum over S. Lower bound: take x*
// on ∂O with dist(x*, L) = d_true and a sample s with |s - x*| <= ρ; dist(·, L) is 1-Lipschitz,
// so d_s <= dist(s, L) <= dist(x*, L) + ρ = d_true + ρ. A planner that keeps d_s > ρ therefore
// keeps the exact obstacle surface away from the link. The argument needs L outside O: a link
// wholly inside an obstacle, touching no sample, gets d_s > 0 (Request::certified's centre test
// catches that case). d_s <= 0 means some sample lies in L; it is then minus that sample's depth
// (its smallest face slack), not the penetration depth of the two solids.
//
// Conventions (Bullet's, as Contact in checker.h): the witness point on the obstacle (or on the
// second link) is p_W, the unit normal points from it toward the link, and the point on the link
// is p_link_W = p_W + normal_W * distance; distance < 0 means penetration. Metres, world frame,
// robot base at the world origin, boxes from the same forward kinematics as Checker's points path.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

struct DistanceRequest {
  /// Link boxes are grown by this much (metres, >= 0) on every face before measuring, as
  /// Request::margin does: distances are to the grown boxes.
  double margin = 0.0;
  bool obstacles = true;       ///< link boxes against the obstacle samples
  bool self_collision = true;  ///< link pairs of the set I
  /// Prune with the scene's point index (bounded searches of growing radius over its cells).
  /// false: every sample against every box, the reference; both give the same distances and
  /// witnesses (ties broken by the smallest sample index).
  bool use_index = true;
};

/// Distance from a link box to one obstacle's samples (or, as a per-link minimum, to all).
struct SampleDistance {
  int link = -1;      ///< RobotModel::links index
  int obstacle = -1;  ///< -1 when there is no sample at all
  std::int64_t point = -1;  ///< witness sample, index within Obstacle::samples
  /// Signed: > 0 the witness sample is outside the box by that Euclidean distance (the norm of
  /// its clamped excess over the half extents in box coordinates); <= 0 it is inside, and this
  /// is minus its smallest face slack. +inf when there is no sample. For a point cloud of balls
  /// (Obstacle::cloud_radius r > 0) the radius is subtracted and p_W is the ball's point toward
  /// the box.
  double distance = std::numeric_limits<double>::infinity();
  Vec3 p_W = Vec3::Zero();       ///< the witness sample
  Vec3 p_link_W = Vec3::Zero();  ///< the box point closest to it (its projection on the nearest face when inside)
  Vec3 normal_W = Vec3::Zero();  ///< unit, from the sample toward the box
};

/// Exact signed distance between two link boxes.
struct LinkPairDistance {
  int link = -1;        ///< A (the pair's first link)
  int other_link = -1;  ///< B
  /// > 0: Euclidean distance between the boxes; <= 0: minus the penetration depth (the smallest
  /// translation that separates them, = the least overlap over the 15 separating axes).
  double distance = std::numeric_limits<double>::infinity();
  /// Witness on B. Disjoint: the closest point of B. Overlapping: a deepest point of B along the
  /// normal (the centroid of B's support feature in that direction).
  Vec3 p_W = Vec3::Zero();
  /// Witness on A: p_W + normal_W * distance. Disjoint: the closest point of A; overlapping: on
  /// A's support plane against the normal.
  Vec3 p_link_W = Vec3::Zero();
  Vec3 normal_W = Vec3::Zero();  ///< unit, from B toward A (moving A along it separates them)
};

struct DistanceResult {
  /// One entry per (collision link, obstacle), link-major: index = slot * numObstacles + o, where
  /// slot is the link's position in RobotModel::collisionLinks().
  std::vector<SampleDistance> link_obstacle;
  /// One entry per collision link: the smallest of its row of link_obstacle.
  std::vector<SampleDistance> per_link;
  /// One entry per pair of the set I, in RobotModel::selfCollisionPairs() order.
  std::vector<LinkPairDistance> self;

  /// The smallest per_link entry (distance +inf when none was computed).
  SampleDistance minObstacle() const;
  /// The smallest self entry (distance +inf when none was computed).
  LinkPairDistance minSelf() const;
};

/// Signed distance from the box to p_W: the closed form per point described above. Outputs the
/// closest box point and the unit normal from p_W toward the box (for a point inside, minus the
/// outward normal of the face with the smallest slack, first such face on ties).
double pointBoxSignedDistance(const Obb& box_W, const Vec3& p_W, Vec3* p_box_W = nullptr,
                              Vec3* normal_W = nullptr);

/// Exact signed distance between two boxes given in the same frame. Disjoint (some of the 15
/// separating axes has a positive gap): the least of the 8 + 8 vertex-to-box distances and the
/// 12 x 12 edge-edge segment distances, which contains the closest pair of any two convex
/// polytopes (a vertex against a face or an edge against an edge). Otherwise minus the least
/// overlap over the 15 axes (parallel edge pairs skipped), which is the exact penetration depth
/// because the faces of the Minkowski difference of two boxes have exactly those normals.
/// link/other_link are left at -1.
LinkPairDistance boxBoxSignedDistance(const Obb& a_W, const Obb& b_W);

/// Distance queries of one robot against one static scene. Construction builds the point index;
/// compute() is const and thread-safe.
class DistanceQuery {
 public:
  DistanceQuery(const RobotModel& robot, const Scene& scene);
  ~DistanceQuery();
  DistanceQuery(DistanceQuery&&) noexcept;
  DistanceQuery& operator=(DistanceQuery&&) noexcept;

  /// q: size numDof(), validated by the caller (RobotModel::checkConfiguration). Throws Error on a
  /// wrong size or a margin that is negative or not finite. Lists not asked for stay empty.
  DistanceResult compute(std::span<const double> q, const DistanceRequest& request = {}) const;

  /// The world boxes (grown by margin) that compute() measures, in collisionLinks() order.
  std::vector<Obb> linkBoxes(std::span<const double> q, double margin = 0.0) const;

  const RobotModel& robot() const;
  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd
