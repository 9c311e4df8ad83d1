#include "manipcd/geometry/polyhedron.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "manipcd/core/error.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

using test::Random;
using test::testSeed;

void expectUnitRows(const Polyhedron& P) {
  for (int i = 0; i < P.numPlanes(); ++i) EXPECT_NEAR(P.A.row(i).norm(), 1.0, 1e-12);
}

// Brute-force hull oracle: the largest signed distance of q to any plane through three input points
// that has every input point on one side (those are exactly the hull's face planes).
double bruteForceHullSlack(const std::vector<Vec3>& pts, const Vec3& q) {
  double slack = -std::numeric_limits<double>::infinity();
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        Vec3 normal = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        if (normal.norm() < 1e-9) continue;
        normal.normalize();
        double lo = 0.0, hi = 0.0;
        for (const Vec3& p : pts) {
          const double s = normal.dot(p - pts[i]);
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
        if (hi <= 1e-12) slack = std::max(slack, normal.dot(q - pts[i]));
        if (lo >= -1e-12) slack = std::max(slack, -normal.dot(q - pts[i]));
      }
    }
  }
  return slack;
}

void expectErrorNaming(const std::function<void()>& f, const std::string& what,
                       const std::string& word) {
  try {
    f();
    ADD_FAILURE() << "no error for " << word;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_NE(msg.find(word), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(Polyhedron, FromObbMatchesObbContains) {
  Random rng(testSeed());
  int inside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Obb box = rng.obb(3.0, 0.01, 1.0);
    const Polyhedron P = Polyhedron::fromObb(box);
    ASSERT_EQ(P.numPlanes(), 6);
    ASSERT_EQ(P.vertices.size(), 8u);
    expectUnitRows(P);
    EXPECT_NO_THROW(P.validate("box"));
    for (const Vec3& v : P.vertices) EXPECT_LE(std::abs(P.maxSlack(v)), 1e-12);
    for (int i = 0; i < 100; ++i) {
      const Vec3 p = rng.pointInObb(box, 0.3 * box.half_extents.maxCoeff());
      // Obb::contains measures the same face distances, so only round-off can separate them.
      if (std::abs(P.maxSlack(p)) < 1e-12) continue;
      EXPECT_EQ(P.contains(p), box.contains(p));
      inside += box.contains(p);
      const Vec3 p_B = box.X_FB.inverse() * p;
      EXPECT_NEAR(P.maxSlack(p), (p_B.cwiseAbs() - box.half_extents).maxCoeff(), 1e-12);
    }
  }
  EXPECT_GT(inside, 1000);
}

TEST(Polyhedron, TransformedAgreesWithTransformingPoints) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    const Polyhedron P_F = trial % 2 ? rng.convexPolytope(rng.vec3(-1, 1), rng.uniform(0.05, 1.0),
                                                          rng.uniformInt(4, 40))
                                     : Polyhedron::fromObb(rng.obb(1.0, 0.05, 0.5));
    const Iso3 X_WF = rng.pose(5.0);
    const Polyhedron P_W = P_F.transformed(X_WF);
    ASSERT_EQ(P_W.numPlanes(), P_F.numPlanes());
    ASSERT_EQ(P_W.vertices.size(), P_F.vertices.size());
    expectUnitRows(P_W);
    for (std::size_t i = 0; i < P_F.vertices.size(); ++i) {
      EXPECT_LT((P_W.vertices[i] - X_WF * P_F.vertices[i]).norm(), 1e-12);
    }
    for (int i = 0; i < 100; ++i) {
      const Vec3 p_F = rng.vec3(-2.0, 2.0);
      EXPECT_NEAR(P_W.maxSlack(X_WF * p_F), P_F.maxSlack(p_F), 1e-12);
    }
  }
}

TEST(Polyhedron, HullOfBoxCornersHasSixPlanes) {
  Random rng(testSeed());
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE(trial);
    Obb box = rng.obb(5.0, 0.01, 1.0);
    if (trial == 0) box.X_FB = Iso3::Identity();
    const auto cloud = trial % 2 ? rng.boxCloud(box, 30, 30) : rng.boxCloud(box, 0, 0);
    const Polyhedron P = Polyhedron::fromConvexHull(cloud, "box hull");
    ASSERT_EQ(P.numPlanes(), 6);
    EXPECT_EQ(P.vertices.size(), 8u);
    expectUnitRows(P);
    for (int i = 0; i < 6; ++i) {
      const Vec3 n_B = box.X_FB.linear().transpose() * P.A.row(i).transpose();
      EXPECT_NEAR(n_B.cwiseAbs().maxCoeff(), 1.0, 1e-9);
    }
    for (const Vec3& p : cloud) EXPECT_TRUE(P.contains(p, 0.0));
    EXPECT_NO_THROW(P.validate("box hull"));
  }
}

TEST(Polyhedron, HullOfRandomCloudsAgreesWithBruteForce) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    SCOPED_TRACE(trial);
    const Vec3 centre = rng.vec3(-3.0, 3.0);
    const double r = rng.uniform(0.05, 1.0);
    const auto cloud = trial % 2 ? rng.convexCloud(centre, r, rng.uniformInt(4, 25))
                                 : rng.gaussianCloud(centre, rng.vec3(0.02, 1.0), 25);
    const Polyhedron P = Polyhedron::fromConvexHull(cloud, "cloud hull");
    expectUnitRows(P);
    EXPECT_NO_THROW(P.validate("cloud hull"));
    for (const Vec3& p : cloud) ASSERT_TRUE(P.contains(p, 0.0));
    // Every kept vertex is an input point lying on the boundary.
    for (const Vec3& v : P.vertices) EXPECT_NEAR(P.maxSlack(v), 0.0, 1e-12);
    Vec3 c = Vec3::Zero();
    for (const Vec3& v : P.vertices) c += v;
    c /= static_cast<double>(P.vertices.size());
    // A vertex pushed away from an interior point leaves the hull.
    for (const Vec3& v : P.vertices) EXPECT_GT(P.maxSlack(c + 1.01 * (v - c)), 0.0);
    for (int i = 0; i < 200; ++i) {
      const Vec3 q = centre + rng.vec3(-1.3 * r, 1.3 * r) * (trial % 2 ? 1.0 : 2.0);
      const double want = bruteForceHullSlack(cloud, q);
      if (std::abs(want) < 1e-9) continue;
      EXPECT_EQ(P.contains(q), want < 0.0) << "brute-force slack " << want;
    }
  }
}

TEST(Polyhedron, HullRejectsBadInput) {
  Random rng(testSeed());
  const Iso3 X = rng.pose(1.0);
  std::vector<Vec3> flat, line;
  for (int i = 0; i < 20; ++i) {
    flat.push_back(X * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0));
    line.push_back(X * Vec3(rng.uniform(-1, 1), 0.0, 0.0));
  }
  std::vector<Vec3> three(flat.begin(), flat.begin() + 3);
  std::vector<Vec3> nan = rng.convexCloud(Vec3::Zero(), 1.0, 10);
  nan[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Polyhedron::fromConvexHull(three, "h"), Error);
  EXPECT_THROW(Polyhedron::fromConvexHull(flat, "h"), Error);
  EXPECT_THROW(Polyhedron::fromConvexHull(line, "h"), Error);
  EXPECT_THROW(Polyhedron::fromConvexHull(nan, "h"), Error);
  expectErrorNaming([&] { Polyhedron::fromConvexHull(flat, "gripper.stl"); }, "gripper.stl",
                    "flat");
  expectErrorNaming([&] { Polyhedron::fromConvexHull(nan, "gripper.stl"); }, "gripper.stl",
                    "finite");
}

Polyhedron unitCube() { return Polyhedron::fromObb(Obb{Iso3::Identity(), Vec3(1, 1, 1)}); }

TEST(Polyhedron, ValidateRejectsBadSystems) {
  const Polyhedron cube = unitCube();
  EXPECT_NO_THROW(cube.validate("cube"));

  Polyhedron empty = cube;
  // x <= -2 contradicts -x <= 1.
  empty.b(0) = -2.0;
  expectErrorNaming([&] { empty.validate("link2"); }, "link2", "empty");

  Polyhedron three;
  three.A = cube.A.topRows(3);
  three.b = cube.b.head(3);
  expectErrorNaming([&] { three.validate("link2"); }, "link2", "unbounded");

  // The three positive faces plus one: an unbounded cone.
  Polyhedron cone;
  cone.A.resize(4, 3);
  cone.A << 1, 0, 0, 0, 1, 0, 0, 0, 1, Vec3(1, 1, 1).normalized().transpose();
  cone.b = VecX::Ones(4);
  expectErrorNaming([&] { cone.validate("link2"); }, "link2", "unbounded");

  // A square prism: bounded cross-section (finite Chebyshev radius) but infinite along z.
  Polyhedron prism;
  prism.A = cube.A.topRows(4);
  prism.b = cube.b.head(4);
  expectErrorNaming([&] { prism.validate("link2"); }, "link2", "unbounded");

  Polyhedron thin = cube;
  thin.b(0) = 0.0;
  thin.b(1) = 0.0;
  expectErrorNaming([&] { thin.validate("link2"); }, "link2", "degenerate");
  thin.b(0) = 1e-10;
  expectErrorNaming([&] { thin.validate("link2"); }, "link2", "degenerate");
  EXPECT_NO_THROW(thin.validate("link2", 1e-11));

  Polyhedron zero = cube;
  zero.A.row(2).setZero();
  expectErrorNaming([&] { zero.validate("link2"); }, "link2", "zero");

  Polyhedron scaled = cube;
  scaled.A.row(2) *= 2.0;
  expectErrorNaming([&] { scaled.validate("link2"); }, "link2", "unit");

  Polyhedron nan = cube;
  nan.b(3) = std::numeric_limits<double>::quiet_NaN();
  expectErrorNaming([&] { nan.validate("link2"); }, "link2", "finite");

  Polyhedron mismatch = cube;
  mismatch.b.resize(5);
  expectErrorNaming([&] { mismatch.validate("link2"); }, "link2", "rows");
}

TEST(Polyhedron, ValidateAcceptsRandomHullsAndPosedBoxes) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    EXPECT_NO_THROW(
        rng.convexPolytope(rng.vec3(-2, 2), rng.uniform(0.01, 1.0), rng.uniformInt(4, 60))
            .validate("hull"));
    EXPECT_NO_THROW(Polyhedron::fromObb(rng.obb(5.0, 0.001, 1.0)).validate("box"));
  }
}

}  // namespace
}  // namespace manipcd
