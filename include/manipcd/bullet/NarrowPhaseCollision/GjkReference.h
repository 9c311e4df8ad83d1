// The validation oracle: Bullet's GJK + EPA on exact convex geometry with zero margins.
#pragma once

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>

#include <memory>
#include <span>

#include "manipcd/core/types.h"

namespace manipcd {

/// Signed distance between two convex shapes, from btGjkPairDetector with btVoronoiSimplexSolver
/// and btGjkEpaPenetrationDepthSolver, ClosestPointInput::m_maximumDistanceSquared =
/// BT_LARGE_FLOAT, collected by btPointCollector (Bullet's float64 libraries).
struct GjkDistance {
  bool valid = false;  ///< false when GJK/EPA returned no result
  /// > 0: separation (Euclidean distance); <= 0: penetration depth along normal_W, as EPA
  /// estimates it. Metres.
  double distance = 0.0;
  Vec3 p_on_b_W = Vec3::Zero();       ///< closest / deepest point on B, world frame
  Vec3 normal_on_b_W = Vec3::Zero();  ///< from B toward A
};

/// The GJK characterisation for the shapes manipcd validates (docs/validation.md): on box links
/// against the scene obstacles, method 1 agreed with this reference on every pair with
/// |distance| >= kGjkToleranceBand; verdicts are compared only outside the band and any
/// disagreement inside it is reported separately, not counted as an error.
inline constexpr double kGjkToleranceBand = 1e-9;

/// Distance between A at X_WA and B at X_WB. Throws Error when either margin is not 0 (a margin
/// fattens a hull by that much, or rounds a btBoxShape's corners: the answer would be about
/// another solid).
GjkDistance gjkSignedDistance(const btConvexShape& a, const Iso3& X_WA, const btConvexShape& b,
                              const Iso3& X_WB);

/// A btConvexHullShape of exactly these vertices (frame of the vertices), margin 0. Never passed
/// through optimizeConvexHull or initializePolyhedralFeatures (btConvexHullComputer would snap
/// vertices to a grid).
std::unique_ptr<btConvexHullShape> makeReferenceHull(std::span<const Vec3> vertices);

}  // namespace manipcd
