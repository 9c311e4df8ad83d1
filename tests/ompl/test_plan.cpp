// Planning around scene 2: the path found is free by dense sampling and by the swept check.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include <ompl/util/Console.h>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"
#include "manipcd/core/error.h"
#include "manipcd/ompl/plan.h"
#include "plan_fixtures.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using planning::PlanOptions;
using planning::PlanResult;

SweptOptions withDelta(double delta) {
  SweptOptions o;
  o.delta = delta;
  return o;
}

// Every edge of the path: free at 2000 evenly spaced configurations with the plain checker (at
// `margin`), and free by the swept check at that margin.
void expectPathFree(const Checker& checker, const PlanResult& r, double margin) {
  Request req;
  req.margin = margin;
  ASSERT_GE(r.path.size(), 2u);
  ASSERT_EQ(r.edges.size(), r.path.size() - 1);
  for (std::size_t e = 0; e + 1 < r.path.size(); ++e) {
    const std::vector<double>& a = r.path[e];
    const std::vector<double>& b = r.path[e + 1];
    EXPECT_FALSE(r.edges[e].colliding);
    EXPECT_FALSE(checkMotion(checker, a, b, req, withDelta(r.delta)).colliding)
        << "edge " << e;
    for (int k = 0; k <= 2000; ++k) {
      std::vector<double> q(a.size());
      for (std::size_t d = 0; d < a.size(); ++d) q[d] = a[d] + (b[d] - a[d]) * (k / 2000.0);
      ASSERT_FALSE(checker.check(q, req).colliding) << "edge " << e << " sample " << k;
    }
  }
}

class Plan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  Checker checker{sc.robot, sc.scene};
};

TEST_F(Plan, AroundSceneTwoShelf) {
  const std::vector<double> start = test::planStart(), goal = test::planGoal();
  // The problem is not trivial: both ends free, the straight motion between them is not.
  ASSERT_FALSE(checker.check(start).colliding);
  ASSERT_FALSE(checker.check(goal).colliding);
  ASSERT_TRUE(checkMotion(checker, start, goal).colliding);
  int dense_hits = 0;
  for (int k = 0; k <= 200; ++k) {
    std::vector<double> q(start.size());
    for (std::size_t d = 0; d < q.size(); ++d) q[d] = start[d] + (goal[d] - start[d]) * (k / 200.0);
    dense_hits += checker.check(q).colliding;
  }
  ASSERT_GT(dense_hits, 0) << "the straight motion should pass through an obstacle";

  PlanOptions o;
  o.seed = static_cast<std::uint32_t>(test::testSeed() % 1000000007u) + 1;
  o.time_s = 120.0;  // a ceiling, not a goal: RRTConnect stops at its first path
  const PlanResult r = planning::planPath(checker, start, goal, o);
  ASSERT_TRUE(r.solved);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  EXPECT_GT(r.path.size(), 2u);
  EXPECT_GT(r.motions_checked, 0u);
  std::printf("plan: %zu waypoints in %.3f s (+%.3f s simplify), %llu motions, %llu configs, "
              "delta %.4g m\n",
              r.path.size(), r.plan_time_s, r.simplify_time_s,
              static_cast<unsigned long long>(r.motions_checked),
              static_cast<unsigned long long>(r.motion_configurations), r.delta);
  expectPathFree(checker, r, 0.0);
}

TEST_F(Plan, KeepsTheMarginAndCertifiedMode) {
  const std::vector<double> start = test::planStart(), goal = test::planGoal();
  PlanOptions o;
  o.seed = static_cast<std::uint32_t>(test::testSeed() % 1000000007u) + 1;
  o.time_s = 120.0;  // a ceiling, not a goal: RRTConnect stops at its first path
  o.request.margin = 0.003;
  const PlanResult r = planning::planPath(checker, start, goal, o);
  ASSERT_TRUE(r.solved);
  expectPathFree(checker, r, 0.003);

  o.request.margin = 0.0;
  o.request.certified = true;
  o.request.method = Method::kPoints;
  const PlanResult c = planning::planPath(checker, start, goal, o);
  ASSERT_TRUE(c.solved);
  expectPathFree(checker, c, 0.0);
  Request cert;
  cert.certified = true;
  cert.method = Method::kPoints;
  for (std::size_t e = 0; e + 1 < c.path.size(); ++e)
    EXPECT_FALSE(checkMotion(checker, c.path[e], c.path[e + 1], cert,
                             withDelta(c.delta))
                     .colliding);
}

// One-line errors that name the offending end.
void expectError(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error, expected one naming " << needle;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST_F(Plan, RejectsBadEnds) {
  const std::vector<double> start = test::planStart(), goal = test::planGoal();
  std::vector<double> nan_goal = goal, far_goal = goal, colliding = start;
  nan_goal[1] = std::nan("");
  far_goal[2] = -1.0;  // j3's lower limit is 0
  // Straight into the middle shelf box.
  for (int k = 0; k <= 100 && !checker.check(colliding).colliding; ++k)
    for (std::size_t d = 0; d < colliding.size(); ++d)
      colliding[d] = start[d] + (goal[d] - start[d]) * (k / 100.0);
  ASSERT_TRUE(checker.check(colliding).colliding);
  PlanOptions o;
  o.time_s = 1.0;
  expectError([&] { planning::planPath(checker, {0.0, 0.0}, goal, o); }, "start");
  expectError([&] { planning::planPath(checker, start, nan_goal, o); }, "goal");
  expectError([&] { planning::planPath(checker, start, far_goal, o); }, "goal: joint j3");
  expectError([&] { planning::planPath(checker, colliding, goal, o); }, "start: configuration is in collision");
  expectError([&] { planning::planPath(checker, start, colliding, o); }, "goal: configuration is in collision");
  PlanOptions bad = o;
  bad.time_s = 0.0;
  expectError([&] { planning::planPath(checker, start, goal, bad); }, "time");
}

TEST_F(Plan, ReportsNoPlanInTime) {
  PlanOptions o;
  o.time_s = 1e-7;
  const PlanResult r = planning::planPath(checker, test::planStart(), test::planGoal(), o);
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(r.path.empty());
  EXPECT_TRUE(r.edges.empty());
}

}  // namespace
}  // namespace manipcd
