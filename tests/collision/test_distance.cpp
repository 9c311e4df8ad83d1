// Distance queries (issue 8) against slow references on seeded random inputs: plain loops over
// every sample, constructions with known answers, dense surface sampling for box pairs, the
// points checker's verdicts and contacts, and `manipcd check --distance` end to end.
#include "manipcd/collision/distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "sim/trajectory.h"
#include "util/cli.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

constexpr const char* kScenes[] = {"scene1", "scene2", "scene3"};

// The reference: Euclidean distance of p to the box in its own frame, written with Eigen and no
// shared code (outside: norm of the excess; inside: minus the least slack).
double referenceDistance(const Obb& box, const Vec3& p_W) {
  const Vec3 u = box.X_FB.inverse() * p_W;
  const Vec3 e = u.cwiseAbs() - box.half_extents;
  if ((e.array() <= 0).all()) return e.maxCoeff();
  return e.cwiseMax(0.0).norm();
}

struct RefMin {
  double d = std::numeric_limits<double>::infinity();
  std::int64_t i = -1;
};

RefMin referenceMin(const Obb& box, const PointsSoA& pts) {
  RefMin r;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = referenceDistance(box, pts[i]);
    if (d < r.d) {
      r.d = d;
      r.i = static_cast<std::int64_t>(i);
    }
  }
  return r;
}

int slotOf(const RobotModel& robot, int link) {
  const auto& cl = robot.collisionLinks();
  return static_cast<int>(std::find(cl.begin(), cl.end(), link) - cl.begin());
}

// Witness consistency of one sample distance against the box it was measured to.
void expectSampleWitness(const SampleDistance& s, const Obb& box, const PointsSoA& pts,
                         const std::string& where) {
  ASSERT_GE(s.point, 0) << where;
  EXPECT_EQ(s.p_W, pts[static_cast<std::size_t>(s.point)]) << where;
  EXPECT_NEAR(s.normal_W.norm(), 1.0, 1e-12) << where;
  EXPECT_LT((s.p_link_W - (s.p_W + s.normal_W * s.distance)).norm(), 1e-12) << where;
  // The link point lies on the box surface.
  EXPECT_NEAR(referenceDistance(box, s.p_link_W), 0.0, 1e-12) << where;
}

TEST(PointBoxDistance, KnownAnswersOnFacesEdgesAndCorners) {
  test::Random rng(test::testSeed());
  for (int it = 0; it < 2000; ++it) {
    const Obb box = rng.obb(1.0, 0.01, 0.5);
    const Vec3& h = box.half_extents;
    const int k = rng.uniformInt(0, 2);
    const double s = rng.uniformInt(0, 1) ? 1.0 : -1.0;
    // A point over face (k, s): outside by t, or inside by less than every other slack.
    Vec3 u(rng.uniform(-h.x(), h.x()), rng.uniform(-h.y(), h.y()), rng.uniform(-h.z(), h.z()));
    const double t = rng.uniform(0.0, 0.3);
    u[k] = s * (h[k] + t);
    Vec3 p_box, n;
    double d = pointBoxSignedDistance(box, box.X_FB * u, &p_box, &n);
    EXPECT_NEAR(d, t, 1e-12);
    EXPECT_NEAR((n + s * box.X_FB.linear().col(k)).norm(), 0.0, 1e-9) << "normal toward the box";
    Vec3 in = u;
    double least_other = 1e9;
    for (int j = 0; j < 3; ++j)
      if (j != k) least_other = std::min(least_other, h[j] - std::fabs(u[j]));
    const double depth = rng.uniform(0.0, std::min(h[k], least_other));
    in[k] = s * (h[k] - depth);
    d = pointBoxSignedDistance(box, box.X_FB * in, &p_box, &n);
    EXPECT_NEAR(d, -depth, 1e-12);
    EXPECT_NEAR((p_box - box.X_FB * Vec3(u[0], u[1], u[2]).cwiseMin(h).cwiseMax(-h)).norm(), 0.0,
                1e-9);
    // A corner and a vector in its normal cone.
    Vec3 c, v;
    for (int j = 0; j < 3; ++j) {
      const double sj = rng.uniformInt(0, 1) ? 1.0 : -1.0;
      c[j] = sj * h[j];
      v[j] = sj * rng.uniform(0.0, 0.2);
    }
    d = pointBoxSignedDistance(box, box.X_FB * (c + v), &p_box, &n);
    EXPECT_NEAR(d, v.norm(), 1e-12);
    EXPECT_NEAR((p_box - box.X_FB * c).norm(), 0.0, 1e-12);
  }
}

TEST(BoxBoxDistance, KnownAnswersFaceToFace) {
  test::Random rng(test::testSeed());
  for (int it = 0; it < 1000; ++it) {
    const Obb a = rng.obb(1.0, 0.05, 0.4);
    // B turned about A's axis k and centred on that axis: its near face is perpendicular to the
    // axis and over A's face, so the gap along the axis is the distance (or, when small and
    // negative, the penetration depth).
    const int k = rng.uniformInt(0, 2);
    const Vec3 axis = a.X_FB.linear().col(k);
    Obb b;
    b.half_extents = rng.vec3(0.05, 0.4);
    Mat3 R_AB = Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Vec3::Unit(k)).toRotationMatrix();
    b.X_FB.linear() = a.X_FB.linear() * R_AB;
    // B's extent along the axis is its own half extent along Vec3::Unit(k) in B.
    const double least = std::min({a.half_extents.minCoeff(), b.half_extents.minCoeff()});
    const double gap = it % 2 ? rng.uniform(0.001, 0.5) : -rng.uniform(0.0, 0.2 * least);
    const double s = rng.uniformInt(0, 1) ? 1.0 : -1.0;
    b.X_FB.translation() =
        a.X_FB.translation() + s * (a.half_extents[k] + b.half_extents[k] + gap) * axis;
    const LinkPairDistance d = boxBoxSignedDistance(a, b);
    EXPECT_NEAR(d.distance, gap, 1e-12) << "it " << it;
    EXPECT_NEAR((d.normal_W + s * axis).norm(), 0.0, 1e-9) << "normal from B toward A";
    EXPECT_LT((d.p_link_W - (d.p_W + d.normal_W * d.distance)).norm(), 1e-12);
    EXPECT_NEAR(boxBoxSignedDistance(b, a).distance, gap, 1e-12) << "symmetric";
  }
}

// Random pairs: the distance equals the least over dense surface samples of A against B within
// the sampling spacing, never exceeds it, agrees with SAT on the sign, and is symmetric.
TEST(BoxBoxDistance, RandomPairsAgainstDenseSampling) {
  test::Random rng(test::testSeed());
  int disjoint = 0, overlapping = 0;
  for (int it = 0; it < 300; ++it) {
    const Obb a = rng.obb(0.3, 0.05, 0.3), b = rng.obb(0.3, 0.05, 0.3);
    const LinkPairDistance d = boxBoxSignedDistance(a, b);
    const LinkPairDistance e = boxBoxSignedDistance(b, a);
    EXPECT_NEAR(d.distance, e.distance, 1e-12);
    EXPECT_NEAR(d.normal_W.norm(), 1.0, 1e-12);
    EXPECT_LT((d.p_link_W - (d.p_W + d.normal_W * d.distance)).norm(), 1e-12);
    if (std::fabs(d.distance) > 1e-9) {
      EXPECT_EQ(d.distance <= 0, obbsOverlapSat(a, b)) << it;
    }
    if (d.distance <= 0) {
      ++overlapping;
      // Moving A by the depth along the normal makes the boxes touch; a bit less keeps them
      // overlapping.
      Obb moved = a;
      moved.X_FB.translation() -= d.normal_W * d.distance * (1.0 + 1e-9) - d.normal_W * 1e-9;
      EXPECT_GT(boxBoxSignedDistance(moved, b).distance, 0.0) << it;
      Obb less = a;
      less.X_FB.translation() -= d.normal_W * d.distance * (1.0 - 1e-6);
      if (-d.distance > 1e-6) {
        EXPECT_LE(boxBoxSignedDistance(less, b).distance, 0.0) << it;
      }
      continue;
    }
    ++disjoint;
    // Witnesses lie on the surfaces and are d apart.
    EXPECT_NEAR(referenceDistance(a, d.p_link_W), 0.0, 1e-12);
    EXPECT_NEAR(referenceDistance(b, d.p_W), 0.0, 1e-12);
    EXPECT_NEAR((d.p_link_W - d.p_W).norm(), d.distance, 1e-12);
    // Dense grid on A's faces: every sample is at least d from B, and the nearest is within the
    // grid's covering radius of d.
    constexpr int n = 40;
    double best = 1e9;
    const Vec3& h = a.half_extents;
    for (int f = 0; f < 6; ++f)
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Vec3 u;
          const int k = f / 2, k1 = (k + 1) % 3, k2 = (k + 2) % 3;
          u[k] = f % 2 ? -h[k] : h[k];
          u[k1] = -h[k1] + 2 * h[k1] * i / n;
          u[k2] = -h[k2] + 2 * h[k2] * j / n;
          const double dp = referenceDistance(b, a.X_FB * u);
          EXPECT_GE(dp, d.distance - 1e-12);
          best = std::min(best, dp);
        }
    const double rho = std::sqrt(2.0) * h.maxCoeff() / n;
    EXPECT_LE(best, d.distance + rho + 1e-12) << it;
  }
  EXPECT_GT(disjoint, 20);
  EXPECT_GT(overlapping, 20);
}

// The fast path against plain loops over every sample, per (link, obstacle), on all scenes.
TEST(DistanceQuery, MatchesPlainLoopsOnRandomConfigurations) {
  test::Random rng(test::testSeed());
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const DistanceQuery query(w.robot, w.scene);
    const std::size_t no = w.scene.obstacles.size();
    for (int it = 0; it < 40; ++it) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      DistanceRequest req;
      req.margin = it % 3 == 0 ? 0.0 : rng.uniform(0.0, 0.05);
      const DistanceResult fast = query.compute(q, req);
      req.use_index = false;
      const DistanceResult naive = query.compute(q, req);
      const std::vector<Obb> boxes = query.linkBoxes(q, req.margin);
      // The boxes are the robot's forward kinematics.
      const std::vector<Iso3> X_WL = forwardKinematics(w.robot, q);
      const auto& cl = w.robot.collisionLinks();
      ASSERT_EQ(fast.link_obstacle.size(), cl.size() * no);
      ASSERT_EQ(fast.per_link.size(), cl.size());
      for (std::size_t s = 0; s < cl.size(); ++s) {
        const Obb ref = w.robot.links()[cl[s]].obb_L->transformed(X_WL[cl[s]]);
        EXPECT_LT((ref.X_FB.translation() - boxes[s].X_FB.translation()).norm(), 1e-9);
        EXPECT_LT((ref.X_FB.linear() - boxes[s].X_FB.linear()).norm(), 1e-9);
        EXPECT_NEAR((ref.half_extents.array() + req.margin - boxes[s].half_extents.array()).abs().maxCoeff(), 0.0, 1e-15);
        double row = std::numeric_limits<double>::infinity();
        for (std::size_t o = 0; o < no; ++o) {
          const std::string where = std::string(name) + " it " + std::to_string(it) + " slot " +
                                    std::to_string(s) + " obstacle " + std::to_string(o);
          const SampleDistance& f = fast.link_obstacle[s * no + o];
          const SampleDistance& g = naive.link_obstacle[s * no + o];
          const PointsSoA& pts = w.scene.obstacles[o].samples.points;
          const RefMin r = referenceMin(boxes[s], pts);
          EXPECT_EQ(f.link, cl[s]);
          EXPECT_EQ(f.obstacle, static_cast<int>(o));
          // Index and plain loop: the same numbers, bit for bit.
          EXPECT_EQ(f.distance, g.distance) << where;
          EXPECT_EQ(f.point, g.point) << where;
          // Against the independent formula: the same value, and a witness that attains it.
          EXPECT_NEAR(f.distance, r.d, 1e-12) << where;
          EXPECT_NEAR(referenceDistance(boxes[s], pts[f.point]), r.d, 1e-12) << where;
          expectSampleWitness(f, boxes[s], pts, where);
          row = std::min(row, r.d);
        }
        EXPECT_NEAR(fast.per_link[s].distance, row, 1e-12);
      }
      ASSERT_EQ(fast.self.size(), w.robot.selfCollisionPairs().size());
      for (std::size_t p = 0; p < fast.self.size(); ++p) {
        const auto [la, lb] = w.robot.selfCollisionPairs()[p];
        EXPECT_EQ(fast.self[p].link, la);
        EXPECT_EQ(fast.self[p].other_link, lb);
        const LinkPairDistance ref =
            boxBoxSignedDistance(boxes[slotOf(w.robot, la)], boxes[slotOf(w.robot, lb)]);
        EXPECT_NEAR(fast.self[p].distance, ref.distance, 1e-12);
      }
      EXPECT_EQ(fast.minObstacle().distance,
                std::min_element(fast.per_link.begin(), fast.per_link.end(),
                                 [](const auto& x, const auto& y) { return x.distance < y.distance; })
                    ->distance);
    }
  }
}

// distance <= 0 exactly where the points checker reports the pair, the deepest contact is the
// distance's witness, and self distances agree with the checker's self-collision verdicts.
TEST(DistanceQuery, AgreesWithThePointsChecker) {
  test::Random rng(test::testSeed());
  int colliding_pairs = 0, free_pairs = 0;
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const DistanceQuery query(w.robot, w.scene);
    const Checker checker(w.robot, w.scene);
    const std::size_t no = w.scene.obstacles.size();
    for (int it = 0; it < 60; ++it) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      Request creq;
      creq.method = Method::kPoints;
      creq.margin = it % 2 ? 0.0 : rng.uniform(0.0, 0.03);
      creq.contacts = ContactMode::kPerPair;
      const Result r = checker.check(q, creq);
      DistanceRequest dreq;
      dreq.margin = creq.margin;
      const DistanceResult d = query.compute(q, dreq);
      const auto& cl = w.robot.collisionLinks();
      for (std::size_t s = 0; s < cl.size(); ++s)
        for (std::size_t o = 0; o < no; ++o) {
          const SampleDistance& sd = d.link_obstacle[s * no + o];
          const auto hit = std::find_if(r.contacts.begin(), r.contacts.end(), [&](const Contact& c) {
            return c.link == cl[s] && c.obstacle == static_cast<int>(o);
          });
          EXPECT_EQ(sd.distance <= 0, hit != r.contacts.end()) << name << " it " << it;
          if (hit == r.contacts.end()) {
            ++free_pairs;
            continue;
          }
          ++colliding_pairs;
          EXPECT_EQ(hit->depth, sd.distance);
          EXPECT_EQ(hit->point, sd.point);
          EXPECT_LT((hit->normal_W - sd.normal_W).norm(), 1e-15);
        }
      const std::vector<Obb> boxes = query.linkBoxes(q, dreq.margin);
      for (const LinkPairDistance& p : d.self) {
        const bool sat = obbsOverlapSat(boxes[slotOf(w.robot, p.link)], boxes[slotOf(w.robot, p.other_link)]);
        if (std::fabs(p.distance) > 1e-9) {
          EXPECT_EQ(p.distance <= 0, sat);
        }
        const bool reported = std::any_of(r.pairs.begin(), r.pairs.end(), [&](const PairHit& h) {
          return h.obstacle < 0 && h.link == p.link && h.other_link == p.other_link;
        });
        if (std::fabs(p.distance) > 1e-9) {
          EXPECT_EQ(p.distance <= 0, reported);
        }
      }
    }
  }
  EXPECT_GT(colliding_pairs, 10);
  EXPECT_GT(free_pairs, 10);
}

// The bound of distance.h: sampled distance minus ρ never exceeds the distance to the exact
// obstacle, here box obstacles of scene 1 (exact surface = a box, distance = boxBoxSignedDistance).
TEST(DistanceQuery, CoveringRadiusBoundsTheTrueDistance) {
  test::Random rng(test::testSeed());
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const DistanceQuery query(w.robot, w.scene);
  const std::size_t no = w.scene.obstacles.size();
  int checked = 0;
  for (std::size_t o = 0; o < no; ++o) {
    const Obstacle& obs = w.scene.obstacles[o];
    if (!obs.samples.covering_radius_is_bound || obs.polyhedron_W.A.rows() != 6) continue;
    // The obstacle as an Obb: fit it around its surface vertices (exact for box clouds).
    const ObbFit fit = fitEnclosingObb(obs.surface_W.vertices, obs.name);
    if (fit.volume_ratio > 1.0 + 1e-6) continue;
    const double rho = obs.samples.covering_radius;
    for (int it = 0; it < 200; ++it) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      const DistanceResult d = query.compute(q);
      const std::vector<Obb> boxes = query.linkBoxes(q);
      for (std::size_t s = 0; s < boxes.size(); ++s) {
        const double truth = boxBoxSignedDistance(boxes[s], fit.obb).distance;
        const double ds = d.link_obstacle[s * no + o].distance;
        if (truth <= 0) continue;  // the bound is for links outside the obstacle
        EXPECT_LE(truth, ds + 1e-9);
        EXPECT_GE(truth, ds - rho - 1e-9);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(DistanceQuery, RejectsBadInput) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const DistanceQuery query(w.robot, w.scene);
  const std::vector<double> q(static_cast<std::size_t>(w.robot.numDof()), 0.0);
  EXPECT_THROW(query.compute(std::vector<double>{0.0}), Error);
  DistanceRequest req;
  req.margin = -1;
  EXPECT_THROW(query.compute(q, req), Error);
  req.margin = std::nan("");
  EXPECT_THROW(query.compute(q, req), Error);
  req = {};
  req.obstacles = false;
  const DistanceResult r = query.compute(q, req);
  EXPECT_TRUE(r.link_obstacle.empty());
  EXPECT_EQ(r.self.size(), w.robot.selfCollisionPairs().size());
  EXPECT_TRUE(std::isinf(r.minObstacle().distance));
}

// ---- manipcd check --distance, through the built tool ----

namespace fs = std::filesystem;

using test::CliRun;
using test::slurp;

CliRun manipcd(const std::string& args) {
  return test::runCli(MANIPCD_CLI, args, test::scratchDir("dist"));
}

std::string withoutLines(const std::string& text, const std::string& marker) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find(marker) == std::string::npos && line.find("timing (") == std::string::npos &&
        line.rfind("wrote ", 0) != 0)  // timing varies; the two runs write different files
      out += line + "\n";
  return out;
}

TEST(CheckDistanceCli, PrintsAndWritesTheLibrarysDistances) {
  for (const char* name : kScenes) {
    const fs::path dir = test::scratchDir("dist");
    const fs::path json = dir / (std::string(name) + ".json");
    const fs::path plain_json = dir / (std::string(name) + "_plain.json");
    // The points method: its verdicts are what the sample distances below decide.
    const CliRun plain = manipcd(std::string("check --method points --scene ") + name + " --json " +
                                 plain_json.string());
    const CliRun with = manipcd(std::string("check --method points --distance --scene ") + name +
                                " --json " + json.string());
    ASSERT_EQ(plain.code, 0) << plain.err;
    ASSERT_EQ(with.code, 0) << with.err;
    EXPECT_EQ(plain.out.find("distance"), std::string::npos) << "unchanged without --distance";
    // Removing the distance lines gives the plain output back (timing aside).
    EXPECT_EQ(withoutLines(with.out, "distance"), withoutLines(plain.out, "distance"));
    const nlohmann::json plain_doc = nlohmann::json::parse(slurp(plain_json));
    EXPECT_FALSE(plain_doc["steps"][0].contains("distance"));

    const nlohmann::json doc = nlohmann::json::parse(slurp(json));
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
    ASSERT_EQ(doc["steps"].size(), t.q.size());
    const DistanceQuery query(w.robot, w.scene);
    int lines = 0;
    for (std::size_t s = 0; s < t.q.size(); ++s) {
      const DistanceResult d = query.compute(t.q[s]);
      const nlohmann::json& jd = doc["steps"][s]["distance"];
      const SampleDistance mo = d.minObstacle();
      const LinkPairDistance ms = d.minSelf();
      EXPECT_DOUBLE_EQ(jd["obstacle"]["distance"].get<double>(), mo.distance) << name << " " << s;
      EXPECT_EQ(jd["obstacle"]["link"].get<std::string>(), w.robot.links()[mo.link].name);
      EXPECT_EQ(jd["obstacle"]["obstacle"].get<std::string>(), w.scene.obstacles[mo.obstacle].name);
      EXPECT_EQ(jd["obstacle"]["sample"].get<std::int64_t>(), mo.point);
      EXPECT_DOUBLE_EQ(jd["self"]["distance"].get<double>(), ms.distance);
      EXPECT_EQ(jd["self"]["other_link"].get<std::string>(), w.robot.links()[ms.other_link].name);
      EXPECT_DOUBLE_EQ(jd["min"].get<double>(), std::min(mo.distance, ms.distance));
      ASSERT_EQ(jd["links"].size(), d.per_link.size());
      for (std::size_t k = 0; k < d.per_link.size(); ++k)
        EXPECT_DOUBLE_EQ(jd["links"][k]["distance"].get<double>(), d.per_link[k].distance);
      // Free steps under the points method have a positive obstacle distance, colliding steps
      // with an obstacle pair a non-positive one.
      const bool env_hit = std::any_of(doc["steps"][s]["pairs"].begin(), doc["steps"][s]["pairs"].end(),
                                       [](const nlohmann::json& p) { return p.contains("obstacle"); });
      EXPECT_EQ(env_hit, mo.distance <= 0) << name << " step " << s;
    }
    std::istringstream in(with.out);
    for (std::string line; std::getline(in, line);) lines += line.find("min distance") != std::string::npos;
    EXPECT_EQ(lines, static_cast<int>(t.q.size()));
    EXPECT_TRUE(doc["summary"].contains("min_distance"));
  }
}

}  // namespace
}  // namespace manipcd
