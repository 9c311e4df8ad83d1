// Method 1 (paper section III): two convex polyhedra intersect iff the stacked system (eq. 4) is
// feasible; when it is not, Farkas's lemma (eq. 5) gives a certificate.
#pragma once

#include "manipcd/core/types.h"
#include "manipcd/geometry/polyhedron.h"

namespace manipcd {

/// The answer of method 1 together with a certificate that can be checked independently.
///
/// Solved as the LP  min_{y,t} t  s.t.  M y - t 1 <= h  (M = [A; C], h = [b; d], unit rows),
/// whose optimum t* is minus the radius of the largest ball inside both polyhedra when they
/// overlap, and a positive separation measure when they do not. Its dual
///   max -h^T w  s.t.  M^T w = 0, 1^T w = 1, w >= 0
/// yields the Farkas vector directly: when t* > 0, h^T w = -t* < 0.
struct IntersectionResult {
  bool intersecting = false;
  /// t* in metres (<= 0 when intersecting). Rows are unit normals, so -t* is a true ball radius.
  double depth = 0.0;
  /// When intersecting: a point with M y <= h (up to `residual`).
  Vec3 witness = Vec3::Zero();
  /// When not intersecting: w >= 0 with M^T w = 0 (up to `residual`) and h^T w < 0.
  VecX farkas;
  /// Largest violation of the returned certificate's equalities/inequalities.
  double residual = 0.0;
};

/// Solves eq. 4 for P and Q (both in the same frame). Exact up to ~1e-12 m for well-scaled input;
/// `touch_tolerance` decides whether touching (|t*| <= tol) counts as intersecting (it does).
IntersectionResult intersectPolyhedra(const Polyhedron& P, const Polyhedron& Q,
                                      double touch_tolerance = 1e-12);

/// The same LP for an arbitrary stacked system M y <= h with unit rows (used by validation).
IntersectionResult solveStackedSystem(const MatX3& M, const VecX& h,
                                      double touch_tolerance = 1e-12);

/// Independent checks of a result's certificate (for tests and `validate`): the witness satisfies
/// M y <= h + tol, or the Farkas vector satisfies w >= -tol, |M^T w| <= tol, h^T w < 0.
bool verifyWitness(const MatX3& M, const VecX& h, const Vec3& y, double tol);
bool verifyFarkas(const MatX3& M, const VecX& h, const VecX& w, double tol);

}  // namespace manipcd
