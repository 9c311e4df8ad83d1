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
  /// t* in metres, evaluated at the returned y. <= touch_tolerance when intersecting (except in
  /// the round-off case described at intersectPolyhedra); > 0 means the polyhedra must both grow
  /// by t* on every face to touch. Rows are unit normals, so -t* is a true ball radius.
  double depth = 0.0;
  /// When intersecting: a point with M y <= h (up to `residual`).
  Vec3 witness = Vec3::Zero();
  /// When not intersecting: w >= 0 with M^T w = 0 (up to `residual`) and h^T w < 0.
  VecX farkas;
  /// Largest violation of the returned certificate's equalities/inequalities.
  double residual = 0.0;
};

/// Solves eq. 4 for P and Q (both in the same frame): intersecting when t* <= touch_tolerance
/// (touching counts). The LP is a dense two-phase simplex with Bland's rule on the dual (4 rows,
/// p + q columns), the basis refactored at every pivot; y and t are its simplex multipliers and
/// depth is re-evaluated at y, so the witness is always exactly as good as `depth` says. Where the
/// primal says t* slightly above touch_tolerance but h^T w < 0 fails (round-off at contact), the
/// pair is reported as intersecting (conservative), with residual = depth.
/// The origin is moved to the vertices' centroid when known, so geometry far from the origin
/// keeps its accuracy. Throws Error("intersectPolyhedra: ...") when the LP is unbounded, which
/// only unbounded input can cause.
///
/// Characterisation (tests/geometry/test_lp_intersection.cpp, 12 000 random OBB pairs, three in
/// four placed at contact by bisection with offsets 1e-15..1e-3 m, parallel and near-parallel
/// faces included; 25 seeds): about 8 % of the pairs get a verdict other than obbsOverlapSat's,
/// all with |t*| < 1e-11 m (largest seen 8e-12 m); certificate residuals stay below 1e-11.
IntersectionResult intersectPolyhedra(const Polyhedron& P, const Polyhedron& Q,
                                      double touch_tolerance = 1e-12);

/// The same LP for an arbitrary stacked system M y <= h with unit rows (at least 4), no origin
/// shift. Throws Error("solveStackedSystem: ...") for bad sizes, non-finite entries or an
/// unbounded LP. With M = A, h = b of one polyhedron, -depth is its Chebyshev radius and the
/// witness its Chebyshev centre.
IntersectionResult solveStackedSystem(const MatX3& M, const VecX& h,
                                      double touch_tolerance = 1e-12);

/// Independent checks of a result's certificate (for tests): the witness satisfies
/// M y <= h + tol, or the Farkas vector satisfies w >= -tol, |M^T w|_inf <= tol, h^T w < 0.
/// (Strictly, w proves emptiness when tol * |y| < -h^T w over the region of interest.)
bool verifyWitness(const MatX3& M, const VecX& h, const Vec3& y, double tol);
bool verifyFarkas(const MatX3& M, const VecX& h, const VecX& w, double tol);

}  // namespace manipcd
