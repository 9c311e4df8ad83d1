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

  /// Convex hull of a vertex set (Qhull). Coplanar facets are merged so a box gives 6 planes.
  /// Throws Error naming `what` if there are fewer than 4 points or the set is flat.
  static Polyhedron fromConvexHull(std::span<const Vec3> points, const std::string& what);

  /// Throws Error naming `what` when the system is empty, unbounded, has non-finite or zero-norm
  /// rows, or encloses (almost) no volume (Chebyshev radius below `min_radius` metres).
  void validate(const std::string& what, double min_radius = 1e-9) const;
};

}  // namespace manipcd
