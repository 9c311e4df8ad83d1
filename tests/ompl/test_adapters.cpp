// The OMPL adapters against the Checker and the swept check they wrap.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"
#include "manipcd/ompl/adapters.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace ob = ompl::base;
using planning::CheckerValidityChecker;
using planning::SweptMotionValidator;

TEST(OmplAdapters, StateSpaceHasTheJointLimits) {
  const RobotModel& rv2fq = test::loadBuiltinScenario("scene2").robot;
  const auto space = planning::makeJointStateSpace(rv2fq);
  ASSERT_EQ(space->getDimension(), static_cast<unsigned>(rv2fq.numDof()));
  for (int i = 0; i < rv2fq.numDof(); ++i) {
    const Joint& j = rv2fq.joints()[rv2fq.dofJoints()[i]];
    EXPECT_EQ(space->getBounds().low[i], j.lower);
    EXPECT_EQ(space->getBounds().high[i], j.upper);
    EXPECT_EQ(space->getDimensionName(i), j.name);
  }
  // A continuous joint gets [-pi, pi].
  const RobotModel arm = RobotModel::loadUrdf(std::filesystem::path(MANIPCD_TEST_DATA_DIR) /
                                              "robots/three_joint_arm.urdf");
  const auto arm_space = planning::makeJointStateSpace(arm);
  const int yaw = arm.joints()[arm.jointIndex("yaw")].dof;
  EXPECT_EQ(arm_space->getBounds().low[yaw], -std::numbers::pi);
  EXPECT_EQ(arm_space->getBounds().high[yaw], std::numbers::pi);
}

struct Fixture {
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  Checker checker{sc.robot, sc.scene};
  std::shared_ptr<ob::RealVectorStateSpace> space = planning::makeJointStateSpace(sc.robot);
  ob::SpaceInformationPtr si = std::make_shared<ob::SpaceInformation>(space);
};

TEST(OmplAdapters, ValidityCheckerIsTheChecker) {
  Fixture f;
  test::Random rng(test::testSeed());
  for (bool certified : {false, true}) {
    Request req;
    // Small: the Checker grows both links of a self pair, and the RV-2F-Q's forearm and flange
    // are always within a few millimetres of each other.
    req.margin = certified ? 0.0 : 0.003;
    req.certified = certified;
    if (certified) req.method = Method::kPoints;
    CheckerValidityChecker vc(f.si, f.checker, req);
    ob::ScopedState<> s(f.space);
    int valid = 0, invalid = 0;
    for (int i = 0; i < 300; ++i) {
      const std::vector<double> q = test::randomConfiguration(f.sc.robot, rng);
      planning::fromConfiguration(q, s.get());
      EXPECT_EQ(planning::toConfiguration(s.get(), f.sc.robot.numDof()), q);
      const bool v = vc.isValid(s.get());
      EXPECT_EQ(v, !f.checker.check(q, req).colliding);
      (v ? valid : invalid)++;
    }
    EXPECT_GT(valid, 0);
    EXPECT_GT(invalid, 0);
    EXPECT_EQ(vc.checks(), 300u);
    // Outside the bounds is invalid whatever the checker says.
    std::vector<double> q(f.sc.robot.numDof(), 0.0);
    q[0] = f.space->getBounds().high[0] + 0.1;
    planning::fromConfiguration(q, s.get());
    EXPECT_FALSE(vc.isValid(s.get()));
  }
}

TEST(OmplAdapters, MotionValidatorIsTheSweptCheckWithLastValid) {
  Fixture f;
  test::Random rng(test::testSeed());
  Request req;
  SweptOptions opts;
  opts.delta = 0.005;
  SweptMotionValidator mv(f.si, f.checker, req, opts);
  ob::ScopedState<> a(f.space), b(f.space), last(f.space);
  const int dof = f.sc.robot.numDof();
  int ok = 0, failed = 0;
  for (int i = 0; i < 60; ++i) {
    std::vector<double> qa = test::randomConfiguration(f.sc.robot, rng);
    for (int k = 0; k < 50 && f.checker.check(qa, req).colliding; ++k)
      qa = test::randomConfiguration(f.sc.robot, rng);
    std::vector<double> qb = qa;
    for (int d = 0; d < dof; ++d)
      qb[d] = std::clamp(qa[d] + rng.uniform(-0.6, 0.6), f.space->getBounds().low[d],
                         f.space->getBounds().high[d]);
    planning::fromConfiguration(qa, a.get());
    planning::fromConfiguration(qb, b.get());
    const SweptResult s = checkMotion(f.checker, qa, qb, req, opts);
    EXPECT_EQ(mv.checkMotion(a.get(), b.get()), !s.colliding);
    std::pair<ob::State*, double> lv{last.get(), -1.0};
    const bool r = mv.checkMotion(a.get(), b.get(), lv);
    EXPECT_EQ(r, !s.colliding);
    if (r) {
      ++ok;
      continue;
    }
    ++failed;
    EXPECT_EQ(lv.second, s.last_free_t);
    if (s.first_colliding_t > 0.0) {
      EXPECT_LT(lv.second, s.first_colliding_t);
    } else {
      EXPECT_EQ(lv.second, 0.0);
    }
    // The reported state is the motion at last_free_t, and the motion up to it is free at
    // every dense sample.
    const std::vector<double> ql = planning::toConfiguration(last.get(), dof);
    for (int d = 0; d < dof; ++d) EXPECT_NEAR(ql[d], qa[d] + (qb[d] - qa[d]) * lv.second, 1e-12);
    for (int k = 0; k <= 500; ++k) {
      std::vector<double> q(dof);
      for (int d = 0; d < dof; ++d) q[d] = qa[d] + (ql[d] - qa[d]) * (k / 500.0);
      ASSERT_FALSE(f.checker.check(q, req).colliding) << "motion " << i << " sample " << k;
    }
    // A null state pointer is allowed: only the time is reported.
    std::pair<ob::State*, double> t_only{nullptr, -1.0};
    EXPECT_FALSE(mv.checkMotion(a.get(), b.get(), t_only));
    EXPECT_EQ(t_only.second, s.last_free_t);
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(failed, 0);
  EXPECT_EQ(mv.motionsChecked(), 60u * 2 + 60u - ok);  // 2 per motion, 1 more per failure
  EXPECT_GT(mv.configurationsChecked(), 0u);
}

}  // namespace
}  // namespace manipcd
