// Distance queries (issue 8) against Bullet's GJK (btGjkPairDetector + btGjkEpaPenetrationDepthSolver,
// float64 libraries, every margin 0: a btBoxShape keeps its margin inside the extents and rounds
// its corners, so setMargin(0) makes it the exact box; a point is a btSphereShape of radius 0,
// whose margin is its radius). Separated pairs must agree to 1e-6 m (measured: ~1e-15); for
// overlapping pairs EPA's depth is compared loosely and its error reported.
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "manipcd/bullet/NarrowPhaseCollision/GjkReference.h"
#include "manipcd/collision/distance.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

constexpr double kAgree = 1e-6;  // metres, separated pairs
constexpr double kEpaLoose = 1e-4;  // metres, overlapping pairs (EPA's own tolerance)

std::unique_ptr<btBoxShape> exactBox(const Obb& box) {
  auto s = std::make_unique<btBoxShape>(
      btVector3(box.half_extents.x(), box.half_extents.y(), box.half_extents.z()));
  s->setMargin(0);
  return s;
}

// The box shape's frame is the box's own: the pose to hand to GJK is X_FB.
GjkDistance gjkBoxPoint(const Obb& box_W, const Vec3& p_W) {
  const auto box = exactBox(box_W);
  btSphereShape point(0.0);
  Iso3 X_WP = Iso3::Identity();
  X_WP.translation() = p_W;
  return gjkSignedDistance(*box, box_W.X_FB, point, X_WP);
}

GjkDistance gjkBoxBox(const Obb& a_W, const Obb& b_W) {
  const auto a = exactBox(a_W), b = exactBox(b_W);
  return gjkSignedDistance(*a, a_W.X_FB, *b, b_W.X_FB);
}

TEST(DistanceVsGjk, BoxShapeWithZeroMarginIsTheExactBox) {
  // Guard for the margin note: the corner distance of a unit box is exact only at margin 0.
  Obb box;
  box.half_extents = Vec3(0.2, 0.2, 0.2);
  const Vec3 p(0.4, 0.4, 0.4);
  const GjkDistance g = gjkBoxPoint(box, p);
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.distance, std::sqrt(3.0) * 0.2, 1e-12);
  EXPECT_NEAR(pointBoxSignedDistance(box, p), g.distance, 1e-12);
}

TEST(DistanceVsGjk, PointOutsideBox) {
  test::Random rng(test::testSeed());
  double worst = 0.0, worst_normal = 0.0;
  int n = 0;
  for (int it = 0; it < 5000; ++it) {
    const Obb box = rng.obb(1.0, 0.01, 0.5);
    Vec3 p = rng.pointInObb(box, 0.5);
    Vec3 p_box, normal;
    const double d = pointBoxSignedDistance(box, p, &p_box, &normal);
    if (d < 1e-4) continue;  // inside or grazing: the next test
    const GjkDistance g = gjkBoxPoint(box, p);
    ASSERT_TRUE(g.valid);
    EXPECT_NEAR(d, g.distance, kAgree) << "it " << it;
    // GJK's normal points from B (the point) toward A (the box), as ours does.
    EXPECT_LT((normal - g.normal_on_b_W).norm(), kAgree) << "it " << it;
    // The closest point on the box is unique: p + normal * d from both.
    const Vec3 gjk_on_box = g.p_on_b_W + g.normal_on_b_W * g.distance;
    EXPECT_LT((p_box - gjk_on_box).norm(), kAgree) << "it " << it;
    worst = std::max(worst, std::fabs(d - g.distance));
    worst_normal = std::max(worst_normal, (normal - g.normal_on_b_W).norm());
    ++n;
  }
  std::cout << "[ measured ] " << n << " point-box pairs outside: max |d - gjk| = " << worst
            << " m, max normal difference " << worst_normal << "\n";
  EXPECT_GT(n, 2000);
}

TEST(DistanceVsGjk, PointInsideBoxAgainstEpa) {
  test::Random rng(test::testSeed());
  double worst = 0.0;
  int n = 0, invalid = 0;
  for (int it = 0; it < 3000; ++it) {
    const Obb box = rng.obb(1.0, 0.02, 0.5);
    const Vec3 p = rng.pointInObb(box, -1e-3);
    const double d = pointBoxSignedDistance(box, p);
    ASSERT_LT(d, 0.0);
    const GjkDistance g = gjkBoxPoint(box, p);
    if (!g.valid) {
      ++invalid;
      continue;
    }
    EXPECT_NEAR(d, g.distance, kEpaLoose) << "it " << it;
    worst = std::max(worst, std::fabs(d - g.distance));
    ++n;
  }
  std::cout << "[ measured ] " << n << " points inside (EPA): max |d - epa| = " << worst << " m, "
            << invalid << " without an EPA result\n";
  EXPECT_GT(n, 2500);
}

TEST(DistanceVsGjk, DisjointBoxPairs) {
  test::Random rng(test::testSeed());
  double worst = 0.0, worst_dir = 0.0;
  int n = 0;
  for (int it = 0; it < 5000; ++it) {
    const Obb a = rng.obb(0.6, 0.02, 0.3), b = rng.obb(0.6, 0.02, 0.3);
    const LinkPairDistance d = boxBoxSignedDistance(a, b);
    if (d.distance < 1e-4) continue;
    const GjkDistance g = gjkBoxBox(a, b);
    ASSERT_TRUE(g.valid);
    EXPECT_NEAR(d.distance, g.distance, kAgree) << "it " << it;
    // The closest-point difference vector of two convex sets is unique (the witnesses need not
    // be: parallel faces), so compare it rather than the points.
    const Vec3 ours = d.p_link_W - d.p_W, theirs = g.normal_on_b_W * g.distance;
    EXPECT_LT((ours - theirs).norm(), kAgree) << "it " << it;
    worst = std::max(worst, std::fabs(d.distance - g.distance));
    worst_dir = std::max(worst_dir, (ours - theirs).norm());
    ++n;
  }
  std::cout << "[ measured ] " << n << " disjoint box pairs: max |d - gjk| = " << worst
            << " m, max |difference vector| = " << worst_dir << " m\n";
  EXPECT_GT(n, 1000);
}

TEST(DistanceVsGjk, OverlappingBoxPairsAgainstEpa) {
  test::Random rng(test::testSeed());
  double worst = 0.0, sum = 0.0;
  int n = 0, invalid = 0, epa_shallower = 0, epa_off = 0;
  for (int it = 0; it < 3000; ++it) {
    const Obb a = rng.obb(0.2, 0.05, 0.3), b = rng.obb(0.2, 0.05, 0.3);
    const LinkPairDistance d = boxBoxSignedDistance(a, b);
    if (d.distance > -1e-4) continue;
    const GjkDistance g = gjkBoxBox(a, b);
    if (!g.valid || g.distance > 0) {
      ++invalid;
      continue;
    }
    const double err = std::fabs(d.distance - g.distance);
    // Ours is the exact minimum over all directions: a shallower EPA depth is not a separating
    // translation.
    if (g.distance > d.distance + 1e-9) ++epa_shallower;
    worst = std::max(worst, err);
    sum += err;
    ++n;
    if (err > kEpaLoose) {
      // A disagreement must be EPA's: our translation separates the boxes, and where EPA claims a
      // shallower depth its own translation leaves them overlapping.
      ++epa_off;
      Obb ours = a, theirs = a;
      ours.X_FB.translation() -= d.normal_W * d.distance * (1.0 + 1e-9);
      theirs.X_FB.translation() -= g.normal_on_b_W * g.distance * (1.0 + 1e-9);
      EXPECT_GT(boxBoxSignedDistance(ours, b).distance, -1e-9) << "it " << it;
      if (g.distance > d.distance) {
        EXPECT_LT(boxBoxSignedDistance(theirs, b).distance, -1e-6) << "it " << it;
      }
    }
  }
  std::cout << "[ measured ] " << n << " overlapping box pairs (EPA): max |depth - epa| = " << worst
            << " m, mean " << (n ? sum / n : 0.0) << " m, EPA shallower than the SAT minimum on "
            << epa_shallower << ", off by more than " << kEpaLoose << " m on " << epa_off
            << " (EPA's translation checked), no EPA result on " << invalid << "\n";
  EXPECT_LE(epa_off, n / 100);
  EXPECT_GT(n, 500);
  EXPECT_LE(invalid, n / 100);
}

// The robot in the paper's scenes: self distances against GJK on the link boxes, and the sampled
// obstacle distance against GJK on the exact convex obstacles (d_s - ρ <= d_true <= d_s).
TEST(DistanceVsGjk, ScenesLinksAgainstExactGeometry) {
  test::Random rng(test::testSeed());
  int self_checked = 0, obstacle_checked = 0;
  double worst_self = 0.0, worst_slack = 0.0;
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const DistanceQuery query(w.robot, w.scene);
    const std::size_t no = w.scene.obstacles.size();
    std::vector<std::unique_ptr<btConvexHullShape>> hulls;
    for (const Obstacle& o : w.scene.obstacles)
      hulls.push_back(o.convex && o.polyhedron_W.vertices.size() >= 4
                          ? makeReferenceHull(o.polyhedron_W.vertices)
                          : nullptr);
    const auto& cl = w.robot.collisionLinks();
    for (int it = 0; it < 60; ++it) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      const DistanceResult d = query.compute(q);
      const std::vector<Obb> boxes = query.linkBoxes(q);
      for (const LinkPairDistance& p : d.self) {
        const auto sa = std::find(cl.begin(), cl.end(), p.link) - cl.begin();
        const auto sb = std::find(cl.begin(), cl.end(), p.other_link) - cl.begin();
        if (p.distance < 1e-4) continue;
        const GjkDistance g = gjkBoxBox(boxes[sa], boxes[sb]);
        ASSERT_TRUE(g.valid);
        EXPECT_NEAR(p.distance, g.distance, kAgree) << name;
        worst_self = std::max(worst_self, std::fabs(p.distance - g.distance));
        ++self_checked;
      }
      for (std::size_t s = 0; s < cl.size(); ++s)
        for (std::size_t o = 0; o < no; ++o) {
          const Obstacle& obs = w.scene.obstacles[o];
          if (!hulls[o] || !obs.samples.covering_radius_is_bound) continue;
          const auto box = exactBox(boxes[s]);
          const GjkDistance g = gjkSignedDistance(*box, boxes[s].X_FB, *hulls[o], Iso3::Identity());
          ASSERT_TRUE(g.valid);
          if (g.distance <= 1e-6) continue;  // the bound holds for links outside the obstacle
          const double ds = d.link_obstacle[s * no + o].distance;
          const double rho = obs.samples.covering_radius;
          EXPECT_LE(g.distance, ds + 1e-9) << name << " " << obs.name;
          EXPECT_GE(g.distance, ds - rho - 1e-9) << name << " " << obs.name;
          worst_slack = std::max(worst_slack, ds - g.distance);
          ++obstacle_checked;
        }
    }
  }
  std::cout << "[ measured ] " << self_checked << " self pairs: max |d - gjk| = " << worst_self
            << " m; " << obstacle_checked << " link-obstacle pairs: max d_s - d_gjk = "
            << worst_slack << " m\n";
  EXPECT_GT(self_checked, 100);
  EXPECT_GT(obstacle_checked, 100);
}

}  // namespace
}  // namespace manipcd
