// GpuChecker::updatePointCloud (issue 15) against a CPU Checker built from the same cloud, on
// fresh random configurations, frame after frame (grown, shrunk, moved, empty). Balls (r > 0)
// take the candidate path and the grown filter, exact in double: verdicts, first pairs and
// contacts equal the CPU's. Bare points (r = 0) go through the float kernel, whose verdict may
// differ only for a point within kBand of a link face. Device tests skip without a GPU; the
// fallback test runs everywhere.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gpu_skip.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using gpu::BatchHit;
using gpu::GpuChecker;

constexpr double kBand = 1e-5;

PointsSoA randomCloud(test::Random& rng, int n) {
  PointsSoA p;
  for (int i = 0; i < n; ++i) {
    if (i % 2 == 0)
      p.push_back(Vec3(rng.uniform(0.3, 0.65), rng.uniform(-0.4, 0.4), rng.uniform(0.2, 0.22)));
    else
      p.push_back(Vec3(rng.uniform(0.2, 0.7), rng.uniform(-0.6, 0.6), rng.uniform(0.0, 0.8)));
  }
  return p;
}

Scene withCloud(const Scene& base, const PointsSoA& cloud, double radius) {
  Scene s = base;
  s.obstacles.push_back(makePointCloudObstacle("scan", cloud, radius));
  return s;
}

// Some cloud point lies within kBand of a face of some link box (grown by margin).
bool nearAFace(const RobotModel& robot, std::span<const double> q, const PointsSoA& p, double margin) {
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  for (int l : robot.collisionLinks()) {
    Obb b = robot.links()[l].obb_L->transformed(X_WL[l]);
    b.half_extents.array() += margin;
    const Iso3 X_BW = b.X_FB.inverse();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 u = (X_BW * p[i]).cwiseAbs() - b.half_extents;
      if (std::fabs(u.maxCoeff()) <= kBand && (u.array() <= kBand).all()) return true;
    }
  }
  return false;
}

void compareFrame(const GpuChecker& gpu, const Checker& cpu, const RobotModel& robot,
                  test::Random& rng, double radius, const std::string& what) {
  const int dof = robot.numDof();
  const int n = 500;
  std::vector<double> rows;
  for (int i = 0; i < n; ++i) {
    const std::vector<double> q = test::randomConfiguration(robot, rng);
    rows.insert(rows.end(), q.begin(), q.end());
  }
  const PointsSoA& cloud = cpu.scene().obstacles.back().samples.points;
  for (double margin : {0.0, 0.01}) {
    Request req;
    req.method = Method::kPoints;
    req.margin = margin;
    std::vector<std::uint8_t> v(n);
    std::vector<BatchHit> hits(n);
    gpu.checkBatch(rows, v, req, hits);
    for (int i = 0; i < n; ++i) {
      const std::span<const double> q(rows.data() + i * dof, static_cast<std::size_t>(dof));
      const Result ref = cpu.check(q, req);
      const Result one = gpu.check(q, req);
      if (radius > 0.0) {
        ASSERT_EQ(v[i] != 0, ref.colliding) << what << " batch config " << i;
        ASSERT_EQ(one.colliding, ref.colliding) << what << " check config " << i;
        if (ref.colliding) {
          EXPECT_EQ(hits[i].pair.link, ref.pairs[0].link) << what;
          EXPECT_EQ(hits[i].pair.obstacle, ref.pairs[0].obstacle) << what;
        }
        Request contacts = req;
        contacts.contacts = ContactMode::kPerPair;
        const Result a = gpu.check(q, contacts), b = cpu.check(q, contacts);
        ASSERT_EQ(a.pairs.size(), b.pairs.size()) << what;
        ASSERT_EQ(a.contacts.size(), b.contacts.size()) << what;
        for (std::size_t k = 0; k < a.contacts.size(); ++k) {
          EXPECT_EQ(a.contacts[k].point, b.contacts[k].point) << what;
          EXPECT_EQ(a.contacts[k].depth, b.contacts[k].depth) << what;
        }
      } else if ((v[i] != 0) != ref.colliding || one.colliding != ref.colliding) {
        ASSERT_TRUE(nearAFace(robot, q, cloud, margin))
            << what << " config " << i << ": a flip with no cloud point within the band";
      }
      // Exact mode: clouds are decided by the CPU checker, so equality is exact.
      Request exact;
      exact.margin = margin;
      ASSERT_EQ(gpu.check(q, exact).colliding, cpu.check(q, exact).colliding) << what;
    }
  }
}

TEST(GpuPointCloud, UpdatesEqualAFreshCpuChecker) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  for (double radius : {0.0, 0.01}) {
    GpuChecker gpu(w.robot, withCloud(w.scene, randomCloud(rng, 1000), radius));
    ASSERT_TRUE(gpu.usesGpu()) << gpu.status();
    EXPECT_FALSE(gpu.exactOnGpu());  // a cloud: exact mode on the CPU
    const int cloud = static_cast<int>(w.scene.obstacles.size());
    for (int frame = 0; frame < 6; ++frame) {
      const int n = frame == 3 ? 0 : rng.uniformInt(1, 300000 / (frame + 1));
      PointsSoA pts = randomCloud(rng, n);
      if (frame == 4)
        for (double& x : pts.x) x += 5.0;
      // Frame 2 replaces the cloud twice before any request: the deferred CPU index and
      // point sets must answer for the second.
      if (frame == 2) gpu.updatePointCloud(cloud, randomCloud(rng, 2 * n + 7));
      gpu.updatePointCloud(cloud, pts);
      ASSERT_TRUE(gpu.usesGpu()) << gpu.status();
      const Checker cpu(w.robot, withCloud(w.scene, pts, radius));
      compareFrame(gpu, cpu, w.robot, rng, radius,
                   "radius " + std::to_string(radius) + " frame " + std::to_string(frame));
      if (HasFatalFailure()) return;
    }
  }
}

// Without a device (or after a fallback) the CPU checker answers; updates and their errors are
// the CPU's. Runs on every machine.
TEST(GpuPointCloud, UpdateOnTheFallbackEqualsTheCpuAndRefusesBadClouds) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  test::Random rng(test::testSeed());
  GpuChecker gpu(w.robot, withCloud(w.scene, randomCloud(rng, 200), 0.005));
  const int cloud = static_cast<int>(w.scene.obstacles.size());
  const PointsSoA pts = randomCloud(rng, 5000);
  gpu.updatePointCloud(cloud, pts);
  const Checker cpu(w.robot, withCloud(w.scene, pts, 0.005));
  for (int k = 0; k < 300; ++k) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kPoints;
    ASSERT_EQ(gpu.check(q, req).colliding, cpu.check(q, req).colliding);
    ASSERT_EQ(gpu.check(q).colliding, cpu.check(q).colliding);
  }
  PointsSoA nan = pts;
  nan.x[9] = std::nan("");
  EXPECT_THROW(gpu.updatePointCloud(cloud, nan), Error);
  EXPECT_THROW(gpu.updatePointCloud(0, pts), Error);  // a box, not a cloud
  EXPECT_EQ(gpu.cpu().scene().obstacles.back().samples.points.size(), pts.size());
}

// updatePointCloud leaves the CPU checker's index of the cloud for the first request that
// needs it. Frames replaced twice before any request (of other sizes and bounds: a stale index
// would name points that moved or no longer exist), a refused frame in between, and each kind of
// CPU-answered request coming first: every answer, and the obstacle's public AABB, must be
// those of a checker built from the last frame. Runs on every machine (without a device every
// request is the CPU's).
TEST(GpuPointCloud, DeferredIndexRebuildAnswersForTheLastFrame) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  for (double radius : {0.0, 0.004}) {
    GpuChecker gpu(w.robot, withCloud(w.scene, randomCloud(rng, 300), radius));
    const int cloud = static_cast<int>(w.scene.obstacles.size());
    for (int round = 0; round < 4; ++round) {
      const std::string what = "radius " + std::to_string(radius) + " round " + std::to_string(round);
      gpu.updatePointCloud(cloud, randomCloud(rng, rng.uniformInt(1, 6000)));
      PointsSoA last = randomCloud(rng, rng.uniformInt(1, 3000));
      for (double& x : last.x) x -= 0.1 * round;
      gpu.updatePointCloud(cloud, last);
      PointsSoA bad = last;
      bad.z[bad.size() / 2] = std::nan("");
      EXPECT_THROW(gpu.updatePointCloud(cloud, bad), Error) << what;
      const Checker ref(w.robot, withCloud(w.scene, last, radius));
      std::vector<double> rows;
      for (int i = 0; i < 300; ++i) {
        const std::vector<double> q = test::randomConfiguration(w.robot, rng);
        rows.insert(rows.end(), q.begin(), q.end());
      }
      Request exact, points, contacts;
      points.method = contacts.method = Method::kPoints;
      contacts.contacts = ContactMode::kAll;
      std::vector<std::uint8_t> v(300);
      if (round % 2 == 0) {  // a batch the CPU answers first (exact mode: clouds are the CPU's)
        gpu.checkBatch(rows, v, exact);
        EXPECT_EQ(v, ref.checkBatch(rows, exact, 1)) << what;
      }
      const Obstacle& o = gpu.cpu().scene().obstacles.back();
      const Obstacle& r = ref.scene().obstacles.back();
      // The rebuilt index's bound (centre and half extent) rounds unlike a fresh build's.
      EXPECT_LE((o.aabb_min_W - r.aabb_min_W).cwiseAbs().maxCoeff(), 1e-12) << what;
      EXPECT_LE((o.aabb_max_W - r.aabb_max_W).cwiseAbs().maxCoeff(), 1e-12) << what;
      EXPECT_EQ(o.samples.points.x, last.x) << what;
      const int dof = w.robot.numDof();
      for (int i = 0; i < 300; ++i) {
        const std::span<const double> q(rows.data() + i * dof, static_cast<std::size_t>(dof));
        ASSERT_EQ(gpu.check(q, exact).colliding, ref.check(q, exact).colliding) << what << " config " << i;
        const Result a = gpu.check(q, contacts), b = ref.check(q, contacts);
        ASSERT_EQ(a.colliding, b.colliding) << what << " config " << i;
        ASSERT_EQ(a.contacts.size(), b.contacts.size()) << what << " config " << i;
        for (std::size_t k = 0; k < a.contacts.size(); ++k) {
          EXPECT_EQ(a.contacts[k].point, b.contacts[k].point) << what;
          EXPECT_EQ(a.contacts[k].p_W, b.contacts[k].p_W) << what;
        }
        // The float kernel may flip a point within kBand of a face; balls and the CPU are exact.
        if (radius > 0.0 || !gpu.usesGpu()) {
          ASSERT_EQ(gpu.check(q, points).colliding, ref.check(q, points).colliding) << what << " config " << i;
        }
      }
      gpu.checkBatch(rows, v, exact);
      EXPECT_EQ(v, ref.checkBatch(rows, exact, 1)) << what;
    }
  }
}

}  // namespace
}  // namespace manipcd
