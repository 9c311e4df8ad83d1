// The batch path (configurations in SIMD lanes, src/collision/batch_lanes.h) against Checker::check
// one row at a time, for every lane width this CPU runs: identical verdicts on fresh random
// configurations of every built-in scene (boxes decided in lanes; meshes, hulls and clouds handed
// to check()), with margins and without self-collision, and on configurations bisected to within
// round-off of a verdict change, where any difference in the lanes' arithmetic would show.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "collision/batch_lanes.h"
#include "collision/candidate_check.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using detail::CandidateAccess;

// The widths to compare on this CPU (1 = check() per row through the batch entry).
std::vector<int> widths() {
  std::vector<int> w = {1};
  for (int k : {2, 4, 8})
    if (lanes::kernelFor(k).run) w.push_back(k);
  return w;
}

std::vector<double> rowsOf(const std::vector<std::vector<double>>& qs) {
  std::vector<double> rows;
  for (const auto& q : qs) rows.insert(rows.end(), q.begin(), q.end());
  return rows;
}

struct Tally {
  std::size_t colliding = 0, in_lanes = 0;
};

// Every width's verdicts against check() per row; returns the colliding count and (for the
// widest kernel) how many rows its lanes decided.
Tally compareWidths(const Checker& checker, const std::vector<std::vector<double>>& qs,
                    const Request& req, const std::string& what, int threads = 1) {
  std::vector<std::uint8_t> ref;
  std::vector<PairHit> ref_first;
  Tally t;
  for (const auto& q : qs) {
    const Result r = checker.check(q, req);
    ref.push_back(r.colliding ? 1 : 0);
    ref_first.push_back(r.pairs.empty() ? PairHit{} : r.pairs.front());
    t.colliding += ref.back();
  }
  const std::vector<double> rows = rowsOf(qs);
  for (int w : widths()) {
    std::size_t in_lanes = 0;
    const std::vector<std::uint8_t> got =
        CandidateAccess::checkBatchLanes(checker, rows, req, w, threads, &in_lanes);
    EXPECT_EQ(got.size(), ref.size());
    if (got.size() != ref.size()) return t;
    std::size_t bad = 0;
    for (std::size_t i = 0; i < ref.size(); ++i)
      if (got[i] != ref[i] && bad++ < 5)
        ADD_FAILURE() << what << ": " << w << " lanes, row " << i << ": " << int(got[i])
                      << ", check() says " << int(ref[i]);
    EXPECT_EQ(bad, 0u) << what << ", " << w << " lanes";
    if (w == 1) {
      EXPECT_EQ(in_lanes, 0u);
    }
    t.in_lanes = in_lanes;
    // The first pairs (the kernel's own order tracking), and the verdicts again with them.
    std::vector<PairHit> first(ref.size());
    const std::vector<std::uint8_t> again =
        CandidateAccess::checkBatchLanes(checker, rows, req, w, threads, nullptr, first);
    std::size_t bad_first = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const PairHit& a = first[i];
      const PairHit& b = ref_first[i];
      const bool same = a.link == b.link && a.obstacle == b.obstacle && a.other_link == b.other_link;
      if ((!same || again[i] != ref[i]) && bad_first++ < 5)
        ADD_FAILURE() << what << ": " << w << " lanes, row " << i << ": first pair (" << a.link
                      << ", " << a.obstacle << ", " << a.other_link << "), check() says ("
                      << b.link << ", " << b.obstacle << ", " << b.other_link << ")";
    }
    EXPECT_EQ(bad_first, 0u) << what << ", " << w << " lanes, first pairs";
  }
  return t;
}

std::vector<std::vector<double>> randomRows(const RobotModel& robot, test::Random& rng,
                                            std::size_t n) {
  std::vector<std::vector<double>> qs;
  for (std::size_t i = 0; i < n; ++i) qs.push_back(test::randomConfiguration(robot, rng));
  return qs;
}

TEST(BatchLanes, WidthsThisCpuRuns) {
  std::string list;
  for (int w : widths()) list += " " + std::to_string(w);
  std::printf("lane widths compared on this CPU:%s (best: %s)\n", list.c_str(),
              lanes::bestKernel().isa);
  // SSE2 is part of x86-64 and the generic vector code runs anywhere: 2 lanes always exist.
  EXPECT_NE(lanes::kernelFor(2).run, nullptr);
  EXPECT_EQ(lanes::kernelFor(3).run, nullptr);
}

TEST(BatchLanes, BoxSceneDecidedInLanes) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  // An odd count: the last group has missing lanes.
  const auto qs = randomRows(w.robot, rng, 20003);
  // Self pairs of this robot lie within a centimetre of each other: larger margins go without.
  const std::pair<double, bool> cases[] = {{0.0, true}, {0.0, false}, {0.002, true}, {0.01, false}};
  for (const auto& [margin, self] : cases) {
    {
      Request req;
      req.margin = margin;
      req.self_collision = self;
      const std::string what = "scene2 margin " + std::to_string(margin) + (self ? "" : " no self");
      const Tally t = compareWidths(checker, qs, req, what);
      EXPECT_GT(t.colliding, 100u) << what;
      EXPECT_LT(t.colliding, qs.size() - 100) << what;
      // 30 boxes: nothing for check() to decide, whenever a kernel exists.
      if (widths().size() > 1) {
        EXPECT_EQ(t.in_lanes, qs.size()) << what;
      }
    }
  }
}

TEST(BatchLanes, EveryBuiltinScene) {
  test::Random rng(test::testSeed());
  for (const char* name : {"scene1", "scene3", "meshes", "arm7_shelf", "table_scan"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const Checker checker(w.robot, w.scene);
    const auto qs = randomRows(w.robot, rng, 3001);
    Request req;
    const Tally t = compareWidths(checker, qs, req, name);
    EXPECT_GT(t.colliding, 0u) << name;
    EXPECT_LT(t.colliding, qs.size()) << name;
    Request wide;
    wide.margin = 0.002;
    const Tally g = compareWidths(checker, qs, wide, std::string(name) + " margin 0.002", 2);
    EXPECT_GT(g.colliding, t.colliding) << name;
    EXPECT_LT(g.colliding, qs.size()) << name;
  }
}

// Configurations on the verdict's edge: bisect the segment from a free to a colliding row until
// the two ends are one ulp apart, and keep both ends (free, colliding, ...), so that the boxes
// touch within round-off.
std::vector<std::vector<double>> edgeRows(const Checker& checker, const RobotModel& robot,
                                          test::Random& rng, std::size_t pairs) {
  std::vector<std::vector<double>> free_q, hit_q;
  while (free_q.size() < pairs || hit_q.size() < pairs) {
    std::vector<double> q = test::randomConfiguration(robot, rng);
    (checker.check(q).colliding ? hit_q : free_q).push_back(std::move(q));
  }
  std::vector<std::vector<double>> edge;
  for (std::size_t i = 0; i < pairs; ++i) {
    std::vector<double> a = free_q[i], b = hit_q[i];
    for (int it = 0; it < 200; ++it) {
      std::vector<double> mid(a.size());
      bool moved = false;
      for (std::size_t k = 0; k < a.size(); ++k) {
        mid[k] = 0.5 * (a[k] + b[k]);
        moved |= mid[k] != a[k] && mid[k] != b[k];
      }
      if (!moved) break;
      (checker.check(mid).colliding ? b : a) = mid;
    }
    edge.push_back(a);
    edge.push_back(b);
  }
  return edge;
}

TEST(BatchLanes, BisectedToTheContact) {
  test::Random rng(test::testSeed());
  for (const char* name : {"scene2", "scene1", "meshes"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const Checker checker(w.robot, w.scene);
    const auto edge = edgeRows(checker, w.robot, rng, 150);
    const Tally t = compareWidths(checker, edge, Request{}, std::string(name) + " edge");
    EXPECT_EQ(t.colliding, edge.size() / 2) << name;
  }
}

// The float cull's bounds (lanes.h FloatLanes, Plan::aabb_f): outward, never nearer.
TEST(BatchLanes, FloatBoundsHoldTheDoubles) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kMax = std::numeric_limits<float>::max();
  auto holds = [](double x) {
    const float lo = lanes::floatDown(x), hi = lanes::floatUp(x);
    EXPECT_LE(static_cast<double>(lo), x) << x;
    EXPECT_GE(static_cast<double>(hi), x) << x;
    // The nearest such floats: equal when x is one, else neighbours.
    if (std::abs(x) <= kMax) {
      EXPECT_TRUE(lo == hi ? static_cast<double>(lo) == x : std::nextafter(lo, kInf) == hi) << x;
    }
  };
  for (double x : {0.0, -0.0, 1.0, 0.1, -0.1, 0.45, 1e-40, -1e-40, 1e-50, -1e-50, 3.4e38,
                   static_cast<double>(kMax), -static_cast<double>(kMax)})
    holds(x);
  test::Random rng(test::testSeed());
  for (int i = 0; i < 100000; ++i)
    holds(rng.uniform(-2.0, 2.0) * std::pow(10.0, rng.uniform(-6.0, 3.0)));
  EXPECT_EQ(lanes::floatDown(1e39), kMax);
  EXPECT_EQ(lanes::floatUp(1e39), kInf);
  EXPECT_EQ(lanes::floatDown(-1e39), -kInf);
  EXPECT_EQ(lanes::floatUp(-1e39), -kMax);
  EXPECT_EQ(lanes::floatDown(-static_cast<double>(kInf)), -kInf);
  EXPECT_EQ(lanes::floatUp(static_cast<double>(kInf)), kInf);
  EXPECT_EQ(lanes::floatDown(std::nan("")), -kInf);  // NaN: the bound that rejects nothing
  EXPECT_EQ(lanes::floatUp(std::nan("")), kInf);
}

// The bisected rows catch a float band too narrow: with the plan's float bounds moved 2 floats
// inward, the float cull drops pairs that touch, and the lanes (whose float cull must only
// reject) miss collisions that check() finds. (1 float inward is not caught, and not a miss in
// practice: the link's bounds are still rounded outward, so a touching pair, whose two bounds lie
// within round-off of each other and thus in one float interval, still meets unless a double
// bound is itself a float.)
TEST(BatchLanes, FloatCullBandTooNarrowIsCaught) {
  // The 8-lane kernel (AVX-512) is the one with float lanes.
  if (!lanes::kernelFor(8).run) GTEST_SKIP() << "no 8-lane kernel on this CPU";
  test::Random rng(test::testSeed());
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker checker(w.robot, w.scene);
  const auto edge = edgeRows(checker, w.robot, rng, 300);
  const std::vector<double> rows = rowsOf(edge);
  auto missed = [&](int shrink) {
    CandidateAccess::shrinkFloatBounds(shrink);
    const std::vector<std::uint8_t> got = CandidateAccess::checkBatchLanes(checker, rows, {}, 8);
    CandidateAccess::shrinkFloatBounds(0);
    std::size_t n = 0;
    for (std::size_t i = 0; i < edge.size(); ++i) {
      EXPECT_FALSE(got[i] && i % 2 == 0) << "row " << i << ": a free row colliding";
      n += !got[i] && i % 2 == 1;  // odd rows collide (edgeRows)
    }
    return n;
  };
  EXPECT_EQ(missed(0), 0u);
  const std::size_t one = missed(1), two = missed(2);
  std::printf("colliding rows on the edge missed with the float bounds moved inward: %zu "
              "(1 float), %zu (2 floats) of %zu\n",
              one, two, edge.size() / 2);
  EXPECT_GT(two, 0u);
}

TEST(BatchLanes, ErrorsAsCheck) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker checker(w.robot, w.scene);
  std::vector<double> rows(static_cast<std::size_t>(w.robot.numDof()) * 3 + 1, 0.0);
  EXPECT_THROW(checker.checkBatch(rows), Error);
  rows.pop_back();
  Request bad;
  bad.margin = -1.0;
  EXPECT_THROW(checker.checkBatch(rows, bad), Error);
  EXPECT_TRUE(checker.checkBatch(std::span<const double>()).empty());
  std::vector<PairHit> first(2);
  EXPECT_THROW(checker.checkBatch(rows, first), Error);  // 3 rows, 2 first pairs
}

}  // namespace
}  // namespace manipcd
