// Certified mode, the validation run, its CLI and the plot it draws.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <tuple>

#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "sim/bench_baselines.h"
#include "sim/referee.h"
#include "sim/validation.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using PairSet = std::set<std::tuple<int, int, int>>;

PairSet obstaclePairs(const Result& r) {
  PairSet s;
  for (const PairHit& p : r.pairs)
    if (p.obstacle >= 0) s.insert({p.link, p.obstacle, -1});
  return s;
}

// A box obstacle in W, sampled by subdivision.
Obstacle boxObstacle(const std::string& name, const Vec3& centre_W, const Vec3& half, int n) {
  Obb box;
  box.X_FB.translation() = centre_W;
  box.half_extents = half;
  Obstacle o;
  o.name = name;
  o.polyhedron_W = Polyhedron::fromObb(box);
  o.surface_W.vertices.resize(8);
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k)
      o.surface_W.vertices[i][k] = centre_W[k] + (((i >> k) & 1) ? half[k] : -half[k]);
  o.polyhedron_W.vertices = o.surface_W.vertices;
  o.surface_W.faces = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3}, {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  SamplingOptions so;
  so.subdivisions = n;
  o.samples = sampleSurface(o.surface_W, so, name);
  o.aabb_min_W = centre_W - half;
  o.aabb_max_W = centre_W + half;
  return o;
}

class CertifiedOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(CertifiedOnScene, NoFalseNegativeAgainstMethod1AndContainsPlainPoints) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  Request lp, pts, cert;
  lp.method = Method::kLp;
  cert.certified = true;
  cert.method = Method::kPoints;
  for (Request* r : {&lp, &pts, &cert}) {
    r->contacts = ContactMode::kPerPair;
    r->self_collision = false;
  }
  int exact_hits = 0;
  for (int n = 0; n < 250; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    const PairSet exact = obstaclePairs(checker.check(q, lp));
    const PairSet sampled = obstaclePairs(checker.check(q, pts));
    const Result c = checker.check(q, cert);
    const PairSet certified = obstaclePairs(c);
    for (const auto& p : exact) EXPECT_TRUE(certified.count(p)) << "missed, configuration " << n;
    for (const auto& p : sampled) EXPECT_TRUE(certified.count(p)) << "configuration " << n;
    // The verdict-only path agrees with the per-pair one.
    Request quick = cert;
    quick.contacts = ContactMode::kNone;
    EXPECT_EQ(checker.check(q, quick).colliding, !certified.empty());
    EXPECT_EQ(c.contacts.size(), certified.size());
    exact_hits += static_cast<int>(exact.size());
  }
  EXPECT_GT(exact_hits, 5);
}

INSTANTIATE_TEST_SUITE_P(Scenes, CertifiedOnScene, ::testing::Values("scene1", "scene2", "scene3"));

TEST(Certified, CatchesALinkWhollyInsideAnObstacle) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  Scene scene = w.scene;
  // A 3 m box around the whole arm: no sample is near any link, every link centre is inside.
  scene.obstacles = {boxObstacle("room", Vec3(0, 0, 0.5), Vec3(1.5, 1.5, 1.5), 4)};
  const Checker checker(w.robot, scene);
  const std::vector<double> q(static_cast<std::size_t>(w.robot.numDof()), 0.0);
  Request pts, cert;
  pts.contacts = cert.contacts = ContactMode::kPerPair;
  pts.self_collision = cert.self_collision = false;
  cert.certified = true;
  pts.method = cert.method = Method::kPoints;
  EXPECT_FALSE(checker.check(q, pts).colliding) << "plain points miss a link inside the solid";
  Request exact = pts;
  exact.method = Method::kExact;
  EXPECT_TRUE(checker.check(q, exact).colliding) << "the exact method sees a link inside the solid";
  const Result r = checker.check(q, cert);
  EXPECT_EQ(r.pairs.size(), w.robot.collisionLinks().size());
  for (const Contact& c : r.contacts) {
    EXPECT_LT(c.depth, 0.0);
    EXPECT_EQ(c.normal_W, Vec3::Zero());
  }
}

TEST(Certified, RefusesWithoutACoveringBoundOrWithAnotherMethod) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  Scene scene = w.scene;
  scene.obstacles[0].samples.covering_radius_is_bound = false;
  const Checker checker(w.robot, scene);
  const std::vector<double> q(static_cast<std::size_t>(w.robot.numDof()), 0.0);
  Request cert;
  cert.certified = true;
  cert.method = Method::kPoints;
  EXPECT_THROW(checker.check(q, cert), Error);
  const Checker fine(w.robot, w.scene);
  EXPECT_NO_THROW(fine.check(q, cert));
  cert.method = Method::kLp;
  EXPECT_THROW(fine.check(q, cert), Error);
}

TEST(Validation, ReferenceAgreesWithMethod1AndCertifiedMissesNothing) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  sim::ValidationOptions o;
  o.configs = 400;
  o.seed = test::testSeed();
  o.density_subdivisions = {10, 20};
  const sim::ValidationReport r = sim::runValidation(w.robot, w.scene, o);
  EXPECT_EQ(r.reference_failures, 0u);
  // Conflicts are GJK's rare failures (5 in 2.3 M pairs at 100k configurations), not routine.
  EXPECT_LE(r.reference_conflicts, r.gjk_calls / 1000);
  const std::uint64_t pairs = r.configs * r.links * r.obstacles;
  for (const sim::MethodStats& m : r.obstacle) {
    EXPECT_EQ(m.pairs.total(), pairs) << m.name;
    EXPECT_EQ(m.configs.total(), r.configs) << m.name;
  }
  const sim::MethodStats& lp = r.obstacleMethod("lp");
  EXPECT_EQ(lp.pairs.fp + lp.pairs.fn, 0u) << "method 1 outside the band";
  EXPECT_LT(lp.max_disagreement_distance, o.band);
  EXPECT_EQ(r.obstacleMethod("certified").pairs.fn, 0u);
  EXPECT_EQ(r.obstacleMethod("points").pairs.fp, 0u) << "a sample inside a link is a contact";
  EXPECT_GT(lp.pairs.tp, 0u);
  for (const sim::MethodStats& m : r.self) EXPECT_EQ(m.pairs.fp + m.pairs.fn, 0u) << m.name;
  ASSERT_EQ(r.density.size(), 2u);
  // n = 10 is the scene's own sampling: the same numbers as the main run.
  EXPECT_EQ(r.density[0].points_method.pairs.fn, r.obstacleMethod("points").pairs.fn);
  EXPECT_EQ(r.density[0].certified.pairs.fp, r.obstacleMethod("certified").pairs.fp);
  EXPECT_EQ(r.density[1].certified.pairs.fn, 0u);
  EXPECT_LE(r.density[1].certified.pairs.fp, r.density[0].certified.pairs.fp)
      << "denser samples, smaller rho, fewer false positives";

  // Results do not depend on the thread count.
  o.threads = 3;
  o.density_subdivisions.clear();
  const sim::ValidationReport r3 = sim::runValidation(w.robot, w.scene, o);
  for (std::size_t m = 0; m < r.obstacle.size(); ++m) {
    EXPECT_EQ(r3.obstacle[m].pairs.tp, r.obstacle[m].pairs.tp);
    EXPECT_EQ(r3.obstacle[m].pairs.fp, r.obstacle[m].pairs.fp);
    EXPECT_EQ(r3.obstacle[m].pairs.fn, r.obstacle[m].pairs.fn);
    EXPECT_EQ(r3.obstacle[m].max_fn_depth, r.obstacle[m].max_fn_depth);
  }
}

// The mesh scene (a closed U, an open U, a plate): exact against FCL's BVH with the referee
// settling disagreements, and the same run with the referee alone (a build without FCL).
TEST(Validation, MeshObstaclesAgainstFclAndTheReferee) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("meshes");
  ASSERT_FALSE(w.scene.obstacles[0].convex);
  sim::ValidationOptions o;
  o.configs = 600;
  o.seed = test::testSeed();
  const sim::ValidationReport r = sim::runValidation(w.robot, w.scene, o);
  const sim::MethodStats& exact = r.obstacleMethod("exact");
  EXPECT_EQ(exact.pairs.fn + exact.pairs.fp, 0u);
  EXPECT_GT(exact.pairs.tp, 50u) << "too few colliding pairs to test anything";
  EXPECT_EQ(r.obstacleMethod("certified").pairs.fn, 0u);
  EXPECT_EQ(r.mesh.inconsistent, 0u);
  // FCL sees surfaces only: containment is the one kind of disagreement it may have with exact.
  EXPECT_EQ(r.mesh.settled, r.mesh.containment);
  EXPECT_EQ(r.mesh.fcl_overruled, r.mesh.settled);
  if (sim::fclBuilt()) {
    EXPECT_EQ(r.mesh_reference, "fcl-bvh+referee");
    EXPECT_GT(r.mesh.fcl_calls, 100u);
  }
  o.use_fcl = false;
  const sim::ValidationReport ref = sim::runValidation(w.robot, w.scene, o);
  EXPECT_EQ(ref.mesh_reference, "referee");
  EXPECT_EQ(ref.mesh.referee_calls, r.mesh.fcl_calls + r.mesh.referee_calls);
  for (std::size_t m = 0; m < r.obstacle.size(); ++m) {
    EXPECT_EQ(ref.obstacle[m].pairs.tp, r.obstacle[m].pairs.tp) << r.obstacle[m].name;
    EXPECT_EQ(ref.obstacle[m].pairs.fp, r.obstacle[m].pairs.fp) << r.obstacle[m].name;
    EXPECT_EQ(ref.obstacle[m].pairs.fn, r.obstacle[m].pairs.fn) << r.obstacle[m].name;
    EXPECT_EQ(ref.obstacle[m].max_fn_depth, r.obstacle[m].max_fn_depth) << r.obstacle[m].name;
  }
}

// A closed axis-aligned cube [lo, hi] as a quad mesh, faces counter-clockwise from outside.
PolygonMesh cubeMesh(const Vec3& lo, const Vec3& hi) {
  PolygonMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                            (i & 4) ? hi.z() : lo.z());
  m.faces = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3}, {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  return m;
}

TEST(Referee, ClosednessContainmentAndGrowthDistanceOnACube) {
  test::Random rng(test::testSeed());
  const PolygonMesh cube = cubeMesh(Vec3(1, -1, -1), Vec3(3, 1, 1));
  EXPECT_TRUE(sim::meshIsClosed(cube));
  PolygonMesh open = cube;
  open.faces.pop_back();
  EXPECT_FALSE(sim::meshIsClosed(open));
  PolygonMesh flipped = cube;
  std::reverse(flipped.faces[0].begin(), flipped.faces[0].end());
  EXPECT_FALSE(sim::meshIsClosed(flipped));
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = rng.vec3(0.5, 3.5);
    const bool inside = p.x() > 1 && p.x() < 3 && std::fabs(p.y()) < 1 && std::fabs(p.z()) < 1;
    EXPECT_EQ(sim::insideClosedMesh(cube, p), inside) << p.transpose();
  }
  // A unit box at x in [-1, 1] (half extents 1): its box-growth distance to the cube [1, 3] is
  // the gap along x, whatever the sign.
  Obb box;
  box.half_extents = Vec3(1, 0.5, 0.5);
  for (int i = 0; i < 200; ++i) {
    const double gap = rng.uniform(-0.4, 0.4);
    box.X_FB.translation() = Vec3(-gap, rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    const double d = sim::boxGrowthDistance(box, cube, true, 0.5);
    EXPECT_NEAR(d, gap, 1e-12) << i;
    EXPECT_EQ(sim::boxMeetsSurface(box, cube, true), gap <= 0) << gap;
  }
  // Wholly inside: only containment sees it, and only for a closed mesh.
  Obb small;
  small.half_extents = Vec3(0.1, 0.1, 0.1);
  small.X_FB.translation() = Vec3(2, 0, 0);
  bool contained = false;
  EXPECT_TRUE(sim::boxMeetsSurface(small, cube, true, &contained));
  EXPECT_TRUE(contained);
  EXPECT_FALSE(sim::boxMeetsSurface(small, cube, false));
  EXPECT_NEAR(sim::boxGrowthDistance(small, cube, false, 2.0), 0.9, 1e-12);
}

std::string run(const std::string& args, int* status) {
  const std::string cmd = std::string(MANIPCD_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int rc = p ? pclose(p) : -1;
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return out;
}

TEST(Validation, CliWritesJsonCsvAndPngAndRejectsBadInput) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("manipcd-validate-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  int status = -1;
  const std::string out = run("validate --scene 1 --configs 300 --density 10,14 --out " +
                                  dir.string(),
                              &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("certified"), std::string::npos);
  for (const char* f : {"validation-scene1.json", "confusion-scene1.csv", "density-scene1.csv",
                        "density-scene1.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream png(dir / "density-scene1.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::filesystem::remove_all(dir);

  run("validate --scene 1 --configs 0", &status);
  EXPECT_EQ(status, 2);
  run("validate --scene nosuchscene", &status);
  EXPECT_EQ(status, 2);
  run("validate --scene 1 --configs 10 --density 0", &status);
  EXPECT_EQ(status, 2);
}

}  // namespace
}  // namespace manipcd
