// The swept check against dense sampling, its bound against measured point paths, and a motion
// whose endpoints are free but whose middle is not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/gpu/gpu_swept.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using test::Random;

constexpr int kDenseSteps = 2000;

std::vector<double> lerp(const std::vector<double>& a, const std::vector<double>& b, double t) {
  std::vector<double> q(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) q[i] = a[i] + (b[i] - a[i]) * t;
  return q;
}

// Finite range per dof: the joint limits, [-pi, pi] for a continuous joint.
std::pair<double, double> range(const RobotModel& robot, int dof) {
  const Joint& j = robot.joints()[robot.dofJoints()[dof]];
  return {std::isfinite(j.lower) ? j.lower : -std::numbers::pi,
          std::isfinite(j.upper) ? j.upper : std::numbers::pi};
}

std::vector<double> randomQ(const RobotModel& robot, Random& rng) {
  std::vector<double> q(robot.numDof());
  for (int i = 0; i < robot.numDof(); ++i) {
    const auto [lo, hi] = range(robot, i);
    q[i] = rng.uniform(lo, hi);
  }
  return q;
}

// A random step of up to `step` per joint from q, kept within the limits.
std::vector<double> randomStep(const RobotModel& robot, const std::vector<double>& q, double step,
                               Random& rng) {
  std::vector<double> out = q;
  for (int i = 0; i < robot.numDof(); ++i) {
    const auto [lo, hi] = range(robot, i);
    out[i] = std::clamp(q[i] + rng.uniform(-step, step), lo, hi);
  }
  return out;
}

// First dense sample (of kDenseSteps + 1) that collides with the plain check, or -1.
int firstDenseHit(const Checker& checker, const std::vector<double>& a,
                  const std::vector<double>& b, const Request& req) {
  for (int k = 0; k <= kDenseSteps; ++k)
    if (checker.check(lerp(a, b, static_cast<double>(k) / kDenseSteps), req).colliding) return k;
  return -1;
}

// Free says free at every dense sample; a dense hit is seen by the swept check no later than the
// checked parameter nearest to it.
void checkAgainstDense(const Checker& checker, const std::string& scene, double step,
                       int edges, double margin, Random& rng) {
  const RobotModel& robot = checker.robot();
  Request req;
  req.margin = margin;
  int free = 0, colliding = 0, missed_by_endpoints = 0;
  for (int e = 0; e < edges; ++e) {
    std::vector<double> a = randomQ(robot, rng);
    for (int tries = 0; tries < 50 && checker.check(a, req).colliding; ++tries)
      a = randomQ(robot, rng);
    const std::vector<double> b = randomStep(robot, a, step, rng);
    const SweptResult s = checkMotion(checker, a, b, req);
    const int hit = firstDenseHit(checker, a, b, req);
    SCOPED_TRACE(scene + " edge " + std::to_string(e));
    EXPECT_GE(s.delta, 1e-4);
    EXPECT_LE(s.delta, 0.01 + 1e-15);
    EXPECT_EQ(s.checked_margin, margin + s.delta);
    if (!s.colliding) {
      ++free;
      EXPECT_EQ(hit, -1) << "swept check said free, dense sample " << hit << " collides";
      EXPECT_EQ(s.configurations_checked, s.pieces + 1);
      EXPECT_EQ(s.last_free_t, 1.0);
    } else {
      ++colliding;
      EXPECT_GE(s.first_colliding_t, 0.0);
      EXPECT_LT(s.last_free_t, s.first_colliding_t + 1e-15);
      if (hit >= 0) {
        const double t_hit = static_cast<double>(hit) / kDenseSteps;
        const double half_piece = s.pieces == 0 ? 1.0 : 0.5 / static_cast<double>(s.pieces);
        EXPECT_LE(s.first_colliding_t, t_hit + half_piece + 1e-12);
        // [0, last_free_t] is claimed free.
        EXPECT_GT(t_hit, s.last_free_t);
        if (!checker.check(a, req).colliding && !checker.check(b, req).colliding)
          ++missed_by_endpoints;
      }
    }
  }
  std::printf("%s step %.2f margin %.3f: %d free, %d colliding (%d endpoint-free with a dense "
              "hit)\n", scene.c_str(), step, margin, free, colliding, missed_by_endpoints);
  // Cases of both kinds, or the test proves nothing.
  EXPECT_GT(free, edges / 10);
  EXPECT_GT(colliding, 0);
}

TEST(Swept, FreeMeansFreeAtEveryDenseSample) {
  Random rng(test::testSeed());
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& sc = test::loadBuiltinScenario(name);
    const Checker checker(sc.robot, sc.scene);
    checkAgainstDense(checker, name, 0.4, 40, 0.0, rng);
    checkAgainstDense(checker, name, 0.15, 20, 0.005, rng);
  }
}

TEST(Swept, CertifiedFreeMeansFreeAtEveryDenseSample) {
  Random rng(test::testSeed());
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  const Checker checker(sc.robot, sc.scene);
  Request cert;
  cert.certified = true;
  cert.method = Method::kPoints;
  int free = 0;
  for (int e = 0; e < 25; ++e) {
    std::vector<double> a = randomQ(sc.robot, rng);
    const std::vector<double> b = randomStep(sc.robot, a, 0.3, rng);
    const SweptResult s = checkMotion(checker, a, b, cert);
    if (s.colliding) continue;
    ++free;
    // Certified free covers the exact solids, so in particular the samples, and the certified
    // check itself at every dense configuration.
    EXPECT_EQ(firstDenseHit(checker, a, b, Request{}), -1);
    EXPECT_EQ(firstDenseHit(checker, a, b, cert), -1);
  }
  EXPECT_GT(free, 2);
}

TEST(Swept, BatchedEqualsSingleEdge) {
  Random rng(test::testSeed());
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  const Checker checker(sc.robot, sc.scene);
  const int dof = sc.robot.numDof();
  for (int edges : {0, 1, 31, 33}) {
    std::vector<double> from, to;
    for (int e = 0; e < edges; ++e) {
      const std::vector<double> a = randomQ(sc.robot, rng);
      const std::vector<double> b = e % 7 == 3 ? a : randomStep(sc.robot, a, 0.5, rng);
      from.insert(from.end(), a.begin(), a.end());
      to.insert(to.end(), b.begin(), b.end());
    }
    Request req;
    req.margin = 0.005;
    SweptOptions opts;
    opts.threads = 2;
    const std::vector<SweptResult> batch = checkMotions(checker, from, to, req, opts);
    const gpu::GpuChecker gpu_checker(sc.robot, sc.scene);
    const std::vector<SweptResult> on_gpu = checkMotions(gpu_checker, from, to, req, opts);
    ASSERT_EQ(batch.size(), static_cast<std::size_t>(edges));
    ASSERT_EQ(on_gpu.size(), static_cast<std::size_t>(edges));
    for (int e = 0; e < edges; ++e) {
      const std::span<const double> a(from.data() + e * dof, dof), b(to.data() + e * dof, dof);
      const SweptResult one = checkMotion(checker, a, b, req);
      EXPECT_EQ(batch[e].colliding, one.colliding) << "edge " << e;
      EXPECT_EQ(batch[e].first_colliding_t, one.first_colliding_t) << "edge " << e;
      EXPECT_EQ(batch[e].last_free_t, one.last_free_t) << "edge " << e;
      EXPECT_EQ(batch[e].pieces, one.pieces) << "edge " << e;
      EXPECT_EQ(batch[e].configurations_checked, one.pieces + 1);
      if (e % 7 == 3) {
        EXPECT_EQ(one.pieces, 0u);
      }
      if (gpu_checker.usesGpu()) {
        // Float verdicts with kGpuSlack more margin: free on the device implies free on the
        // dense plain check.
        if (!on_gpu[e].colliding) {
          EXPECT_EQ(firstDenseHit(checker, std::vector<double>(a.begin(), a.end()),
                                  std::vector<double>(b.begin(), b.end()), req),
                    -1);
        }
      } else {
        EXPECT_EQ(on_gpu[e].colliding, one.colliding) << "edge " << e;
        EXPECT_EQ(on_gpu[e].first_colliding_t, one.first_colliding_t) << "edge " << e;
      }
    }
  }
}

// The bound of step 1: the path length of every grown box corner (and of random inner points),
// measured over a fine sampling, is at most B_L; also on a robot with continuous, prismatic and
// offset joints.
TEST(Swept, BoundHoldsForMeasuredPointPaths) {
  Random rng(test::testSeed());
  const RobotModel arm = RobotModel::loadUrdf(
      std::filesystem::path(MANIPCD_TEST_DATA_DIR) / "robots/three_joint_arm.urdf");
  const RobotModel& rv2fq = test::loadBuiltinScenario("scene1").robot;
  double worst_ratio = 0.0, sum_ratio = 0.0;
  int measured = 0;
  for (const RobotModel* robot : {&rv2fq, &arm}) {
    for (int e = 0; e < 30; ++e) {
      const std::vector<double> a = randomQ(*robot, rng);
      const std::vector<double> b = e % 2 ? randomQ(*robot, rng) : randomStep(*robot, a, 0.3, rng);
      const double margin = e % 3 == 0 ? 0.0 : rng.uniform(0.0, 0.05);
      const std::vector<double> bound = sweptDisplacementBounds(*robot, a, b, margin);
      ASSERT_EQ(bound.size(), robot->collisionLinks().size());
      // Points in each link frame: the grown box's corners and a few inside.
      std::vector<std::vector<Vec3>> p_L(bound.size());
      for (std::size_t i = 0; i < bound.size(); ++i) {
        Obb box = *robot->links()[robot->collisionLinks()[i]].obb_L;
        box.half_extents.array() += margin;
        for (const Vec3& c : box.corners()) p_L[i].push_back(c);
        for (int k = 0; k < 4; ++k) p_L[i].push_back(box.X_FB * rng.pointInObb(Obb{Iso3::Identity(), box.half_extents}));
      }
      std::vector<double> length(bound.size(), 0.0);
      std::vector<std::vector<Vec3>> prev(bound.size());
      constexpr int kSteps = 4000;
      for (int k = 0; k <= kSteps; ++k) {
        const std::vector<Iso3> X_WL = forwardKinematics(*robot, lerp(a, b, double(k) / kSteps));
        for (std::size_t i = 0; i < bound.size(); ++i) {
          const Iso3& X = X_WL[robot->collisionLinks()[i]];
          double step = 0.0;
          for (std::size_t j = 0; j < p_L[i].size(); ++j) {
            const Vec3 p_W = X * p_L[i][j];
            if (k > 0) step = std::max(step, (p_W - prev[i][j]).norm());
            if (k == 0) prev[i].push_back(p_W);
            else prev[i][j] = p_W;
          }
          // Max over points of each step: an upper bound on each point's own path length.
          length[i] += step;
        }
      }
      for (std::size_t i = 0; i < bound.size(); ++i) {
        EXPECT_LE(length[i], bound[i] * (1 + 1e-9) + 1e-12)
            << robot->name() << " edge " << e << " link " << robot->collisionLinks()[i];
        if (bound[i] > 1e-6) {
          worst_ratio = std::max(worst_ratio, length[i] / bound[i]);
          sum_ratio += length[i] / bound[i];
          ++measured;
        }
      }
    }
  }
  std::printf("measured path length / bound: mean %.3f, max %.3f over %d link motions\n",
              sum_ratio / measured, worst_ratio, measured);
  EXPECT_GT(measured, 0);
}

// A motion whose two endpoints are free and whose middle passes through a small cube: checking
// the endpoints only says free, the swept check does not.
TEST(Swept, CatchesCollisionBetweenFreeEndpoints) {
  const test::LoadedScenario& base = test::loadBuiltinScenario("scene1");
  const RobotModel& robot = base.robot;
  // Arm reaching out sideways, swung about the base joint j1 from -0.6 to +0.6 rad.
  std::vector<double> q_mid(robot.numDof(), 0.0);
  q_mid[1] = 1.2;  // j2: lean forward
  q_mid[2] = 1.0;  // j3
  std::vector<double> q_a = q_mid, q_b = q_mid;
  q_a[0] = -0.6;
  q_b[0] = 0.6;
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q_mid);
  const int tool_link = robot.collisionLinks().back();
  const Vec3 c_W = X_WL[tool_link] * robot.links()[tool_link].obb_L->X_FB.translation();

  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("swept_" + std::to_string(test::testSeed()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path yaml = dir / "cube.yaml";
  {
    std::ofstream out(yaml);
    out << "name: swept_cube\n"
        << "robot: " << (std::filesystem::path(MANIPCD_TEST_ASSETS_DIR) / "robots/rv2fq/rv2fq.urdf").string() << "\n"
        << "srdf: " << (std::filesystem::path(MANIPCD_TEST_ASSETS_DIR) / "robots/rv2fq/rv2fq.srdf").string() << "\n"
        << "obstacles:\n"
        << "  - name: cube\n"
        << "    pose: {xyz: [" << c_W.x() << ", " << c_W.y() << ", " << c_W.z() << "]}\n"
        << "    box: {size: [0.04, 0.04, 0.04]}\n";
  }
  const Scene scene = loadScene(yaml);
  const Checker checker(robot, scene);
  const Request req;
  ASSERT_FALSE(checker.check(q_a, req).colliding);
  ASSERT_FALSE(checker.check(q_b, req).colliding);
  ASSERT_TRUE(checker.check(q_mid, req).colliding);
  // Endpoints only: what a validator that trusts its endpoints would say.
  const std::vector<double> ends = [&] {
    std::vector<double> v = q_a;
    v.insert(v.end(), q_b.begin(), q_b.end());
    return v;
  }();
  const std::vector<std::uint8_t> end_verdicts = checker.checkBatch(ends, req, 1);
  EXPECT_EQ(end_verdicts[0] + end_verdicts[1], 0);

  const SweptResult s = checkMotion(checker, q_a, q_b, req);
  EXPECT_TRUE(s.colliding);
  EXPECT_GT(s.first_colliding_t, 0.0);
  EXPECT_LT(s.first_colliding_t, 1.0);
  EXPECT_GT(s.configurations_checked, 2u);
  // The dense oracle agrees that the motion collides, and not before the free prefix.
  const int hit = firstDenseHit(checker, q_a, q_b, req);
  ASSERT_GE(hit, 0);
  EXPECT_GT(static_cast<double>(hit) / kDenseSteps, s.last_free_t);
  // The batched entry points catch it too.
  const std::vector<SweptResult> batch = checkMotions(checker, q_a, q_b, req);
  EXPECT_TRUE(batch.at(0).colliding);
  const gpu::GpuChecker gpu_checker(robot, scene);
  EXPECT_TRUE(checkMotions(gpu_checker, q_a, q_b, req).at(0).colliding);
  Request cert;
  cert.certified = true;
  cert.method = Method::kPoints;
  EXPECT_TRUE(checkMotion(checker, q_a, q_b, cert).colliding);
  std::filesystem::remove_all(dir);
}

TEST(Swept, RejectsBadInput) {
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene1");
  const Checker checker(sc.robot, sc.scene);
  const std::vector<double> q(sc.robot.numDof(), 0.5), short_q(2, 0.0);
  std::vector<double> nan_q = q;
  nan_q[3] = std::nan("");
  EXPECT_THROW(checkMotion(checker, q, short_q), Error);
  EXPECT_THROW(checkMotion(checker, q, nan_q), Error);
  Request bad;
  bad.margin = -1.0;
  EXPECT_THROW(checkMotion(checker, q, q, bad), Error);
  std::vector<double> far = q;
  far[0] = -far[0];
  SweptOptions tiny;
  tiny.delta = 1e-9;
  tiny.max_configurations = 1000;
  EXPECT_THROW(checkMotion(checker, q, far, {}, tiny), Error);
  EXPECT_THROW(checkMotions(checker, q, short_q), Error);
}

}  // namespace
}  // namespace manipcd
