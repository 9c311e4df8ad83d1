// The box-box separating-axis verdict (satBoxBox<T, false> with band 0) written once for a lane
// type (collision/lanes.h): one configuration (double) or several in SIMD lanes. The scalar
// narrow phase and the batch path both call this, so their verdicts agree by construction: every
// lane computes the same expressions in the same order as the scalar code, and the verdict of an
// axis does not depend on the order the axes are tried in (separated = some axis separates).
// The error argument is sat.h's.
#pragma once

#include "collision/lanes.h"
#include "collision/narrow_phase/sat.h"

namespace manipcd::raw {

namespace sat_lanes_detail {

template <typename L, typename A>
[[gnu::always_inline]] inline L radius(const BoxW<A>& b, L lx, L ly, L lz) {
  L r = L{};
  for (int k = 0; k < 3; ++k)
    r += b.h[k] * lanes::absOf<L>(b.axis[k][0] * lx + b.axis[k][1] * ly + b.axis[k][2] * lz);
  return r;
}

}  // namespace sat_lanes_detail

/// Per lane: true where the link box `b` and the box `o` (same frame, grown) are separated by
/// more than `tol` on one of the 15 axes, i.e. where satBoxBox<double, false>(b, o, tol, 0) is
/// kSeparated for that lane's boxes. `o` is either one box for every lane (A = double) or one box
/// per lane (A = L). Lanes already decided in `done` are not looked at once every lane is.
template <typename L, typename A>
[[gnu::always_inline]] inline lanes::MaskOf<L> satBoxBoxSeparated(const BoxW<L>& b,
                                                                  const BoxW<A>& o, L tol,
                                                                  lanes::MaskOf<L> done) {
  using lanes::MaskOf;
  using sat_lanes_detail::radius;
  MaskOf<L> sep = lanes::noLanes<L>();
  const L t[3] = {o.c[0] - b.c[0], o.c[1] - b.c[1], o.c[2] - b.c[2]};
  // One axis, as sat_detail::testAxis, from its squared length, the centres' offset on it and the
  // two boxes' radii on it: a zero axis (parallel edges) tests nothing.
  auto test = [&](L len2, L d, L rb, L ro) {
    const L lo_o = d - ro, hi_o = d + ro;
    const L sep_pos = lo_o - rb;
    const L sep_neg = -rb - hi_o;
    const L s = lanes::select<L>(sep_pos > sep_neg, sep_pos, sep_neg);
    // s > tol * sqrt(len2), the scalar test, decided without the square root where it cannot
    // matter: sqrt(len2) <= max(1, len2), so s above tol * max(1, len2) (plus rounding room)
    // passes it and s <= 0 fails it; only lanes in between pay for the root.
    const L one = lanes::splat<L>(1.0);
    const L bound = (tol * lanes::select<L>(len2 > one, len2, one)) * 1.000001;
    const auto axis_ok = len2 > L{};
    const auto clear = s > bound;
    const auto unsure = axis_ok & (s > L{}) & lanes::notOf(clear);
    auto cut = axis_ok & clear;
    if (lanes::anyOf(unsure)) cut = cut | (unsure & (s > tol * lanes::sqrtOf(len2)));
    sep = sep | cut;
    return lanes::allOf(sep | done);
  };
  auto dot = [](const auto* u, const auto* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  auto lane = [](auto x) -> L {
    if constexpr (sizeof(x) == sizeof(L)) return x;
    else return lanes::splat<L>(x);  // x - 0: the same value, -0 included
  };
  // h0 |e0| + h1 |e1| + h2 |e2| summed as radius() does.
  auto rad = [](const auto* h, L e0, L e1, L e2) {
    L r = L{};
    r += h[0] * lanes::absOf<L>(e0);
    r += h[1] * lanes::absOf<L>(e1);
    r += h[2] * lanes::absOf<L>(e2);
    return r;
  };
  // The face axes: each projection of a box axis on a face axis is a dot product of two stored
  // axes, which both of their face axes' tests need (u.v and v.u are the same products summed in
  // the same order, so bit for bit equal), and a face axis's squared length is its own one: each
  // computed once, as it is first needed, instead of once per test.
  const A* ob[3] = {o.axis[0], o.axis[1], o.axis[2]};
  L g[3][3], c[3][3];  // g[i][j] = b_i.b_j (i <= j), c[i][j] = o_j.b_i
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) g[i][j] = dot(b.axis[i], b.axis[j]);
    for (int j = 0; j < 3; ++j) c[i][j] = dot(ob[j], b.axis[i]);
    const L e[3] = {g[0][i], i < 1 ? g[i][1] : g[1][i], i < 2 ? g[i][2] : g[2][i]};
    const L rb = rad(b.h, e[0], e[1], e[2]), ro = rad(o.h, c[i][0], c[i][1], c[i][2]);
    if (test(g[i][i], dot(t, b.axis[i]), rb, ro)) return sep;
  }
  L w[3][3];  // w[i][j] = o_i.o_j (i <= j)
  for (int j = 0; j < 3; ++j) {
    for (int i = j; i < 3; ++i) w[j][i] = lane(dot(ob[j], ob[i]));
    const L e[3] = {w[0][j], j < 1 ? w[j][1] : w[1][j], j < 2 ? w[j][2] : w[2][j]};
    const L rb = rad(b.h, c[0][j], c[1][j], c[2][j]), ro = rad(o.h, e[0], e[1], e[2]);
    if (test(w[j][j], dot(t, ob[j]), rb, ro)) return sep;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const L* u = b.axis[i];
      const A* v = o.axis[j];
      const L lx = u[1] * v[2] - u[2] * v[1], ly = u[2] * v[0] - u[0] * v[2],
              lz = u[0] * v[1] - u[1] * v[0];
      if (test(lx * lx + ly * ly + lz * lz, t[0] * lx + t[1] * ly + t[2] * lz,
               radius<L>(b, lx, ly, lz), radius<L>(o, lx, ly, lz)))
        return sep;
    }
  return sep;
}

}  // namespace manipcd::raw
