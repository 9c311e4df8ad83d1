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
  MaskOf<L> sep = lanes::noLanes<L>();
  const L t[3] = {o.c[0] - b.c[0], o.c[1] - b.c[1], o.c[2] - b.c[2]};
  // One axis, as sat_detail::testAxis: a zero axis (parallel edges) tests nothing.
  auto test = [&](L lx, L ly, L lz) {
    const L len2 = lx * lx + ly * ly + lz * lz;
    const L d = t[0] * lx + t[1] * ly + t[2] * lz;
    const L ro = sat_lanes_detail::radius<L>(o, lx, ly, lz);
    const L rb = sat_lanes_detail::radius<L>(b, lx, ly, lz);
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
  for (int k = 0; k < 3; ++k)
    if (test(b.axis[k][0], b.axis[k][1], b.axis[k][2])) return sep;
  for (int k = 0; k < 3; ++k)
    if (test(lanes::splat<L>(0.0) + o.axis[k][0], lanes::splat<L>(0.0) + o.axis[k][1],
             lanes::splat<L>(0.0) + o.axis[k][2]))
      return sep;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const L* u = b.axis[i];
      const A* v = o.axis[j];
      if (test(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]))
        return sep;
    }
  return sep;
}

}  // namespace manipcd::raw
