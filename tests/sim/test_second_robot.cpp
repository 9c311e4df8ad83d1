// A second robot end to end (issue 8, "any URDF"): arm7, a 7-joint arm whose collision geometry is
// package:// meshes, in the shelf scene, through the built tool (info, check, validate, run, plan)
// as a user runs it. Nothing here knows the RV-2F-Q: joint counts, link names and pair sets come
// from the arm7 files themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"
#include "render/osmesa_renderer.h"
#include "sim/trajectory.h"
#include "util/cli.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kAssets = MANIPCD_TEST_ASSETS_DIR;
const fs::path kScene = kAssets / "scenes" / "arm7_shelf.yaml";
const fs::path kUrdf = kAssets / "robots" / "arm7" / "arm7.urdf";
const fs::path kSrdf = kAssets / "robots" / "arm7" / "arm7.srdf";

using test::CliRun;
using test::slurp;

fs::path freshDir(const std::string& tag) { return test::freshDir("arm7_" + tag); }
CliRun manipcd(const std::string& args, const fs::path& dir) {
  return test::runCli(MANIPCD_CLI, args, dir);
}

std::vector<bool> checkVerdicts(const std::string& extra, const fs::path& dir,
                                const std::string& tag) {
  const fs::path json_file = dir / (tag + ".json");
  const CliRun r =
      manipcd("check --quiet --scene " + kScene.string() + " " + extra + " --json " +
                  json_file.string(),
              dir);
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<bool> v;
  if (r.code != 0) return v;
  const json doc = json::parse(slurp(json_file));
  for (const json& step : doc["steps"]) v.push_back(step["colliding"].get<bool>());
  EXPECT_EQ(doc["summary"]["colliding_steps"].get<std::size_t>(),
            static_cast<std::size_t>(std::count(v.begin(), v.end(), true)));
  return v;
}

// The library's view of arm7, loaded once: what the tool's output is compared with.
struct Arm7 {
  RobotModel robot = RobotModel::loadUrdf(kUrdf, kSrdf);
  Scene scene = loadScene(kScene);
};
const Arm7& arm7() {
  static const Arm7 a;
  return a;
}

// package:// meshes resolved, one OBB fitted per link that has geometry, and each OBB encloses
// every vertex of its link's mesh (the fit's defining property, checked from the mesh file).
TEST(SecondRobot, LoadsPackageMeshesAndFitsEnclosingObbs) {
  const RobotModel& robot = arm7().robot;
  EXPECT_EQ(robot.name(), "arm7");
  EXPECT_EQ(robot.numDof(), 7);
  ASSERT_EQ(robot.collisionLinks().size(), 8u);  // base_link, link1..link7; tool0 has none
  for (int l : robot.collisionLinks()) {
    const Link& link = robot.links()[l];
    SCOPED_TRACE(link.name);
    ASSERT_EQ(link.visuals.size(), 1u);
    EXPECT_EQ(link.visuals[0].file.filename(), link.name + ".stl");
    EXPECT_EQ(link.visuals[0].file.parent_path().filename(), "meshes");
    EXPECT_GT(link.obb_fit_volume_ratio, 1.0 - 1e-9);  // fitted, not given as a box
    const PolygonMesh mesh = loadMeshFile(link.visuals[0].file, link.visuals[0].scale);
    ASSERT_GT(mesh.vertices.size(), 8u);
    const Obb& obb = *link.obb_L;
    for (const Vec3& p_L : mesh.vertices) {
      const Vec3 u = obb.X_FB.inverse() * p_L;
      EXPECT_TRUE((u.cwiseAbs() - obb.half_extents).maxCoeff() <= 1e-9) << p_L.transpose();
    }
  }
  // Set I: every pair of collision links except the 7 adjacent ones the SRDF disables.
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& [a, b] : robot.selfCollisionPairs())
    pairs.insert(std::minmax(robot.links()[a].name, robot.links()[b].name));
  EXPECT_EQ(pairs.size(), 8u * 7u / 2u - 7u);
  for (int j : robot.dofJoints()) {
    const Joint& joint = robot.joints()[j];
    EXPECT_EQ(pairs.count(std::minmax(robot.links()[joint.parent_link].name,
                                      robot.links()[joint.child_link].name)),
              0u)
        << joint.name;
  }
}

TEST(SecondRobot, InfoDescribesArm7AndTheShelf) {
  const fs::path dir = freshDir("info");
  const CliRun r = manipcd("info --scene " + kScene.string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("robot arm7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("7 joints"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("joint j7"), std::string::npos) << r.out;
  std::size_t fitted = 0;
  for (std::size_t at = r.out.find("fitted to mesh"); at != std::string::npos;
       at = r.out.find("fitted to mesh", at + 1))
    ++fitted;
  EXPECT_EQ(fitted, 8u) << r.out;
  EXPECT_NE(r.out.find("pair set I (21 pairs)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scene arm7_shelf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("total points " + std::to_string(arm7().scene.numPoints())),
            std::string::npos)
      << r.out;
  fs::remove_all(dir);
}

// The default trajectory has free and colliding steps; method 2 (points) gives the same verdicts
// as method 1 (LP), which is exact for box obstacles, and as the library's Checker.
TEST(SecondRobot, CheckVerdictsEqualTheExactLpMethod) {
  const fs::path dir = freshDir("check");
  const std::vector<bool> points = checkVerdicts("", dir, "points");
  const std::vector<bool> lp = checkVerdicts("--method lp", dir, "lp");
  ASSERT_EQ(points.size(), 100u);
  ASSERT_EQ(lp.size(), points.size());
  const auto colliding = std::count(lp.begin(), lp.end(), true);
  EXPECT_GT(colliding, 10);
  EXPECT_LT(colliding, 90);
  for (std::size_t s = 0; s < lp.size(); ++s) EXPECT_EQ(points[s], lp[s]) << "step " << s;

  const sim::Trajectory t = sim::loadTrajectoryCsv(*arm7().scene.trajectory, arm7().robot, false);
  ASSERT_EQ(t.q.size(), lp.size());
  const Checker checker(arm7().robot, arm7().scene);
  for (std::size_t s = 0; s < t.q.size(); ++s)
    EXPECT_EQ(checker.check(t.q[s]).colliding, lp[s]) << "step " << s;
  fs::remove_all(dir);
}

// Methods against Bullet's GJK on random arm7 configurations; certified mode misses nothing.
TEST(SecondRobot, ValidateAgreesWithGjk) {
  const fs::path dir = freshDir("validate");
  const CliRun r = manipcd("validate --quiet --scene " + kScene.string() +
                               " --configs 300 --seed 7 --out " + (dir / "val").string(),
                           dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json doc = json::parse(slurp(dir / "val" / "validation-arm7_shelf.json"));
  EXPECT_EQ(doc["configs"].get<int>(), 300);
  EXPECT_EQ(doc["links"].get<int>(), 8);
  EXPECT_EQ(doc["obstacles"].get<int>(), 6);
  EXPECT_EQ(doc["reference_failures"].get<int>(), 0);
  bool saw_lp = false;
  for (const json& m : doc["obstacle_pairs"]) {
    const json& p = m["pairs"];
    SCOPED_TRACE(m["method"].get<std::string>());
    EXPECT_EQ(p["tp"].get<long>() + p["fp"].get<long>() + p["fn"].get<long>() +
                  p["tn"].get<long>() + p["in_band"].get<long>(),
              300L * 8 * 6);
    if (m["method"] == "certified") {
      EXPECT_EQ(p["fn"].get<long>(), 0);
    }
    if (m["method"] == "lp") {
      // Exact for boxes: disagreements with GJK only inside the numerical band (not in fp/fn).
      saw_lp = true;
      EXPECT_EQ(p["fn"].get<long>(), 0);
      EXPECT_EQ(p["fp"].get<long>(), 0);
      EXPECT_GT(p["tp"].get<long>(), 0);
    }
  }
  EXPECT_TRUE(saw_lp) << doc["obstacle_pairs"].dump();
  fs::remove_all(dir);
}

// Replay without frames (and with a few frames where OSMesa is there): the run's verdicts are
// check's, and the summary says the run is complete.
TEST(SecondRobot, RunReplaysTheTrajectory) {
  const fs::path dir = freshDir("run");
  const std::vector<bool> verdicts = checkVerdicts("", dir, "check");
  ASSERT_EQ(verdicts.size(), 100u);
  std::string why;
  const bool render = render::offscreenRenderingAvailable(&why);
  const std::string mode = render ? "--every 50 --size 160x120" : "--no-render";
  const CliRun r = manipcd("run --quiet --scene " + kScene.string() + " " + mode + " --out " +
                               (dir / "out").string(),
                           dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json summary = json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_TRUE(summary["complete"].get<bool>());
  ASSERT_EQ(summary["verdicts"].size(), verdicts.size());
  for (std::size_t s = 0; s < verdicts.size(); ++s)
    EXPECT_EQ(summary["verdicts"][s].get<bool>(), verdicts[s]) << "step " << s;
  EXPECT_EQ(summary["colliding_steps"].get<long>(),
            std::count(verdicts.begin(), verdicts.end(), true));
  if (render) {
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / "frames" / "frame_0000.png"));
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / "contact_sheet.png"));
  } else {
    std::printf("[ note     ] frames not rendered: %s\n", why.c_str());
  }
  fs::remove_all(dir);
}

// `manipcd plan` on arm7: from the hand in the shelf's middle compartment to the top one. The
// straight joint-space line between them goes through the board (checked here first, so the
// test cannot pass by planning a trivial path); the plan must go around it. Its edges are then
// re-checked by the exact LP method, densely, independently of the planner's swept check.
TEST(SecondRobot, PlanGoesAroundTheBoard) {
  const fs::path dir = freshDir("plan");
  const RobotModel& robot = arm7().robot;
  const Checker checker(robot, arm7().scene);
  Request lp;
  lp.method = Method::kLp;
  const double kDeg = std::numbers::pi / 180.0;
  const std::vector<double> start_deg = {0, 22.9824, 0, 77.3644, 0, -10.3468, 90};
  const std::vector<double> goal_deg = {0, 22.6120, 0, 33.7048, 0, 33.6832, 90};
  std::vector<double> start(7), goal(7);
  for (int j = 0; j < 7; ++j) start[j] = start_deg[j] * kDeg, goal[j] = goal_deg[j] * kDeg;
  const auto lerp = [](const std::vector<double>& a, const std::vector<double>& b, double w) {
    std::vector<double> q(a.size());
    for (std::size_t j = 0; j < a.size(); ++j) q[j] = a[j] + w * (b[j] - a[j]);
    return q;
  };
  const auto maxDiff = [](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, std::abs(a[j] - b[j]));
    return d;
  };
  ASSERT_FALSE(checker.check(start, lp).colliding);
  ASSERT_FALSE(checker.check(goal, lp).colliding);
  int direct_hits = 0;
  for (int k = 0; k <= 100; ++k) direct_hits += checker.check(lerp(start, goal, k / 100.0), lp).colliding;
  ASSERT_GT(direct_hits, 0) << "the straight line is free: the test would prove nothing";

  auto list = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
    return s;
  };
  // --time is a ceiling (the seeded search stops at its first path): sanitizer builds on a
  // loaded 2-core CI machine ran out of the default 5 s.
  const fs::path csv = dir / "plan.csv";
  const CliRun r = manipcd("plan --scene " + kScene.string() + " --deg --start " +
                               list(start_deg) + " --goal " + list(goal_deg) + " --seed 3 --time 120 --out " +
                               csv.string(),
                           dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const sim::Trajectory t = sim::loadTrajectoryCsv(csv, robot, false);
  ASSERT_GE(t.q.size(), 3u);  // at least one waypoint besides the two ends
  ASSERT_EQ(t.q.front().size(), 7u);
  EXPECT_LT(maxDiff(t.q.front(), start), 1e-6);
  EXPECT_LT(maxDiff(t.q.back(), goal), 1e-6);
  for (std::size_t e = 0; e + 1 < t.q.size(); ++e) {
    for (int k = 0; k <= 200; ++k) {
      ASSERT_FALSE(checker.check(lerp(t.q[e], t.q[e + 1], k / 200.0), lp).colliding) << "edge " << e << " at " << k << "/200";
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace manipcd
