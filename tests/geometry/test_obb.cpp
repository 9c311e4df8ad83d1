#include "manipcd/geometry/obb.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "manipcd/core/error.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

using test::Random;
using test::testSeed;

// Brute-force SAT oracle built only from corners: project both corner sets on each of the 15
// candidate axes (face normals and edge cross products) and report the largest interval gap.
double largestCornerGap(const Obb& a, const Obb& b) {
  const auto ca = a.corners();
  const auto cb = b.corners();
  std::vector<Vec3> axes;
  for (int k = 0; k < 3; ++k) {
    axes.push_back(a.X_FB.linear().col(k));
    axes.push_back(b.X_FB.linear().col(k));
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Vec3 n = a.X_FB.linear().col(i).cross(b.X_FB.linear().col(j));
      if (n.norm() > 1e-6) axes.push_back(n.normalized());
    }
  }
  double gap = -std::numeric_limits<double>::infinity();
  for (const Vec3& n : axes) {
    double lo_a = 1e300, hi_a = -1e300, lo_b = 1e300, hi_b = -1e300;
    for (const Vec3& p : ca) {
      lo_a = std::min(lo_a, n.dot(p));
      hi_a = std::max(hi_a, n.dot(p));
    }
    for (const Vec3& p : cb) {
      lo_b = std::min(lo_b, n.dot(p));
      hi_b = std::max(hi_b, n.dot(p));
    }
    gap = std::max(gap, std::max(lo_b - hi_a, lo_a - hi_b));
  }
  return gap;
}

double supportRadius(const Obb& box, const Vec3& u) {
  return box.half_extents.dot((box.X_FB.linear().transpose() * u).cwiseAbs());
}

TEST(Obb, CornersContainsAndTransformed) {
  Random rng(testSeed());
  for (int trial = 0; trial < 200; ++trial) {
    const Obb box = rng.obb(2.0, 0.01, 0.5);
    const auto corners = box.corners();
    for (const Vec3& c : corners) {
      EXPECT_TRUE(box.contains(c, 1e-12));
      EXPECT_FALSE(box.contains(box.X_FB.translation() + 1.001 * (c - box.X_FB.translation())));
    }
    EXPECT_NEAR((corners[7] - corners[0]).norm(), 2.0 * box.half_extents.norm(), 1e-12);
    const Iso3 X_GF = rng.pose(3.0);
    const Obb in_G = box.transformed(X_GF);
    for (int i = 0; i < 50; ++i) {
      const Vec3 p_F = rng.pointInObb(box, 0.2);
      // Points within round-off of a face may flip; the others must agree exactly.
      const Vec3 p_B = box.X_FB.inverse() * p_F;
      if (((p_B.cwiseAbs() - box.half_extents).cwiseAbs().minCoeff()) < 1e-9) continue;
      EXPECT_EQ(box.contains(p_F), in_G.contains(X_GF * p_F));
    }
  }
}

TEST(Obb, FitEnclosesRandomClouds) {
  Random rng(testSeed());
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vec3> cloud;
    const Vec3 centre = rng.vec3(-50.0, 50.0);
    switch (trial % 3) {
      case 0:
        cloud = rng.convexCloud(centre, rng.uniform(0.01, 2.0), rng.uniformInt(4, 200));
        break;
      case 1:
        cloud = rng.gaussianCloud(centre, rng.vec3(0.001, 1.0), rng.uniformInt(6, 300));
        break;
      default: {
        const Obb box{rng.pose(0.0), rng.vec3(0.01, 1.0)};
        for (int i = rng.uniformInt(4, 100); i > 0; --i)
          cloud.push_back(centre + rng.pointInObb(box));
      }
    }
    SCOPED_TRACE(trial);
    const ObbFit fit = fitEnclosingObb(cloud, "cloud");
    for (const Vec3& p : cloud) ASSERT_TRUE(fit.obb.contains(p, 0.0));
    EXPECT_GE(fit.volume_ratio, 1.0);
    EXPECT_TRUE(std::isfinite(fit.volume_ratio));
    // Right-handed orthonormal frame.
    const Mat3 R = fit.obb.X_FB.linear();
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    // The identity frame is a candidate, so the fit never loses to the axis-aligned box.
    Vec3 lo = cloud[0], hi = cloud[0];
    for (const Vec3& p : cloud) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    EXPECT_LE(fit.obb.volume(), (hi - lo).prod() * (1.0 + 1e-9) + 1e-20);
  }
}

TEST(Obb, FitIsTightOnBoxShapedCloud) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    SCOPED_TRACE(trial);
    const Obb box = rng.obb(5.0, 0.02, 1.0);
    const auto cloud = rng.boxCloud(box, rng.uniformInt(0, 40), rng.uniformInt(0, 40));
    const ObbFit fit = fitEnclosingObb(cloud, "box cloud");
    EXPECT_NEAR(fit.volume_ratio, 1.0, 1e-9);
    EXPECT_GE(fit.volume_ratio, 1.0);
    EXPECT_NEAR(fit.obb.volume(), box.volume(), 1e-9 * box.volume());
    Vec3 want = box.half_extents;
    Vec3 got = fit.obb.half_extents;
    std::sort(want.data(), want.data() + 3);
    std::sort(got.data(), got.data() + 3);
    EXPECT_LT((want - got).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((fit.obb.X_FB.translation() - box.X_FB.translation()).norm(), 1e-9);
    for (const Vec3& p : cloud) ASSERT_TRUE(fit.obb.contains(p, 0.0));
  }
}

TEST(Obb, FitRejectsBadInput) {
  const std::vector<Vec3> three = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_THROW(fitEnclosingObb(three, "link3"), Error);
  std::vector<Vec3> nan = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  nan.push_back(Vec3(std::nan(""), 0, 0));
  EXPECT_THROW(fitEnclosingObb(nan, "link3"), Error);
  Random rng(testSeed());
  const Iso3 X = rng.pose(1.0);
  std::vector<Vec3> flat, line, same;
  for (int i = 0; i < 30; ++i) {
    flat.push_back(X * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0));
    line.push_back(X * Vec3(rng.uniform(-1, 1), 0.0, 0.0));
    same.push_back(X.translation());
  }
  EXPECT_THROW(fitEnclosingObb(flat, "link3"), Error);
  EXPECT_THROW(fitEnclosingObb(line, "link3"), Error);
  EXPECT_THROW(fitEnclosingObb(same, "link3"), Error);
  try {
    fitEnclosingObb(flat, "link3 mesh");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("link3 mesh"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(Obb, SatAgreesWithCornerProjectionsAndSampling) {
  Random rng(testSeed());
  int overlaps = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Obb a = rng.obb(1.0, 0.05, 0.5);
    const Obb b = rng.obb(1.0, 0.05, 0.5);
    const bool sat = obbsOverlapSat(a, b);
    EXPECT_EQ(sat, obbsOverlapSat(b, a));
    const double gap = largestCornerGap(a, b);
    // Away from touching, SAT and the corner projections agree.
    if (std::abs(gap) > 1e-9) {
      EXPECT_EQ(sat, gap <= 0.0) << "gap " << gap;
    }
    overlaps += sat;
    // A common point found by sampling proves overlap.
    for (int i = 0; i < 200; ++i) {
      const Vec3 p = rng.pointInObb(a);
      if (b.contains(p)) {
        EXPECT_TRUE(sat);
        break;
      }
    }
  }
  EXPECT_GT(overlaps, 100);
  EXPECT_LT(overlaps, 2900);
}

TEST(Obb, SatSeparatedAlongKnownAxis) {
  Random rng(testSeed());
  for (int trial = 0; trial < 2000; ++trial) {
    const Obb a = rng.obb(1.0, 0.05, 0.5);
    Obb b = rng.obb(0.0, 0.05, 0.5);
    // Any direction with disjoint projections separates, so some SAT axis must too.
    const Vec3 u = rng.unitVector();
    const double gap = std::pow(10.0, rng.uniform(-8.0, -1.0));
    b.X_FB.translation() =
        a.X_FB.translation() + u * (supportRadius(a, u) + supportRadius(b, u) + gap);
    EXPECT_FALSE(obbsOverlapSat(a, b)) << "gap " << gap;
    // With its centre inside a, b certainly overlaps a.
    b.X_FB.translation() = rng.pointInObb(a);
    EXPECT_TRUE(obbsOverlapSat(a, b));
  }
}

TEST(Obb, SatToleranceOnFaceSeparation) {
  Random rng(testSeed());
  for (int trial = 0; trial < 500; ++trial) {
    const Obb a = rng.obb(1.0, 0.05, 0.5);
    Obb b = a;
    b.half_extents = rng.vec3(0.05, 0.5);
    const int k = rng.uniformInt(0, 2);
    const Vec3 axis = a.X_FB.linear().col(k);
    const double gap = rng.uniform(1e-6, 1e-2);
    b.X_FB.translation() += axis * (a.half_extents(k) + b.half_extents(k) + gap);
    EXPECT_FALSE(obbsOverlapSat(a, b, 0.99 * gap));
    EXPECT_TRUE(obbsOverlapSat(a, b, 1.01 * gap));
  }
}

}  // namespace
}  // namespace manipcd
