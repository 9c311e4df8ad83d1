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

}  // namespace
}  // namespace manipcd
