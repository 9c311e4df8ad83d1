// The facade against slow, independent references on seeded random configurations.
#include <gtest/gtest.h>

#include <set>
#include <thread>
#include <tuple>

#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "sim/trajectory.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using PairSet = std::set<std::tuple<int, int, int>>;

PairSet pairsOf(const Result& r) {
  PairSet s;
  for (const PairHit& p : r.pairs) s.insert({p.link, p.obstacle, p.other_link});
  return s;
}

std::vector<Obb> worldBoxes(const RobotModel& robot, const std::vector<double>& q, double margin) {
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  std::vector<Obb> out;
  for (int l : robot.collisionLinks()) {
    Obb b = robot.links()[l].obb_L->transformed(X_WL[l]);
    b.half_extents.array() += margin;
    out.push_back(b);
  }
  return out;
}

// Algorithm 1 as written: every point against every link box, through Obb::contains.
PairSet referencePointPairs(const RobotModel& robot, const Scene& scene,
                            const std::vector<double>& q, double margin) {
  PairSet s;
  const std::vector<Obb> boxes = worldBoxes(robot, q, margin);
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
      const PointsSoA& pts = scene.obstacles[o].samples.points;
      for (std::size_t k = 0; k < pts.size(); ++k)
        if (boxes[i].contains(pts[k])) {
          s.insert({robot.collisionLinks()[i], static_cast<int>(o), -1});
          break;
        }
    }
  return s;
}

PairSet referenceSelfPairs(const RobotModel& robot, const std::vector<double>& q, double margin) {
  PairSet s;
  const std::vector<Obb> boxes = worldBoxes(robot, q, margin);
  auto slot = [&](int link) {
    const auto& cl = robot.collisionLinks();
    return std::find(cl.begin(), cl.end(), link) - cl.begin();
  };
  for (const auto& [a, b] : robot.selfCollisionPairs())
    if (obbsOverlapSat(boxes[slot(a)], boxes[slot(b)])) s.insert({a, -1, b});
  return s;
}

PairSet withoutSelf(const PairSet& s) {
  PairSet out;
  for (const auto& t : s)
    if (std::get<1>(t) >= 0) out.insert(t);
  return out;
}

class CheckerOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(CheckerOnScene, PointsMatchBruteForceAndImplyLp) {
  const test::LoadedScenario w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int colliding = 0, free = 0;
  for (int n = 0; n < 300; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    const double margin = (n % 3 == 0) ? rng.uniform(0.0, 0.03) : 0.0;
    Request req;
    req.method = Method::kPoints;
    req.margin = margin;
    req.contacts = ContactMode::kPerPair;
    const Result per_pair = checker.check(q, req);
    const PairSet expect_points = referencePointPairs(w.robot, w.scene, q, margin);
    const PairSet expect_self = referenceSelfPairs(w.robot, q, margin);
    PairSet expect = expect_points;
    expect.insert(expect_self.begin(), expect_self.end());
    ASSERT_EQ(pairsOf(per_pair), expect) << "configuration " << n;
    EXPECT_EQ(per_pair.colliding, !expect.empty());

    req.contacts = ContactMode::kNone;
    const Result verdict = checker.check(q, req);
    ASSERT_EQ(verdict.colliding, per_pair.colliding) << "configuration " << n;
    ASSERT_LE(verdict.pairs.size(), 1u);
    if (verdict.colliding) {
      EXPECT_TRUE(expect.count(*pairsOf(verdict).begin()));
    }

    // A sample inside a link is a point common to both solids: method 1 must see the pair.
    req.method = Method::kLp;
    req.contacts = ContactMode::kPerPair;
    const PairSet lp = pairsOf(checker.check(q, req));
    for (const auto& p : withoutSelf(expect)) EXPECT_TRUE(lp.count(p)) << "configuration " << n;
    (per_pair.colliding ? colliding : free)++;
  }
  // The random set must exercise both outcomes, or the comparison proves little.
  EXPECT_GT(colliding, 10);
  EXPECT_GT(free, 10);
}

TEST_P(CheckerOnScene, LpMatchesSeparatingAxesForBoxObstacles) {
  const test::LoadedScenario w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int hits = 0;
  for (int n = 0; n < 200; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kLp;
    req.contacts = ContactMode::kPerPair;
    req.self_collision = false;
    const Result r = checker.check(q, req);
    const std::vector<Obb> boxes = worldBoxes(w.robot, q, 0.0);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      for (std::size_t o = 0; o < w.scene.obstacles.size(); ++o) {
        const Polyhedron& Q = w.scene.obstacles[o].polyhedron_W;
        const IntersectionResult lp = intersectPolyhedra(Polyhedron::fromObb(boxes[i]), Q);
        const bool in_result = pairsOf(r).count({w.robot.collisionLinks()[i], int(o), -1}) > 0;
        EXPECT_EQ(in_result, lp.intersecting);
        // Exact oracle where the obstacle is a box (6 planes): SAT on its hull vertices' box.
        // (a frustum also has 6 planes and 8 vertices: only a perfect box fit counts).
        if (Q.numPlanes() == 6 && Q.vertices.size() == 8 && std::abs(lp.depth) > 1e-9) {
          const ObbFit fit = fitEnclosingObb(Q.vertices, "obstacle");
          if (fit.volume_ratio < 1.0 + 1e-9) {
            EXPECT_EQ(lp.intersecting, obbsOverlapSat(boxes[i], fit.obb)) << "configuration " << n;
          }
        }
        hits += lp.intersecting;
      }
    }
  }
  EXPECT_GT(hits, 0);
}

TEST_P(CheckerOnScene, ContactsFollowBulletConvention) {
  const test::LoadedScenario w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int checked = 0;
  for (int n = 0; n < 200 && checked < 2000; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kPoints;
    req.contacts = ContactMode::kAll;
    req.self_collision = false;
    const Result r = checker.check(q, req);
    const std::vector<Iso3> X_WL = forwardKinematics(w.robot, q);
    for (const Contact& c : r.contacts) {
      const Obb box = w.robot.links()[c.link].obb_L->transformed(X_WL[c.link]);
      ASSERT_TRUE(box.contains(c.p_W, 1e-12));
      EXPECT_LE(c.depth, 0.0);
      EXPECT_NEAR(c.normal_W.norm(), 1.0, 1e-12);
      // The point on the link (p + n * depth) lies on the box surface, no deeper than |depth|.
      const Vec3 on_link = c.p_W + c.normal_W * c.depth;
      EXPECT_TRUE(box.contains(on_link, 1e-9));
      const Polyhedron P = Polyhedron::fromObb(box);
      EXPECT_NEAR(P.maxSlack(on_link), 0.0, 1e-9);
      EXPECT_NEAR(P.maxSlack(c.p_W), c.depth, 1e-9);
      EXPECT_EQ(w.scene.obstacles[c.obstacle].samples.points[c.point], c.p_W);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

TEST_P(CheckerOnScene, LinkPointsImplyLp) {
  const test::LoadedScenario w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int hits = 0;
  for (int n = 0; n < 100; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kLinkPoints;
    req.contacts = ContactMode::kPerPair;
    req.self_collision = false;
    const Result r = checker.check(q, req);
    req.method = Method::kLp;
    const PairSet lp = pairsOf(checker.check(q, req));
    for (const auto& p : pairsOf(r)) EXPECT_TRUE(lp.count(p)) << "configuration " << n;
    for (const Contact& c : r.contacts) {
      EXPECT_LE(c.depth, 0.0);
      const Polyhedron& Q = w.scene.obstacles[c.obstacle].polyhedron_W;
      EXPECT_NEAR(Q.maxSlack(c.p_W), 0.0, 1e-9);  // on the obstacle surface
    }
    hits += r.colliding;
  }
  EXPECT_GT(hits, 0);
}

TEST_P(CheckerOnScene, QueriesAreThreadSafe) {
  const test::LoadedScenario w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  std::vector<std::vector<double>> qs;
  for (int n = 0; n < 64; ++n) qs.push_back(test::randomConfiguration(w.robot, rng));
  Request req;
  req.contacts = ContactMode::kPerPair;
  std::vector<PairSet> serial;
  for (const auto& q : qs) serial.push_back(pairsOf(checker.check(q, req)));
  std::vector<std::vector<PairSet>> par(4, std::vector<PairSet>(qs.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      Request r2 = req;
      if (t % 2) r2.method = Method::kLinkPoints;  // also exercises the lazy IV-A setup
      for (std::size_t i = 0; i < qs.size(); ++i) {
        const PairSet s = pairsOf(checker.check(qs[i], r2));
        if (t % 2 == 0) par[t][i] = s;
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; t += 2) EXPECT_EQ(par[t], serial);
}

// The default trajectories against method 1 (exact for these polyhedral obstacles). Sampling can
// only miss contacts, never invent them; a miss must be a shallow one, where the largest ball
// inside both solids is smaller than the covering radius.
TEST_P(CheckerOnScene, DefaultTrajectoryVerdictsAgreeWithMethodOne) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  ASSERT_TRUE(w.scene.trajectory.has_value());
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  ASSERT_EQ(t.q.size(), 100u);
  double rho = 0.0;
  for (const Obstacle& o : w.scene.obstacles) rho = std::max(rho, o.samples.covering_radius);
  int colliding = 0, misses = 0;
  for (std::size_t s = 0; s < t.q.size(); ++s) {
    Request req;
    req.contacts = ContactMode::kPerPair;
    const Result points = checker.check(t.q[s], req);
    req.method = Method::kLp;
    const Result lp = checker.check(t.q[s], req);
    const PairSet lp_pairs = pairsOf(lp);
    for (const auto& p : pairsOf(points)) EXPECT_TRUE(lp_pairs.count(p)) << "step " << s;
    if (points.colliding != lp.colliding) {
      ++misses;
      for (const Contact& c : lp.contacts) EXPECT_GT(c.depth, -rho) << "step " << s;
    }
    colliding += lp.colliding;
  }
  std::cout << GetParam() << ": " << colliding << " colliding steps (method 1), " << misses
            << " missed by the sampled method\n";
  EXPECT_GT(colliding, 5);
  EXPECT_LT(colliding, 95);
  EXPECT_LE(misses, 3);
}

INSTANTIATE_TEST_SUITE_P(Scenes, CheckerOnScene, ::testing::Values("scene1", "scene2", "scene3"));

TEST(Checker, MarginCatchesPointsJustOutside) {
  const test::LoadedScenario w = test::loadBuiltinScenario("scene1");
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int found = 0;
  for (int n = 0; n < 2000 && found < 20; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kPoints;
    req.self_collision = false;
    if (checker.check(q, req).colliding) continue;
    // Closest sample to any link box: with a margin just above its distance the pair collides.
    const std::vector<Obb> boxes = worldBoxes(w.robot, q, 0.0);
    double best = 1e9;
    for (const Obb& b : boxes) {
      const Polyhedron P = Polyhedron::fromObb(b);
      for (const Obstacle& o : w.scene.obstacles)
        for (std::size_t k = 0; k < o.samples.points.size(); ++k)
          best = std::min(best, P.maxSlack(o.samples.points[k]));
    }
    if (best > 0.05) continue;
    req.margin = best * 0.999;
    EXPECT_FALSE(checker.check(q, req).colliding);
    req.margin = best * 1.001 + 1e-12;
    EXPECT_TRUE(checker.check(q, req).colliding);
    ++found;
  }
  EXPECT_GT(found, 0);
}

TEST(Checker, RejectsWrongSizeAndBadMargin) {
  const test::LoadedScenario w = test::loadBuiltinScenario("scene1");
  const Checker checker(w.robot, w.scene);
  EXPECT_THROW(checker.check(std::vector<double>(3, 0.0)), Error);
  Request req;
  req.margin = std::nan("");
  EXPECT_THROW(checker.check(std::vector<double>(w.robot.numDof(), 0.0), req), Error);
}

TEST(Checker, ParsesMethodNames) {
  EXPECT_EQ(parseMethod("exact"), Method::kExact);
  EXPECT_EQ(Request{}.method, Method::kExact);
  EXPECT_EQ(parseMethod("lp"), Method::kLp);
  EXPECT_EQ(parseMethod("points"), Method::kPoints);
  EXPECT_EQ(parseMethod("link-points"), Method::kLinkPoints);
  EXPECT_THROW(parseMethod("gjk?"), Error);
}

}  // namespace
}  // namespace manipcd
