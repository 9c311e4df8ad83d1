// The indexed points path (Request::use_index) against Algorithm 1 as written: identical verdicts,
// pairs and contacts on seeded random configurations, adversarial samples on box faces, and the
// batched API against one-by-one checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <tuple>

#include "collision/link_box_chain.h"
#include "collision/point_index.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "util/random_geometry.h"
#include "util/results.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using test::describe;
using test::expectSameResult;

// The indexed path against every pair and every sample, for the points method (certified or
// not) and, when not certified, the exact method too. *colliding counts the points verdicts.
void compareModes(const Checker& checker, std::span<const double> q, double margin, bool certified,
                  const std::string& what, bool with_contacts, int* colliding) {
  for (Method method : {Method::kPoints, Method::kExact}) {
    if (certified && method != Method::kPoints) continue;
    for (ContactMode mode : {ContactMode::kNone, ContactMode::kPerPair, ContactMode::kAll}) {
      if (mode != ContactMode::kNone && !with_contacts) continue;
      Request req;
      req.method = method;
      req.margin = margin;
      req.certified = certified;
      req.contacts = mode;
      req.use_index = false;
      const Result naive = checker.check(q, req);
      req.use_index = true;
      const Result fast = checker.check(q, req);
      expectSameResult(fast, naive,
                       what + " " + methodName(method) + " mode " +
                           std::to_string(static_cast<int>(mode)));
      if (method == Method::kPoints && mode == ContactMode::kNone && colliding)
        *colliding += naive.colliding;
    }
  }
}

class FastPathOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(FastPathOnScene, RandomConfigurationsMatchNaive) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  constexpr int kConfigs = 10000;
  int colliding = 0;
  for (int n = 0; n < kConfigs; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    // Margins: none, small, and large enough to reach most obstacles.
    const double margin = (n % 4 == 1) ? 0.01 : (n % 4 == 3) ? rng.uniform(0.0, 0.08) : 0.0;
    compareModes(checker, q, margin, false, "configuration " + std::to_string(n), true, &colliding);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(colliding, kConfigs / 20);
  EXPECT_LT(colliding, kConfigs - kConfigs / 20);
}

TEST_P(FastPathOnScene, CertifiedMatchesNaiveCertified) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  for (const Obstacle& o : w.scene.obstacles)
    if (!o.samples.covering_radius_is_bound) GTEST_SKIP() << o.name << " has no covering bound";
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  constexpr int kConfigs = 10000;
  int colliding = 0;
  for (int n = 0; n < kConfigs; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    const double margin = (n % 2 == 1) ? rng.uniform(0.0, 0.05) : 0.0;
    compareModes(checker, q, margin, true, "configuration " + std::to_string(n), n % 4 == 0,
                 &colliding);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(colliding, kConfigs / 20);
}

TEST_P(FastPathOnScene, BatchEqualsSerial) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  constexpr int kConfigs = 3001;
  std::vector<double> rows;
  for (int n = 0; n < kConfigs; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    rows.insert(rows.end(), q.begin(), q.end());
  }
  const std::size_t dof = static_cast<std::size_t>(w.robot.numDof());
  for (bool use_index : {true, false}) {
    Request req;
    req.use_index = use_index;
    req.margin = 0.005;
    std::vector<std::uint8_t> serial;
    for (int n = 0; n < kConfigs; ++n)
      serial.push_back(checker.check(std::span(rows).subspan(n * dof, dof), req).colliding);
    for (int threads : {1, 2, 3, 0})
      EXPECT_EQ(checker.checkBatch(rows, req, threads), serial) << "threads " << threads;
  }
  EXPECT_TRUE(checker.checkBatch({}, {}, 4).empty());
  EXPECT_THROW(checker.checkBatch(std::span(rows).first(dof + 1)), Error);
}

INSTANTIATE_TEST_SUITE_P(Scenes, FastPathOnScene,
                         ::testing::Values("scene1", "scene2", "scene3", "table_scan"));

// A scene whose samples sit exactly on (and 1 ulp .. 1e-8 m around) the faces, edges and corners
// of the link boxes at a few configurations, among filler points in cells that graze the boxes.
Scene adversarialScene(const test::LoadedScenario& w, const std::vector<std::vector<double>>& qs,
                       double margin, test::Random& rng) {
  std::vector<int> links(w.robot.collisionLinks().begin(), w.robot.collisionLinks().end());
  std::vector<Obb> obb_L;
  for (int l : links) obb_L.push_back(*w.robot.links()[l].obb_L);
  const LinkBoxChain chain(w.robot, links, obb_L);
  Scene scene;
  scene.name = "adversarial";
  const double offsets[] = {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 3e-9, -3e-9, 1e-8};
  for (std::size_t qi = 0; qi < qs.size(); ++qi) {
    std::vector<Obb> box_W(links.size());
    chain.boxes(qs[qi], box_W);
    for (std::size_t li = 0; li < links.size(); ++li) {
      const Obb& b = box_W[li];
      const Mat3 R = b.X_FB.linear();
      const Vec3 c = b.X_FB.translation();
      const Vec3 h = b.half_extents.array() + margin;
      Obstacle o;
      o.name = "adv_" + std::to_string(qi) + "_" + std::to_string(li);
      // Pick one face side per obstacle so that most obstacles stay clear of the other links.
      const int face_axis = rng.uniformInt(0, 2);
      const double side = rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0;
      for (int s1 = -1; s1 <= 1; ++s1)
        for (int s2 = -1; s2 <= 1; ++s2)
          for (double off : offsets) {
            Vec3 u = Vec3::Zero();
            u[face_axis] = side * (h[face_axis] + off);
            u[(face_axis + 1) % 3] = s1 * h[(face_axis + 1) % 3];
            u[(face_axis + 2) % 3] = s2 * h[(face_axis + 2) % 3];
            o.samples.points.push_back(c + R * u);
          }
      // Filler: a plate of points just outside the face, 1e-9 .. 1e-6 m away.
      for (int k = 0; k < 200; ++k) {
        Vec3 u;
        u[face_axis] = side * (h[face_axis] + std::pow(10.0, rng.uniform(-9, -6)));
        u[(face_axis + 1) % 3] = rng.uniform(-1.2, 1.2) * h[(face_axis + 1) % 3];
        u[(face_axis + 2) % 3] = rng.uniform(-1.2, 1.2) * h[(face_axis + 2) % 3];
        o.samples.points.push_back(c + R * u);
      }
      Vec3 lo = Vec3::Constant(1e300), hi = -lo;
      for (std::size_t i = 0; i < o.samples.points.size(); ++i) {
        lo = lo.cwiseMin(o.samples.points[i]);
        hi = hi.cwiseMax(o.samples.points[i]);
      }
      o.aabb_min_W = lo;
      o.aabb_max_W = hi;
      scene.obstacles.push_back(std::move(o));
    }
  }
  return scene;
}

TEST(FastPath, SamplesOnBoxFacesMatchNaive) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  for (double margin : {0.0, 0.01}) {
    std::vector<std::vector<double>> qs;
    for (int k = 0; k < 3; ++k) qs.push_back(test::randomConfiguration(w.robot, rng));
    const Scene scene = adversarialScene(w, qs, margin, rng);
    const Checker checker(w.robot, scene);
    int colliding = 0;
    for (std::size_t qi = 0; qi < qs.size(); ++qi)
      compareModes(checker, qs[qi], margin, false, "face configuration " + std::to_string(qi), true,
                   &colliding);
    // The samples exactly on faces are inside (|u| <= h holds or fails the same way for both).
    EXPECT_EQ(colliding, static_cast<int>(qs.size()));
    // Configurations nearby: boxes move by a little, the samples now graze cells at all sides.
    for (int n = 0; n < 300; ++n) {
      std::vector<double> q = qs[n % qs.size()];
      for (double& v : q) v += rng.uniform(-1e-6, 1e-6) * (n % 3);
      compareModes(checker, q, margin, false, "nearby configuration " + std::to_string(n), true,
                   nullptr);
      if (HasFatalFailure()) return;
    }
  }
}

// The chain's vectorised sin/cos against libm: within a few ulp on the joint range and beyond.
TEST(LinkBoxChain, SinCosMatchesLibm) {
  test::Random rng(test::testSeed());
  std::vector<double> x = {0.0,   -0.0,         M_PI / 4, -M_PI / 4, M_PI / 2, M_PI,
                           -M_PI, 3 * M_PI / 2, 2 * M_PI, 1e-300,    100.0,    -1000.0};
  for (int i = 0; i < 5000; ++i) x.push_back(rng.uniform(-20.0, 20.0));
  for (int i = 0; i < 37; ++i) x.push_back(i * M_PI / 8);
  std::vector<double> s(x.size()), c(x.size());
  sinCos(x.data(), s.data(), c.data(), static_cast<int>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(s[i], std::sin(x[i]), 4e-16) << "x = " << x[i];
    EXPECT_NEAR(c[i], std::cos(x[i]), 4e-16) << "x = " << x[i];
  }
}

// Stage 3 alone: the leaves visited hold every sample inside the box, for boxes whose faces pass
// exactly through samples and cell bounds.
TEST(PointIndex, LeavesHoldEverySampleInside) {
  test::Random rng(test::testSeed());
  Scene scene;
  for (int o = 0; o < 4; ++o) {
    Obstacle obs;
    obs.name = "cloud" + std::to_string(o);
    const Iso3 X = rng.pose(0.5);
    for (int i = 0; i < 3000; ++i) {
      // Points on a coarse lattice, so that many share coordinates with cell bounds.
      const Vec3 u(rng.uniformInt(-10, 10) * 0.01, rng.uniformInt(-10, 10) * 0.01,
                   rng.uniformInt(-3, 3) * 0.01);
      obs.samples.points.push_back(X * u);
    }
    scene.obstacles.push_back(std::move(obs));
  }
  const PointIndex index(scene);
  int inside_total = 0;
  for (int n = 0; n < 2000; ++n) {
    const int o = rng.uniformInt(0, 3);
    const PointsSoA& pts = scene.obstacles[o].samples.points;
    raw::BoxW<double> b{};
    const Mat3 R = rng.rotation().toRotationMatrix();
    // Centre on a sample and a face through another sample: boxes that graze cells exactly.
    const Vec3 c = pts[rng.uniformInt(0, static_cast<int>(pts.size()) - 1)];
    const Vec3 p = pts[rng.uniformInt(0, static_cast<int>(pts.size()) - 1)];
    for (int k = 0; k < 3; ++k) {
      b.c[k] = c[k];
      for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
    }
    double u[3];
    raw::toBoxFrame(b, p.x(), p.y(), p.z(), u);
    for (int k = 0; k < 3; ++k) b.h[k] = rng.uniform(0.0, 0.05);
    const int k = rng.uniformInt(0, 2);
    b.h[k] = std::fabs(u[k]);
    std::set<std::int64_t> expect, got;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (raw::pointInBox(b, pts.x[i], pts.y[i], pts.z[i])) expect.insert(static_cast<long>(i));
    std::vector<std::uint64_t> mask(index.numMaskWords());
    index.candidates(b, 0.0, mask.data());
    if (mask[o / 64] >> (o % 64) & 1) {
      index.forLeaves(o, b, 0.0, [&](std::size_t first, std::size_t count) {
        for (std::size_t i = first; i < first + count; ++i)
          if (raw::pointInBox(b, index.x(o)[i], index.y(o)[i], index.z(o)[i]))
            got.insert(index.originalIndex(o, i));
        return false;
      });
    }
    ASSERT_EQ(got, expect) << "box " << n;
    inside_total += static_cast<int>(expect.size());
  }
  EXPECT_GT(inside_total, 2000);
}

}  // namespace
}  // namespace manipcd
