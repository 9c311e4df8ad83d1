// The body of one batch kernel, included once per ISA translation unit with MANIPCD_LANE_TYPE
// (D2, D4, D8) and MANIPCD_LANE_ENTRY (the exported function's name) defined. Everything else
// here has internal linkage (see batch_lanes.h on why).
#include "collision/batch_lanes.h"
#include "collision/lanes.h"
#include "collision/link_box_chain.h"
#include "collision/narrow_phase/sat_lanes.h"

namespace manipcd::lanes {

namespace {

using L = MANIPCD_LANE_TYPE;
using M = MaskOf<L>;
constexpr int kW = LaneTraits<L>::kWidth;

/// What decide() knows per lane as it walks the pairs.
struct LaneState {
  M valid = noLanes<L>();      // a configuration of the call (missing lanes are dropped)
  M hit = noLanes<L>();        // decided colliding
  M undecided = noLanes<L>();  // met a pair the lanes do not decide: check() decides
  // kFirst: per lane the smallest pair code found so far (as double: exact below 2^53).
  L code = splat<L>(1e300);
  bool finished() const { return allOf(hit | ~valid); }
};

// Stage 1's test (min <= hi and max >= lo on every axis) as one comparison of the largest gap:
// for finite and infinite bounds alike a - b <= 0 exactly when a <= b, and the six differences
// and their maxima pipeline where six chained comparisons would wait on each other.
[[gnu::always_inline]] inline M aabbMeets(const L (&lo)[3], const L (&hi)[3], const double* mn, const double* mx) {
  L g[6];
  for (int k = 0; k < 3; ++k) {
    g[k] = splat<L>(mn[k]) - hi[k];
    g[3 + k] = lo[k] - splat<L>(mx[k]);
  }
  const L g01 = select<L>(g[0] > g[1], g[0], g[1]), g23 = select<L>(g[2] > g[3], g[2], g[3]),
          g45 = select<L>(g[4] > g[5], g[4], g[5]);
  const L g03 = select<L>(g01 > g23, g01, g23);
  const L gap = select<L>(g03 > g45, g03, g45);
  return gap <= L{};
}

// Link box b (grown by the margin here) against the obstacles, group by group. kFirst: the
// lanes it is the first to hit stay open through all its obstacles, so each gets its first pair.
template <bool kFirst>
[[gnu::always_inline]] inline void decideLinkBox(const Plan& p, std::size_t b, raw::BoxW<L>& bx, LaneState& st) {
  const M open_b = st.valid & ~st.hit;
  M hit_b = noLanes<L>();
  const L margin = splat<L>(p.margin);
  for (L& h : bx.h) h += margin;
  // Stage 1 of PointIndex::candidatesAll, lane by lane: the grown box's AABB.
  L lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    const L r = absOf(bx.axis[0][k]) * bx.h[0] + absOf(bx.axis[1][k]) * bx.h[1] + absOf(bx.axis[2][k]) * bx.h[2];
    lo[k] = bx.c[k] - r;
    hi[k] = bx.c[k] + r;
  }
  auto meets = [&](const double* mn, const double* mx) {
    return aabbMeets(lo, hi, mn, mx) & (kFirst ? open_b : st.valid & ~st.hit);
  };
  for (std::size_t g = 0; g < p.num_groups; ++g) {
    // A group's AABB holds its members' (min of minima, max of maxima: exact), so a member
    // meets only where the group does.
    const double* ga = p.group_aabb + 6 * g;
    const M near = meets(ga, ga + 3);
    if (!anyOf(near)) continue;
    for (std::uint32_t k = p.group_first[g]; k < p.group_first[g + 1]; ++k) {
      const std::uint32_t o = p.group_members[k];
      const double mn[3] = {p.aabb[0][o], p.aabb[1][o], p.aabb[2][o]};
      const double mx[3] = {p.aabb[3][o], p.aabb[4][o], p.aabb[5][o]};
      const M meet = meets(mn, mx) & near;
      if (!anyOf(meet)) continue;
      if (!p.box_obstacle[o]) {
        st.undecided |= meet;
        continue;
      }
      const M sep =
          raw::satBoxBoxSeparated<L, double>(bx, p.obstacle_box[o], splat<L>(p.obstacle_tol[o]), ~meet);
      const M coll = meet & ~sep;
      if constexpr (kFirst) {
        const L mine = splat<L>(static_cast<double>(b * p.num_obstacles + o));
        st.code = select<L>(coll & (mine < st.code), mine, st.code);
        hit_b |= coll;
      } else {
        st.hit |= coll;
      }
    }
    if (!kFirst && st.finished()) break;
  }
  if constexpr (kFirst) st.hit |= hit_b;
}

// The self pairs of I: Checker's checkSelfIndexed, bounding spheres first, then the SAT as
// decideSelfPair.
template <bool kFirst>
[[gnu::always_inline]] inline void decideSelfPairs(const Plan& p, const raw::BoxW<L>* box, LaneState& st) {
  for (std::size_t s = 0; s < p.num_self && !st.finished(); ++s) {
    const raw::BoxW<L>& a = box[p.self_slots[2 * s]];
    const raw::BoxW<L>& b = box[p.self_slots[2 * s + 1]];
    L d2 = L{};
    for (int k = 0; k < 3; ++k) d2 += (a.c[k] - b.c[k]) * (a.c[k] - b.c[k]);
    const M near = ~(d2 > splat<L>(p.self_reach2[s])) & st.valid & ~st.hit;
    if (!anyOf(near)) continue;
    L scale = splat<L>(1.0);
    for (int k = 0; k < 3; ++k) {
      const L fa = absOf(a.c[k]), fb = absOf(b.c[k]);
      scale = select<L>(fa > scale, fa, scale);
      scale = select<L>(fb > scale, fb, scale);
    }
    const L tol = raw::kSatTolerance + 1e-14 * scale;
    const M sep = raw::satBoxBoxSeparated<L, L>(a, b, tol, ~near);
    const M coll = near & ~sep;
    if constexpr (kFirst)
      st.code = select<L>(coll, splat<L>(static_cast<double>(p.chain.num_boxes * p.num_obstacles + s)), st.code);
    st.hit |= coll;
  }
}

// kFirst: also the first colliding pair per lane in check()'s order (links in order, each
// link's obstacles in scene order, then the self pairs in order).
template <bool kFirst>
[[gnu::always_inline]] inline void decide(const Plan& p, const double* q, std::size_t count,
                                          std::uint8_t* out, std::int32_t* first) {
  const int dof = p.dof;
  L qv[kMaxDof], sv[kMaxDof], cv[kMaxDof];
  for (int j = 0; j < dof; ++j) {
    // Missing lanes repeat the first configuration (their answers are dropped).
    for (int i = 0; i < kW; ++i)
      qv[j][i] = q[(static_cast<std::size_t>(i) < count ? static_cast<std::size_t>(i) : 0) * dof + j];
    sinCosKernel(qv[j], sv[j], cv[j]);
  }
  L R[kMaxSteps * 9], t[kMaxSteps * 3];
  chainPoses(p.chain, qv, sv, cv, R, t);
  raw::BoxW<L> box[kMaxBoxes];
  chainBoxes(p.chain, R, t, box);

  LaneState st;
  for (int i = 0; i < kW; ++i) st.valid[i] = static_cast<std::size_t>(i) < count ? -1 : 0;
  for (std::size_t b = 0; b < p.chain.num_boxes && !st.finished(); ++b) decideLinkBox<kFirst>(p, b, box[b], st);
  if (p.self_collision) decideSelfPairs<kFirst>(p, box, st);
  for (std::size_t i = 0; i < count; ++i) {
    // kFirst: an undecided pair may come before the first one found, so check() decides.
    out[i] = (kFirst && st.undecided[i]) ? kUndecided
             : st.hit[i]                 ? kColliding
             : st.undecided[i]           ? kUndecided
                                         : kFree;
    if constexpr (kFirst) first[i] = st.hit[i] ? static_cast<std::int32_t>(st.code[i]) : -1;
  }
}

}  // namespace

void MANIPCD_LANE_ENTRY(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
                        std::int32_t* first) {
  if (first) decide<true>(plan, q, count, out, first);
  else decide<false>(plan, q, count, out, nullptr);
}

}  // namespace manipcd::lanes
