// Exact mode on the device (issue 12): the scene's box and convex obstacles as the separating-axis
// tests of collision/narrow_phase/sat.h read them, in float and in double, and the per-pair
// decision the kernel makes (layer 1 of style section 4: plain structs, MANIPCD_HD functions, no
// CUDA types), so that the CPU-side tests run the very same decision without a GPU.
//
// A pair's decision: a conservative world-bounds cull, then the float SAT with a band; what the
// float pass leaves undecided is re-decided by the double SAT on the double boxes, which is the
// CPU narrow phase's own call (same predicate, same tolerance). Outside the band the float pass
// agrees with the double one axis by axis (sat.h's testAxis), so the verdict is the CPU's.
//
// The float band. The float pass sees the double geometry rounded to float and computes each
// projection with a few float roundings. With S = the coordinates' size (metres, >= 1) and float
// eps = 2^-24 ~ 6e-8: input rounding moves a centre or vertex by <= S eps ~ 1.2e-7 S and a unit
// axis by ~eps; a projection (a 3-term dot product of differences of size <= 2S, plus 3 radius
// terms) rounds by <= ~10 eps 2S ~ 1.2e-6 S, all proportional to the tested axis's length (or,
// for cross axes, to the factors' product, which sat.h now covers). kExactBandPerMetre = 1e-5
// per metre of S is ~5x that worst case; it costs only the double passes of pairs that come
// within ~1e-5 m of touching on some axis (counted: GpuChecker::lastDoublePasses).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "collision/narrow_phase/sat.h"

namespace manipcd {
struct Scene;  // manipcd/scene/scene.h is C++20, and the kernels build as C++17
}

namespace manipcd::gpu::detail {

/// Half-width of the float pass's undecided zone per metre of the coordinates' size (see above).
inline constexpr double kExactBandPerMetre = 1e-5;
/// World-bounds pad (metres) of the pair cull, far above the float rounding of the bounds
/// (~1e-7 S) and the SAT's tolerance, so the cull drops only pairs the SAT calls separated.
inline constexpr double kExactCullPad = 1e-4;

enum ExactKind : int { kExactBox = 0, kExactConvex = 1 };

/// One obstacle as the exact kernel reads it. Convex data lives in ExactGeometry's flat arrays.
struct ExactObstacle {
  int kind = kExactBox;
  int first_vertex = 0, num_vertices = 0;
  int first_face = 0, num_faces = 0;
  int first_edge = 0, num_edges = 0;
  float lo[3], hi[3];  ///< world bounds of the solid, grown by kExactCullPad
  float scale = 1.0f;  ///< max(1, largest |coordinate| of the solid): the band's S
  double tol = 0.0;    ///< narrow::ObstacleShape::tolerance(), the CPU's SAT threshold
  raw::BoxW<float> box_f{};  ///< kExactBox: the obstacle in float
  raw::BoxW<double> box_d{};  ///< and in double (narrow::ObstacleShape::box, bit for bit)
};

/// Every convex obstacle's SAT data concatenated, in float and double, as nine component blocks
/// [vx vy vz fx fy fz ex ey ez] of lengths nv, nv, nv, nf, nf, nf, ne, ne, ne.
template <typename T>
struct ExactArrays {
  const T* data = nullptr;
  int nv = 0, nf = 0, ne = 0;
};

template <typename T>
MANIPCD_HD inline raw::ConvexView<T> convexViewOf(const ExactArrays<T>& g, const ExactObstacle& o) {
  const T* v = g.data;
  const T* f = v + 3 * g.nv;
  const T* e = f + 3 * g.nf;
  const int fv = o.first_vertex, ff = o.first_face, fe = o.first_edge;
  return {v + fv,        v + g.nv + fv, v + 2 * g.nv + fv, o.num_vertices,
          f + ff,        f + g.nf + ff, f + 2 * g.nf + ff, o.num_faces,
          e + fe,        e + g.ne + fe, e + 2 * g.ne + fe, o.num_edges};
}

/// The scene's exact shapes, flattened on the host (uploaded by GpuChecker, read by the tests).
struct HostExactScene {
  std::vector<ExactObstacle> obstacles;
  std::vector<float> data_f;   ///< ExactArrays layout
  std::vector<double> data_d;  ///< the same values in double (the CPU's, bit for bit)
  int nv = 0, nf = 0, ne = 0;
  /// Empty when the device can decide every obstacle; else why not (the first obstacle that is a
  /// non-convex mesh or a hull over narrow::ObstacleShape::kSatMaxVertices vertices).
  std::string unsupported;

  ExactArrays<float> arraysF() const { return {data_f.data(), nv, nf, ne}; }
  ExactArrays<double> arraysD() const { return {data_d.data(), nv, nf, ne}; }
};

/// Builds the flattened shapes from the scene's obstacles through narrow::makeObstacleShape, the
/// CPU checker's own construction (same vertices, face axes and edge directions).
HostExactScene flattenExactScene(const Scene& scene);

/// One link box in the forms the decision reads: double (the CPU's box up to FK rounding), float,
/// float world bounds grown by kExactCullPad, and the band's S.
struct ExactLinkBox {
  raw::BoxW<double> d;
  raw::BoxW<float> f;
  float lo[3], hi[3];
  float scale;
};

MANIPCD_HD inline void makeExactLinkBox(const raw::BoxW<double>& b, ExactLinkBox& out) {
  out.d = b;
  double s = 1.0;
  for (int j = 0; j < 3; ++j) {
    double e = kExactCullPad;
    for (int k = 0; k < 3; ++k) e += std::fabs(b.axis[k][j]) * b.h[k];
    out.lo[j] = static_cast<float>(b.c[j] - e);
    out.hi[j] = static_cast<float>(b.c[j] + e);
    s = std::fmax(s, std::fabs(b.c[j]) + e);
    out.f.c[j] = static_cast<float>(b.c[j]);
    out.f.h[j] = static_cast<float>(b.h[j]);
    for (int k = 0; k < 3; ++k) out.f.axis[j][k] = static_cast<float>(b.axis[j][k]);
  }
  out.scale = static_cast<float>(s);
}

/// What one pair's decision did.
struct ExactPair {
  bool hit = false;         ///< the CPU's verdict: colliding (touching included)
  bool used_double = false;  ///< the float pass left it undecided
};

/// (link box, obstacle): the CPU's narrow::decidePair verdict in exact mode with ContactMode
/// kNone for box and convex obstacles (the box already grown by the margin).
MANIPCD_HD inline ExactPair decideExactObstacle(const ExactLinkBox& b, const ExactObstacle& o,
                                                const ExactArrays<float>& gf,
                                                const ExactArrays<double>& gd) {
  ExactPair r;
  for (int j = 0; j < 3; ++j)
    if (b.lo[j] > o.hi[j] || b.hi[j] < o.lo[j]) return r;
  const float band = static_cast<float>(kExactBandPerMetre) * (b.scale > o.scale ? b.scale : o.scale);
  const float tol_f = static_cast<float>(o.tol);
  raw::SatVerdict v = o.kind == kExactBox
                          ? raw::satBoxBox<float>(b.f, o.box_f, tol_f, band)
                          : raw::satBoxConvex<float>(b.f, convexViewOf(gf, o), tol_f, band);
  if (v == raw::SatVerdict::kUndecided) {
    r.used_double = true;
    v = o.kind == kExactBox ? raw::satBoxBox<double>(b.d, o.box_d, o.tol, 0.0)
                            : raw::satBoxConvex<double>(b.d, convexViewOf(gd, o), o.tol, 0.0);
  }
  r.hit = v != raw::SatVerdict::kSeparated;
  return r;
}

/// Self pair of I (both boxes grown by the margin): narrow::decideSelfPair's exact verdict, with
/// its tolerance kSatTolerance + 1e-14 max(1, |centre coordinates|). The bounding-sphere
/// prefilter is conservative (pad far above float rounding), as the CPU's is.
MANIPCD_HD inline ExactPair decideExactSelf(const ExactLinkBox& a, const ExactLinkBox& b) {
  ExactPair r;
  float d2 = 0.0f, ra2 = 0.0f, rb2 = 0.0f;
  for (int k = 0; k < 3; ++k) {
    const float d = a.f.c[k] - b.f.c[k];
    d2 += d * d;
    ra2 += a.f.h[k] * a.f.h[k];
    rb2 += b.f.h[k] * b.f.h[k];
  }
  const float reach = std::sqrt(ra2) + std::sqrt(rb2) + static_cast<float>(kExactCullPad);
  if (d2 > reach * reach) return r;
  const float band = static_cast<float>(kExactBandPerMetre) * (a.scale > b.scale ? a.scale : b.scale);
  raw::SatVerdict v = raw::satBoxBox<float>(a.f, b.f, static_cast<float>(raw::kSatTolerance), band);
  if (v == raw::SatVerdict::kUndecided) {
    r.used_double = true;
    double scale = 1.0;
    for (int k = 0; k < 3; ++k)
      scale = std::fmax(scale, std::fmax(std::fabs(a.d.c[k]), std::fabs(b.d.c[k])));
    v = raw::satBoxBox<double>(a.d, b.d, raw::kSatTolerance + 1e-14 * scale, 0.0);
  }
  r.hit = v != raw::SatVerdict::kSeparated;
  return r;
}

}  // namespace manipcd::gpu::detail
