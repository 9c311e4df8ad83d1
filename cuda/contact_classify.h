// The classification of PointSetQuery (layer 1: plain structs and inline math, no CUDA header):
// each point of a set against one box query, in float, as surely meeting the caller's double
// predicate, surely not, or in the band between. The kernels (contact_kernels.cu) and the host
// tests run these same functions, so the tests check the device's decisions on the CPU.
//
// The float arithmetic is bounded, not tuned: every threshold comes from a worst-case error bound
// (below), so the classes are right for any finite input; far from the set's origin the band
// only gets wider (everything becomes band, never wrong).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "collision/point_box_kernel.h"  // MANIPCD_HD

namespace manipcd::gpu::detail {

/// One reported point: index within its set (31 bits) with kBandBit set for a band point, and
/// the float estimate of the smallest face slack min_k (h_k - |u_k|) (metres, >= 0 inside).
/// Layout-identical to the public manipcd::gpu::PointRecord (static_assert in
/// point_set_query.cpp).
struct alignas(8) RawRecord {
  std::uint32_t bits;
  float slack;
};
inline constexpr std::uint32_t kBandBit = 0x80000000u;

/// A set on the device is stored as float(p - origin) (double difference, rounded once), so the
/// float rounding of a point is relative to the set's extent around its origin, not to the
/// point's distance from the world origin. extent >= max_i max_j |p_ij - origin_j| (rounded up).
struct SetFrame {
  double origin[3] = {0, 0, 0};
  double extent = 0.0;
};

/// Where float(p_j - o_j) goes: the one conversion of the host upload and the tests.
inline float toFrame(double p, double o) { return static_cast<float>(p - o); }

/// The frame of n points: origin at the centre of their bounding box, extent the largest
/// coordinate distance from it (rounded up by packClassifyBox). Zero for an empty set.
inline SetFrame frameOf(const double* x, const double* y, const double* z, std::size_t n) {
  SetFrame f;
  if (n == 0) return f;
  const double* v[3] = {x, y, z};
  for (int j = 0; j < 3; ++j) {
    double lo = v[j][0], hi = v[j][0];
    for (std::size_t i = 1; i < n; ++i) {
      lo = std::fmin(lo, v[j][i]);
      hi = std::fmax(hi, v[j][i]);
    }
    f.origin[j] = 0.5 * (lo + hi);
    f.extent = std::fmax(f.extent, std::fmax(f.origin[j] - lo, hi - f.origin[j]));
  }
  return f;
}

/// A box query in the form the classification reads (set frame): row k = (a_k0, a_k1, a_k2,
/// w_k) with w_k = -a_k . (c - o), so v_k = row_k . (q, 1) estimates u_k = a_k . (p - c); a
/// point is outside when some |v_k| > out_k, sure when every |v_k| <= in_k, else band.
struct ClassifyBox {
  float row[3][4];
  float out[3];
  float in[3];  ///< -1 where h_k is too thin for a sure inside (no point is sure)
  float h[3];   ///< float(h_k), for the slack estimate
};

enum PointClass : int { kOutside = 0, kBand = 1, kSure = 2 };

/// The classification of one point q (set frame, float) against box b; *slack receives the float
/// slack estimate min_k (h_k - |v_k|) when the point is not outside. fmaf is correctly rounded on
/// both sides (device instruction, C library), the rest is plain IEEE float: host and device
/// give the same bits.
MANIPCD_HD inline int classifyPoint(const ClassifyBox& b, float qx, float qy, float qz,
                                    float* slack) {
  float a[3];
  for (int k = 0; k < 3; ++k)
    a[k] = fabsf(fmaf(b.row[k][0], qx, fmaf(b.row[k][1], qy, fmaf(b.row[k][2], qz, b.row[k][3]))));
  // A NaN (a non-finite box) fails both comparisons below: band, which the caller re-decides.
  if (a[0] > b.out[0] || a[1] > b.out[1] || a[2] > b.out[2]) return kOutside;
  *slack = fminf(b.h[0] - a[0], fminf(b.h[1] - a[1], b.h[2] - a[2]));
  return (a[0] <= b.in[0] && a[1] <= b.in[1] && a[2] <= b.in[2]) ? kSure : kBand;
}

namespace classify_detail {
// double -> float, saturating to +-inf (a double beyond float's range has no defined conversion).
inline float toFloat(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);  // NaN stays NaN
}
inline float roundUp(double v) {
  float f = toFloat(v);
  if (static_cast<double>(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return std::nextafter(f,
                        std::numeric_limits<float>::infinity());  // one more: v itself was rounded
}
inline float roundDown(double v) {
  float f = toFloat(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return std::nextafter(f, -std::numeric_limits<float>::infinity());
}
}  // namespace classify_detail

/// Packs the box (centre c, unit axes axis[k], half extents h, Euclidean reach, all in the
/// set's world frame, double) for a set with frame f. *slack_tol receives a bound on |float
/// slack - double slack| for every point not classified outside.
///
/// The bound. Let u_k = a_k . (p - c) exactly, û_k the CPU's double value of it
/// (raw::toBoxFrame), v_k the float value above, n_k = sum_j |a_kj|, L = f.extent,
/// C = max_j |c_j - o_j|, ε = 2^-24 (float rounding). q_j = float(p_j - o_j) is off by at most
/// (ε + 2^-52)|p_j - o_j|; the rounded row entries by ε|a_kj|; w_k by (ε + 2^-49) n_k C; the
/// three fmaf by ε times their partial sums, each at most n_k (L + C) (1 + 3ε). Summed (first
/// order, the second-order terms are below 1e-6 of it): |v_k - u_k| <= ε n_k (5L + 4C)
/// (1 + 1e-6); the CPU's own rounding, |û_k - u_k| <= 2^-51 n_k (L + C), is below 1e-7 of that.
/// E_k = 4 ε n_k (5L + 4C) + 2^-40 (h_k + reach) + 1e-35 therefore exceeds 2 |v_k - û_k|.
///  - outside => the double predicate fails: out_k >= h_k + reach + E_k, so |v_k| > out_k gives
///    |û_k| > h_k + reach + E_k / 2: outside the box grown by reach on every face, which holds
///    the Euclidean reach-neighbourhood (the 2^-40 term covers the rounding of the CPU's
///    distance, at most 4e-16 reach).
///  - sure => the double predicate holds: in_k <= h_k - E_k, so |û_k| < h_k on every axis:
///    inside the box (distance 0, within any reach).
///  - slack: float(h_k) and the float subtraction add at most ε (2h_k + reach + E_k) (1 + 1e-6),
///    the CPU's subtraction 2^-53 of that; tol = max_k E_k + 2^-21 (h_k + reach + E_k) is at
///    least twice the sum.
/// Thresholds are rounded outward to float (roundUp/roundDown step one float further, for the
/// double rounding of h + reach + E itself).
inline ClassifyBox packClassifyBox(const double c[3], const double axis[3][3], const double h[3],
                                   double reach, const SetFrame& f, double* slack_tol) {
  using namespace classify_detail;
  constexpr double kEps = 1.0 / 16777216.0;               // 2^-24
  constexpr double kUp = 1.0 + 1.0 / 1125899906842624.0;  // 1 + 2^-50: rounding of L and C
  double C = 0.0;
  for (int j = 0; j < 3; ++j) C = std::fmax(C, std::fabs(c[j] - f.origin[j]));
  C *= kUp;
  const double L = f.extent * kUp;
  ClassifyBox b{};
  double tol = 0.0;
  for (int k = 0; k < 3; ++k) {
    double n1 = 0.0, w = 0.0;
    for (int j = 0; j < 3; ++j) {
      n1 += std::fabs(axis[k][j]);
      w -= axis[k][j] * (c[j] - f.origin[j]);
      b.row[k][j] = toFloat(axis[k][j]);
    }
    b.row[k][3] = toFloat(w);
    const double E = 4.0 * kEps * n1 * (5.0 * L + 4.0 * C) + 0x1p-40 * (h[k] + reach) + 1e-35;
    b.out[k] = roundUp(h[k] + reach + E);
    b.in[k] = h[k] - E > 0.0 ? roundDown(h[k] - E) : -1.0f;
    b.h[k] = toFloat(h[k]);
    tol = std::fmax(tol, E + 0x1p-21 * (h[k] + reach + E));
  }
  // A non-finite box: its NaN rows or thresholds make points band (or outside where a finite
  // axis proves it, as the double test finds too); no slack is trusted.
  bool finite = std::isfinite(reach) && std::isfinite(tol);
  for (int k = 0; k < 3; ++k) {
    finite = finite && std::isfinite(c[k]) && std::isfinite(h[k]);
    for (int j = 0; j < 3; ++j) finite = finite && std::isfinite(axis[k][j]);
  }
  if (!finite) tol = std::numeric_limits<double>::infinity();
  *slack_tol = tol;
  return b;
}

}  // namespace manipcd::gpu::detail
