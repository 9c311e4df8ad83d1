// The body of one batch kernel, included once per ISA translation unit with MANIPCD_LANE_TYPE
// (D2, D4, D8) and MANIPCD_LANE_ENTRY (the exported function's name) defined. Everything else
// here has internal linkage (see batch_lanes.h on why).
#include <utility>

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

// x[0], x[stride], ... as one register, built in registers: stores lane by lane to memory, then
// one wide load of them, stall on store forwarding (that cost 10 % of the 8-lane kernel).
template <int... kI>
[[gnu::always_inline]] inline L column(const double* x, int stride,
                                       std::integer_sequence<int, kI...>) {
  return L{x[kI * stride]...};
}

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

// Link box against box obstacle pairs waiting for a full register. A lane's box meets an
// obstacle's AABB rarely (2 to 4 pairs per 8 configurations on scene 2), so a SAT run as soon as
// one meets has about one lane of the register busy; queued pairs of different configurations
// share one SAT instead. Each lane still evaluates satBoxBoxSeparated's expressions on that
// pair's own values, so its verdict is check()'s.
struct PairQueue {
  static constexpr int kFields = 15;  // a BoxW: c, axis, h
  alignas(64) double link[kFields][kW] = {};  // zeros, not indeterminate values, in idle lanes
  alignas(64) double obstacle[kFields][kW] = {};
  alignas(64) double tol[kW] = {};
  std::uint32_t row[kW] = {};
  double code[kW] = {};
  int n = 0;
};

/// One kernel call's rows: what their lanes and the queued obstacle pairs found, and the queue.
struct CallState {
  std::uint8_t hit[kMaxRows] = {};
  std::uint8_t undecided[kMaxRows] = {};
  double code[kMaxRows];  // kFirst: the smallest colliding pair code per row
  PairQueue queue;
  CallState() {
    for (double& c : code) c = 1e300;
  }
};

// f(i, field) for the 15 fields of a BoxW in PairQueue's order, field(box) naming one of them.
template <typename F>
[[gnu::always_inline]] inline void forFields(F&& f) {
  int i = 0;
  for (int k = 0; k < 3; ++k) f(i++, [k](auto& b) -> auto& { return b.c[k]; });
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) f(i++, [k, j](auto& b) -> auto& { return b.axis[k][j]; });
  for (int k = 0; k < 3; ++k) f(i++, [k](auto& b) -> auto& { return b.h[k]; });
}

// The queued pairs' SAT, then the queue is empty. Not inlined (nor queuePairs): in the pair
// loop's body they cost registers and code size on every pass for what runs on few of them
// (inlined, the kernel ran 5 % slower).
[[gnu::noinline]] inline void runQueue(CallState& cs) {
  PairQueue& q = cs.queue;
  if (q.n == 0) return;
  raw::BoxW<L> a, o;
  L tol;
  auto load = [](const double* src) {
    L v;
    __builtin_memcpy(&v, src, sizeof v);
    return v;
  };
  forFields([&](int i, auto field) {
    field(a) = load(q.link[i]);
    field(o) = load(q.obstacle[i]);
  });
  tol = load(q.tol);
  M live = noLanes<L>();
  for (int i = 0; i < kW; ++i) live[i] = i < q.n ? -1 : 0;
  const M coll = live & ~raw::satBoxBoxSeparated<L, L>(a, o, tol, ~live);
  for (unsigned bits = bitsOf(coll); bits; bits &= bits - 1) {
    const int i = __builtin_ctz(bits);
    cs.hit[q.row[i]] = 1;
    if (q.code[i] < cs.code[q.row[i]]) cs.code[q.row[i]] = q.code[i];
  }
  q.n = 0;
}

// Box b of the lanes in `meet` against box obstacle o, into the queue (run when full).
[[gnu::noinline]] inline void queuePairs(const raw::BoxW<L>& bx, const raw::BoxW<double>& ob,
                                         double tol, M meet, std::uint32_t row0, double code,
                                         CallState& cs) {
  PairQueue& q = cs.queue;
  for (unsigned bits = bitsOf(meet); bits; bits &= bits - 1) {
    const int lane = __builtin_ctz(bits);
    const int n = q.n;
    forFields([&](int i, auto field) {
      q.link[i][n] = field(bx)[lane];
      q.obstacle[i][n] = field(ob);
    });
    q.tol[n] = tol;
    q.row[n] = row0 + static_cast<std::uint32_t>(lane);
    q.code[n] = code;
    if (++q.n == kW) runQueue(cs);
  }
}

// Calls member(o) for the obstacles o of every group that some lane of `open` may meet, in
// order: a group's AABB holds its members' (min of minima, max of maxima: exact), so a member
// meets only where the group does. Eight groups' tests run before any branch on them: they
// pipeline, and a branch per group on what changes with every register mispredicted often.
template <typename Member>
[[gnu::always_inline]] inline void groupsNear(const Plan& p, const L (&lo)[3], const L (&hi)[3],
                                              M open, Member&& member) {
  for (std::size_t g0 = 0; g0 < p.num_groups; g0 += 8) {
    const std::size_t ng = p.num_groups - g0 < 8 ? p.num_groups - g0 : 8;
    std::uint64_t any = 0;
    for (std::size_t g = 0; g < ng; ++g) {
      const double* ga = p.group_aabb + 6 * (g0 + g);
      any |= static_cast<std::uint64_t>(anyOf(aabbMeets(lo, hi, ga, ga + 3) & open)) << g;
    }
    for (; any; any &= any - 1) {
      const std::size_t g = g0 + static_cast<std::size_t>(__builtin_ctzll(any));
      for (std::uint32_t k = p.group_first[g]; k < p.group_first[g + 1]; ++k)
        member(p.group_members[k]);
    }
  }
}

// groupsNear for two link boxes at once in float lanes (FloatLanes: twice the lanes of a register
// of double), and each member's own float test, before member(o, bits) with bit i (i < kW) for
// lane i of box 1 and bit kW + i for box 2. Bounds are rounded outward, the boxes' here and the
// plan's (aabb_f, group_aabb_f), so wherever the double test meets this one does: for a <= b in
// double, down(a) <= a <= b <= up(b), and a correctly rounded difference of those floats is <= 0
// too (no NaN: inf - inf would need a = +inf or b = -inf, which a <= b with the link's finite
// bound on one side excludes). Float tests thus only drop pairs the double test drops, and the
// pairs they keep are decided by the double test as before. (FL a parameter: only lane types
// that have float lanes instantiate the body.)
template <typename FL, typename Member>
[[gnu::always_inline]] inline void groupsNearFloat(const Plan& p, const L (&lo1)[3],
                                                   const L (&hi1)[3], const L (&lo2)[3],
                                                   const L (&hi2)[3], unsigned open_bits,
                                                   Member&& member) {
  using F = typename FL::F;
  F lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = FL::down(lo1[k], lo2[k]);
    hi[k] = FL::up(hi1[k], hi2[k]);
  }
  auto meets = [&](const float* a) {  // a: min x, y, z, max x, y, z
    F g[6];
    for (int k = 0; k < 3; ++k) {
      g[k] = a[k] - hi[k];
      g[3 + k] = lo[k] - a[3 + k];
    }
    const F g01 = g[0] > g[1] ? g[0] : g[1], g23 = g[2] > g[3] ? g[2] : g[3],
            g45 = g[4] > g[5] ? g[4] : g[5];
    const F g03 = g01 > g23 ? g01 : g23;
    return FL::nonPositive(g03 > g45 ? g03 : g45) & open_bits;
  };
  for (std::size_t g0 = 0; g0 < p.num_groups; g0 += 8) {
    const std::size_t ng = p.num_groups - g0 < 8 ? p.num_groups - g0 : 8;
    std::uint64_t any = 0;
    for (std::size_t g = 0; g < ng; ++g)
      any |= static_cast<std::uint64_t>(meets(p.group_aabb_f + 6 * (g0 + g)) != 0) << g;
    for (; any; any &= any - 1) {
      const std::size_t g = g0 + static_cast<std::size_t>(__builtin_ctzll(any));
      for (std::uint32_t k = p.group_first[g]; k < p.group_first[g + 1]; ++k) {
        const std::uint32_t o = p.group_members[k];
        if (const unsigned bits = meets(p.aabb_f + 6 * o)) member(o, bits);
      }
    }
  }
}

// Stage 1 of PointIndex::candidatesAll, lane by lane: the (grown) box's AABB.
[[gnu::always_inline]] inline void aabbOf(const raw::BoxW<L>& bx, L (&lo)[3], L (&hi)[3]) {
  for (int k = 0; k < 3; ++k) {
    const L r = absOf(bx.axis[0][k]) * bx.h[0] + absOf(bx.axis[1][k]) * bx.h[1] + absOf(bx.axis[2][k]) * bx.h[2];
    lo[k] = bx.c[k] - r;
    hi[k] = bx.c[k] + r;
  }
}

// Link box b against obstacle o, the exact test as check()'s (o's group's test adds nothing:
// a member meets only where the group does): a box obstacle into the queue.
[[gnu::always_inline]] inline void decidePair(const Plan& p, std::size_t b, const raw::BoxW<L>& bx,
                                              const L (&lo)[3], const L (&hi)[3], M open,
                                              std::uint32_t o, LaneState& st, std::uint32_t row0,
                                              CallState& cs) {
  const double mn[3] = {p.aabb[0][o], p.aabb[1][o], p.aabb[2][o]};
  const double mx[3] = {p.aabb[3][o], p.aabb[4][o], p.aabb[5][o]};
  const M meet = aabbMeets(lo, hi, mn, mx) & open;
  if (!anyOf(meet)) return;
  if (!p.box_obstacle[o]) {
    st.undecided |= meet;
    return;
  }
  queuePairs(bx, p.obstacle_box[o], p.obstacle_tol[o], meet, row0,
             static_cast<double>(b * p.num_obstacles + o), cs);
}

// The link boxes (grown by the margin) against the obstacles. Lanes already colliding (a self
// pair) are skipped unless kFirst, which wants every lane's first pair and an obstacle pair comes
// before any self pair.
template <bool kFirst>
[[gnu::always_inline]] inline void decideLinkBoxes(const Plan& p, const raw::BoxW<L>* box,
                                                   LaneState& st, std::uint32_t row0,
                                                   CallState& cs) {
  const std::size_t nb = p.chain.num_boxes;
  if constexpr (FloatLanes<L>::kHas) {
    for (std::size_t b = 0; b < nb && (kFirst || !st.finished()); b += 2) {
      const std::size_t b2 = b + 1 < nb ? b + 1 : b;  // an odd last box: its second half idle
      L lo1[3], hi1[3], lo2[3], hi2[3];
      aabbOf(box[b], lo1, hi1);
      aabbOf(box[b2], lo2, hi2);
      const M open = kFirst ? st.valid : st.valid & ~st.hit;
      const unsigned open1 = bitsOf(open), open2 = b2 != b ? open1 : 0u;
      auto member = [&](std::uint32_t o, unsigned bits) {
        if (bits & ((1u << kW) - 1)) decidePair(p, b, box[b], lo1, hi1, open, o, st, row0, cs);
        if (bits >> kW) decidePair(p, b2, box[b2], lo2, hi2, open, o, st, row0, cs);
      };
      groupsNearFloat<FloatLanes<L>>(p, lo1, hi1, lo2, hi2, open1 | open2 << kW, member);
    }
  } else {
    for (std::size_t b = 0; b < nb && (kFirst || !st.finished()); ++b) {
      L lo[3], hi[3];
      aabbOf(box[b], lo, hi);
      const M open = kFirst ? st.valid : st.valid & ~st.hit;
      groupsNear(p, lo, hi, open, [&](std::uint32_t o) {
        decidePair(p, b, box[b], lo, hi, open, o, st, row0, cs);
      });
    }
  }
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

// One register of configurations (rows row0 .. row0 + count of the call): poses, the self
// pairs (decided here), the obstacle pairs (queued), the findings into cs.
template <bool kFirst>
[[gnu::always_inline]] inline void decideLanes(const Plan& p, const double* q, std::size_t count,
                                               std::uint32_t row0, CallState& cs) {
  const int dof = p.dof;
  double pad[kW * kMaxDof];
  if (count < static_cast<std::size_t>(kW)) {
    // Missing lanes repeat the first configuration (their answers are dropped).
    for (int i = 0; i < kW; ++i) {
      const std::size_t row = static_cast<std::size_t>(i) < count ? static_cast<std::size_t>(i) : 0;
      for (int j = 0; j < dof; ++j) pad[i * dof + j] = q[row * dof + j];
    }
    q = pad;
  }
  L qv[kMaxDof], sv[kMaxDof], cv[kMaxDof];
  for (int j = 0; j < dof; ++j) {
    qv[j] = column(q + j, dof, std::make_integer_sequence<int, kW>());
    sinCosKernel(qv[j], sv[j], cv[j]);
  }
  L R[kMaxSteps * 9], t[kMaxSteps * 3];
  chainPoses(p.chain, qv, sv, cv, R, t);
  raw::BoxW<L> box[kMaxBoxes];
  chainBoxes(p.chain, R, t, box);

  const L margin = splat<L>(p.margin);
  for (std::size_t b = 0; b < p.chain.num_boxes; ++b)
    for (L& h : box[b].h) h += margin;

  LaneState st;
  for (int i = 0; i < kW; ++i) st.valid[i] = static_cast<std::size_t>(i) < count ? -1 : 0;
  // The self pairs first, so that lanes they find colliding queue no obstacle pairs.
  if (p.self_collision) decideSelfPairs<kFirst>(p, box, st);
  decideLinkBoxes<kFirst>(p, box, st, row0, cs);
  for (std::size_t i = 0; i < count; ++i) {
    cs.hit[row0 + i] |= st.hit[i] ? 1 : 0;
    cs.undecided[row0 + i] = st.undecided[i] ? 1 : 0;
    if (kFirst && st.hit[i] && st.code[i] < cs.code[row0 + i]) cs.code[row0 + i] = st.code[i];
  }
}

// kFirst: also the first colliding pair per row in check()'s order (links in order, each link's
// obstacles in scene order, then the self pairs in order): the smallest colliding pair code, as
// obstacle pairs' codes lie below self pairs'.
template <bool kFirst>
[[gnu::always_inline]] inline void decide(const Plan& p, const double* q, std::size_t count,
                                          std::uint8_t* out, std::int32_t* first) {
  CallState cs;
  for (std::size_t r = 0; r < count; r += kW) {
    const std::size_t n = count - r < kW ? count - r : kW;
    decideLanes<kFirst>(p, q + r * p.dof, n, static_cast<std::uint32_t>(r), cs);
  }
  runQueue(cs);
  for (std::size_t i = 0; i < count; ++i) {
    // kFirst: an undecided pair may come before the first one found, so check() decides.
    out[i] = (kFirst && cs.undecided[i]) ? kUndecided
             : cs.hit[i]                 ? kColliding
             : cs.undecided[i]           ? kUndecided
                                         : kFree;
    if constexpr (kFirst) first[i] = cs.hit[i] ? static_cast<std::int32_t>(cs.code[i]) : -1;
  }
}

}  // namespace

void MANIPCD_LANE_ENTRY(const Plan& plan, const double* q, std::size_t count, std::uint8_t* out,
                        std::int32_t* first) {
  if (first) decide<true>(plan, q, count, out, first);
  else decide<false>(plan, q, count, out, nullptr);
}

}  // namespace manipcd::lanes
