// Convex polyhedra in half-space form {y : A y <= b} (the paper's eq. 1-2).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/obb.h"

namespace manipcd {

/// A bounded convex polyhedron. Each row of A is a unit outward face normal, so A y - b is the
/// signed distance of y to each face plane (negative inside). The vertices are kept when known
/// (from a box or a hull) so that Bullet's GJK and the renderer see the same exact solid.
struct Polyhedron {
  MatX3 A;                     ///< p x 3, unit rows
  VecX b;                      ///< p
  std::vector<Vec3> vertices;  ///< in the same frame as A, b; may be empty if unknown

  int numPlanes() const { return static_cast<int>(A.rows()); }

  /// max_i (A_i p - b_i): <= 0 inside, > 0 outside (a lower bound of the Euclidean distance).
  double maxSlack(const Vec3& p) const;
  bool contains(const Vec3& p, double tolerance = 0.0) const { return maxSlack(p) <= tolerance; }

  /// Paper eq. 6: [A b]_W = [A b]_F X_FW, i.e. the same solid expressed in frame W given X_WF.
  Polyhedron transformed(const Iso3& X_WF) const;

  /// The 6 planes of a box (in the box's frame F).
  static Polyhedron fromObb(const Obb& box);

  /// Convex hull of a vertex set (Qhull, default options: coplanar facets merged, so a box's
  /// corners give exactly 6 planes). Offsets are refitted so that every input point satisfies
  /// contains(p, 0); `vertices` holds the hull's extreme points. Throws Error naming `what` if
  /// there are fewer than 4 points, a point is not finite, or the set is flat (hull volume below
  /// 1e-12 diameter^3).
  static Polyhedron fromConvexHull(std::span<const Vec3> points, const std::string& what);

  /// Throws Error naming `what` when A and b disagree in size, there are fewer than 4 planes, a
  /// row is non-finite, zero or not unit (|norm - 1| > 1e-9), the system is empty ("empty"),
  /// encloses (almost) no volume (Chebyshev radius below `min_radius` metres: "degenerate"), or is
  /// unbounded ("unbounded"). Emptiness and radius come from the method-1 LP on A alone; bounded
  /// means the support function is finite along +-x, +-y, +-z (six more small LPs).
  void validate(const std::string& what, double min_radius = 1e-9) const;
};

}  // namespace manipcd
