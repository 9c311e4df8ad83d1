// Raw layer of the exact narrow phase: separating-axis tests of a link box against a convex
// polytope, a box or a triangle, on plain arrays (no Eigen, no allocation) so that the same code
// compiles for the CPU (double) and the GPU (float, then double for the undecided cases).
//
// Exactness. Two convex polytopes are disjoint iff the origin lies outside their Minkowski
// difference, itself a convex polytope whose facet normals are among: the face normals of either
// solid and the cross products of one edge direction of each (non-parallel pairs; a parallel pair
// gives no facet). So testing exactly these axes decides the pair. An axis is any direction here,
// not necessarily unit: every projection on it is computed from the stored geometry and the
// computed axis alike, so a rounding error in the axis itself only means another (valid) axis was
// tested. What remains is the rounding of the projections: with coordinates of size S the
// computed gap on an axis L is the true gap of a geometry moved by at most about 1e-15 S, so a
// pair is reported separated only when gap > tol * |L| with tol above that (kSatTolerance): a
// separated verdict is then always true (no missed collision from round-off), and an overlapping
// verdict can only be false for solids closer than tol (plus the axis-set slack below).
//
// Touching (gap exactly 0) counts as overlapping: the solids are closed sets.
#pragma once

#include "collision/point_box_kernel.h"

namespace manipcd::raw {

/// Absolute part of the separation tolerance (metres); the relative part is 1e-14 of the
/// coordinates' size. See the file comment.
inline constexpr double kSatTolerance = 1e-12;

/// A convex solid's SAT data in a frame F, as structure-of-arrays views. Face axes and edge
/// directions are unique up to sign (duplicates only cost time) and need not be unit.
template <typename T>
struct ConvexView {
  const T* vx;
  const T* vy;
  const T* vz;
  int num_vertices;
  const T* fx;  ///< face normal axes
  const T* fy;
  const T* fz;
  int num_faces;
  const T* ex;  ///< edge directions
  const T* ey;
  const T* ez;
  int num_edges;
};

enum class SatVerdict : int {
  kSeparated = 0,    ///< some axis separates by more than tol (+ band)
  kOverlapping = 1,  ///< no axis separates by more than tol (- band)
  kUndecided = 2,    ///< only with band > 0: some axis is within the band of the threshold
};

/// What a tracking test reports. Separated: `axis` (unit, frame F) separates, the link box lies
/// on its positive side, `gap` metres beyond the obstacle. Overlapping: `axis` (unit, F) is the
/// tested axis of least overlap, oriented from the obstacle toward the link (the contact normal),
/// and `depth` that overlap in metres (>= -tol): moving the link by depth * axis separates the
/// solids' projections on it.
template <typename T>
struct SatOut {
  T axis[3];
  T gap;    ///< separated: the separation on axis (> tol)
  T depth;  ///< overlapping: the least overlap (>= -tol)
};

namespace sat_detail {

template <typename T>
MANIPCD_HD inline T absT(T x) {
  return x < T(0) ? -x : x;
}

template <typename T>
struct AxisState {
  T best_overlap;  // least overlap so far (metres), with its oriented unit axis
  T best_axis[3];
  bool undecided;
};

/// One axis L (frame F, any length): the link box's interval is [-rb, rb] and the obstacle's
/// [lo_o, hi_o], both projections relative to the link centre (so scaled by |L|). True when L
/// separates by more than tol (+ band).
///
/// The band must also cover the rounding of the axis itself: a float pass tests the axis L~
/// computed from rounded inputs, not the double pass's L, and |L~ - L| is about eps times the
/// product of the factors' lengths (`factors`, 0 for a face axis), not eps |L|: for nearly
/// parallel edges |L| is tiny and the separations on L~ and L differ by up to about
/// (coordinates' size) x |L~ - L|, far more than band |L|. So the undecided zone is
/// band x max(|L|, factors), and an axis that is zero in this precision (exactly parallel edges
/// here, perhaps not in double) is undecided under a band. With band = 0 none of this applies.

template <typename T, bool kTrack>
MANIPCD_HD inline bool testAxis(T lx, T ly, T lz, T rb, T lo_o, T hi_o, T tol, T band,
                                T factors, AxisState<T>& st, SatOut<T>* out) {
  const T len2 = lx * lx + ly * ly + lz * lz;
  if (!(len2 > T(0))) {  // a zero axis (parallel edges) tests nothing
    if (band > T(0)) st.undecided = true;
    return false;
  }
  const T len = std::sqrt(len2);
  const T sep_pos = lo_o - rb;   // obstacle above the link
  const T sep_neg = -rb - hi_o;  // obstacle below the link
  const T sep = sep_pos > sep_neg ? sep_pos : sep_neg;
  const T thr = tol * len;
  const T zone = band * (factors > len ? factors : len);
  if (sep > thr + zone) {
    if constexpr (kTrack) {
      // The link lies on the positive side of the axis when the obstacle is below it.
      const T s = sep_pos > sep_neg ? T(-1) : T(1);
      out->axis[0] = s * lx / len;
      out->axis[1] = s * ly / len;
      out->axis[2] = s * lz / len;
      out->gap = sep / len;
    }
    return true;
  }
  if (sep > thr - zone) st.undecided = true;
  if constexpr (kTrack) {
    // Overlap on this axis is -sep; the normal points from the obstacle toward the link.
    const T overlap = -sep / len;
    if (overlap < st.best_overlap) {
      st.best_overlap = overlap;
      const T s = sep_pos > sep_neg ? T(-1) : T(1);
      st.best_axis[0] = s * lx / len;
      st.best_axis[1] = s * ly / len;
      st.best_axis[2] = s * lz / len;
    }
  }
  return false;
}

template <typename T>
MANIPCD_HD inline T boxRadius(const BoxW<T>& b, T lx, T ly, T lz) {
  T r = T(0);
  for (int k = 0; k < 3; ++k)
    r += b.h[k] * absT(b.axis[k][0] * lx + b.axis[k][1] * ly + b.axis[k][2] * lz);
  return r;
}

template <typename T>
MANIPCD_HD inline void convexInterval(const BoxW<T>& b, const ConvexView<T>& P, T lx, T ly, T lz,
                                      T* lo, T* hi) {
  T mn = T(0), mx = T(0);
  for (int i = 0; i < P.num_vertices; ++i) {
    const T d = (P.vx[i] - b.c[0]) * lx + (P.vy[i] - b.c[1]) * ly + (P.vz[i] - b.c[2]) * lz;
    if (i == 0 || d < mn) mn = d;
    if (i == 0 || d > mx) mx = d;
  }
  *lo = mn;
  *hi = mx;
}

template <typename T, bool kTrack>
MANIPCD_HD inline SatVerdict finish(bool separated, const AxisState<T>& st, SatOut<T>* out) {
  if (separated) return SatVerdict::kSeparated;
  if (st.undecided) return SatVerdict::kUndecided;
  if constexpr (kTrack) {
    for (int k = 0; k < 3; ++k) out->axis[k] = st.best_axis[k];
    out->depth = st.best_overlap;
  }
  return SatVerdict::kOverlapping;
}

template <typename T>
MANIPCD_HD inline AxisState<T> freshState() {
  AxisState<T> st{};
  st.best_overlap = T(3e38);  // larger than any overlap, representable in float
  st.undecided = false;
  return st;
}

}  // namespace sat_detail

/// The link box `b` (frame F, already grown by any margin) against the convex solid P (frame
/// F). tol: the separation threshold in metres (kSatTolerance plus 1e-14 of the coordinates'
/// size for double); band: 0 for a definite answer, else the half-width (metres) of the
/// undecided zone around tol that the caller's precision cannot resolve (the GPU's float pass).
/// With kTrack, *out receives the certificate (separating axis) or the least-overlap axis.
template <typename T, bool kTrack = false>
MANIPCD_HD inline SatVerdict satBoxConvex(const BoxW<T>& b, const ConvexView<T>& P, T tol, T band,
                                          SatOut<T>* out = nullptr) {
  using namespace sat_detail;
  AxisState<T> st = freshState<T>();
  T lo, hi;
  // The box's own face normals.
  for (int k = 0; k < 3; ++k) {
    const T lx = b.axis[k][0], ly = b.axis[k][1], lz = b.axis[k][2];
    convexInterval(b, P, lx, ly, lz, &lo, &hi);
    if (testAxis<T, kTrack>(lx, ly, lz, b.h[k], lo, hi, tol, band, T(0), st, out))
      return SatVerdict::kSeparated;
  }
  // The polytope's face normals.
  for (int f = 0; f < P.num_faces; ++f) {
    const T lx = P.fx[f], ly = P.fy[f], lz = P.fz[f];
    convexInterval(b, P, lx, ly, lz, &lo, &hi);
    if (testAxis<T, kTrack>(lx, ly, lz, boxRadius(b, lx, ly, lz), lo, hi, tol, band, T(0), st,
                            out))
      return SatVerdict::kSeparated;
  }
  // Box edge x polytope edge.
  for (int k = 0; k < 3; ++k)
    for (int e = 0; e < P.num_edges; ++e) {
      // |u| = 1 for the box axes, so the factors' product is |e| (needed only under a band).
      const T factors = band > T(0) ? std::sqrt(P.ex[e] * P.ex[e] + P.ey[e] * P.ey[e] +
                                                P.ez[e] * P.ez[e])
                                    : T(0);
      const T* u = b.axis[k];
      const T lx = u[1] * P.ez[e] - u[2] * P.ey[e];
      const T ly = u[2] * P.ex[e] - u[0] * P.ez[e];
      const T lz = u[0] * P.ey[e] - u[1] * P.ex[e];
      convexInterval(b, P, lx, ly, lz, &lo, &hi);
      if (testAxis<T, kTrack>(lx, ly, lz, boxRadius(b, lx, ly, lz), lo, hi, tol, band, factors,
                              st, out))
        return SatVerdict::kSeparated;
    }
  return finish<T, kTrack>(false, st, out);
}

/// The link box `b` against another box `o` (both frame F): the same 15 axes as satBoxConvex
/// with o's 8 corners, in closed form. Every projection is taken on the computed axis from the
/// stored axes of both boxes (no orthonormality identity), so errors scale with |L| even for
/// nearly parallel edges.
template <typename T, bool kTrack = false>
MANIPCD_HD inline SatVerdict satBoxBox(const BoxW<T>& b, const BoxW<T>& o, T tol, T band,
                                       SatOut<T>* out = nullptr) {
  using namespace sat_detail;
  AxisState<T> st = freshState<T>();
  const T t[3] = {o.c[0] - b.c[0], o.c[1] - b.c[1], o.c[2] - b.c[2]};
  // factors: 0 for a face axis, 1 for the cross product of two unit axes.
  auto test = [&](T lx, T ly, T lz, T factors) {
    const T d = t[0] * lx + t[1] * ly + t[2] * lz;
    const T ro = boxRadius(o, lx, ly, lz);
    return testAxis<T, kTrack>(lx, ly, lz, boxRadius(b, lx, ly, lz), d - ro, d + ro, tol, band,
                               factors, st, out);
  };
  for (int k = 0; k < 3; ++k)
    if (test(b.axis[k][0], b.axis[k][1], b.axis[k][2], T(0))) return SatVerdict::kSeparated;
  for (int k = 0; k < 3; ++k)
    if (test(o.axis[k][0], o.axis[k][1], o.axis[k][2], T(0))) return SatVerdict::kSeparated;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const T* u = b.axis[i];
      const T* v = o.axis[j];
      if (test(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0],
               T(1)))
        return SatVerdict::kSeparated;
    }
  return finish<T, kTrack>(false, st, out);
}

/// The link box against one triangle (frame F): 13 axes (3 box normals, the triangle's normal,
/// 9 edge cross products). The triangle is a surface: a box wholly inside a closed mesh meets no
/// triangle (the caller's containment test covers that).
template <typename T, bool kTrack = false>
MANIPCD_HD inline SatVerdict satBoxTriangle(const BoxW<T>& b, const T* p0, const T* p1,
                                            const T* p2, T tol, T band,
                                            SatOut<T>* out = nullptr) {
  const T vx[3] = {p0[0], p1[0], p2[0]}, vy[3] = {p0[1], p1[1], p2[1]},
          vz[3] = {p0[2], p1[2], p2[2]};
  const T e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const T e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  const T ex[3] = {e1[0], e2[0], p2[0] - p1[0]}, ey[3] = {e1[1], e2[1], p2[1] - p1[1]},
          ez[3] = {e1[2], e2[2], p2[2] - p1[2]};
  const T nx[1] = {e1[1] * e2[2] - e1[2] * e2[1]}, ny[1] = {e1[2] * e2[0] - e1[0] * e2[2]},
          nz[1] = {e1[0] * e2[1] - e1[1] * e2[0]};
  const ConvexView<T> P{vx, vy, vz, 3, nx, ny, nz, 1, ex, ey, ez, 3};
  return satBoxConvex<T, kTrack>(b, P, tol, band, out);
}

}  // namespace manipcd::raw
