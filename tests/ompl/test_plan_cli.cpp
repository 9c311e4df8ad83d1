// `manipcd plan` as a user runs it: the CSV it writes parses and replays collision-free; bad
// input gives one line and exit code 2 with no file; no plan in time gives exit code 1.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"
#include "plan_fixtures.h"
#include "sim/trajectory.h"
#include "util/cli.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::slurp;

fs::path scratch() { return test::scratchDir("plan_cli"); }
CliRun manipcd(const std::string& args) { return test::runCli(MANIPCD_CLI, args, scratch()); }

std::string list(const std::vector<double>& q, double scale = 1.0) {
  std::string s;
  char buf[40];
  for (double v : q) {
    std::snprintf(buf, sizeof buf, "%s%.17g", s.empty() ? "" : ",", v * scale);
    s += buf;
  }
  return s;
}

const std::string kScene = std::string(MANIPCD_TEST_ASSETS_DIR) + "/scenes/scene2.yaml";

TEST(PlanCli, WritesATrajectoryThatReplaysCollisionFree) {
  const fs::path csv = scratch() / "traj.csv";
  fs::remove(csv);
  const CliRun r = manipcd("plan --scene " + kScene + " --start " + list(test::planStart()) +
                           " --goal " + list(test::planGoal()) + " --seed 7 --time 120 --out " +
                           csv.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("every edge free by the swept check"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("replay: manipcd run --scene " + kScene + " --trajectory " + csv.string()),
            std::string::npos)
      << r.out;

  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  const Checker checker(sc.robot, sc.scene);
  const sim::Trajectory traj = sim::loadTrajectoryCsv(csv, sc.robot, false);
  ASSERT_GE(traj.q.size(), 3u);
  ASSERT_EQ(traj.time.size(), traj.q.size());
  EXPECT_EQ(traj.q.front(), test::planStart());  // 17 digits: read back bit for bit
  EXPECT_EQ(traj.q.back(), test::planGoal());
  for (std::size_t i = 0; i + 1 < traj.q.size(); ++i) {
    EXPECT_FALSE(checkMotion(checker, traj.q[i], traj.q[i + 1]).colliding) << "edge " << i;
    for (int k = 0; k <= 2000; ++k) {
      std::vector<double> q(traj.q[i].size());
      for (std::size_t d = 0; d < q.size(); ++d)
        q[d] = traj.q[i][d] + (traj.q[i + 1][d] - traj.q[i][d]) * (k / 2000.0);
      ASSERT_FALSE(checker.check(q).colliding) << "edge " << i << " sample " << k;
    }
  }

  // The replay the command suggests, interpolated, without frames: no colliding step.
  const fs::path run_dir = scratch() / "run";
  fs::remove_all(run_dir);
  const CliRun run = manipcd("run --scene " + kScene + " --trajectory " + csv.string() +
                             " --rate 25 --no-render --out " + run_dir.string());
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  const nlohmann::json summary = nlohmann::json::parse(slurp(run_dir / "summary.json"));
  EXPECT_GT(summary.at("steps_done").get<int>(), static_cast<int>(traj.q.size()));
  EXPECT_EQ(summary.at("colliding_steps").get<int>(), 0);
}

TEST(PlanCli, DegreesAndMargin) {
  const fs::path csv = scratch() / "traj_deg.csv";
  fs::remove(csv);
  const CliRun r = manipcd("plan --scene " + kScene + " --deg --start " +
                           list(test::planStart(), 180.0 / std::numbers::pi) + " --goal " +
                           list(test::planGoal(), 180.0 / std::numbers::pi) +
                           " --margin 0.003 --seed 3 --time 120 --out " + csv.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const test::LoadedScenario& sc = test::loadBuiltinScenario("scene2");
  const Checker checker(sc.robot, sc.scene);
  const sim::Trajectory traj = sim::loadTrajectoryCsv(csv, sc.robot, false);
  Request req;
  req.margin = 0.003;
  for (std::size_t i = 0; i + 1 < traj.q.size(); ++i)
    EXPECT_FALSE(checkMotion(checker, traj.q[i], traj.q[i + 1], req).colliding) << "edge " << i;
  for (std::size_t d = 0; d < traj.q.front().size(); ++d)
    EXPECT_NEAR(traj.q.front()[d], test::planStart()[d], 1e-12);
}

// Exit code 2, one line on stderr naming `needle`, and no output file.
void expectBadInput(const std::string& args, const std::string& needle,
                    const std::string& scene = kScene) {
  const fs::path csv = scratch() / "bad.csv";
  fs::remove(csv);
  const CliRun r = manipcd("plan --scene " + scene + " --out " + csv.string() + " " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  EXPECT_FALSE(fs::exists(csv)) << args;
}

TEST(PlanCli, BadInput) {
  const std::string goal = " --goal " + list(test::planGoal());
  const std::string start = " --start " + list(test::planStart());
  expectBadInput("--start 0,0,1,0,0" + goal, "--start: 5 values given");
  expectBadInput(start + " --goal 0,0,1,0,0,0,0", "--goal: 7 values given");
  expectBadInput("--start 0,nan,1,0,0,0" + goal, "--start");
  expectBadInput("--start 0,0,1,zero,0,0" + goal, "--start: 'zero' is not a number");
  expectBadInput("--start 0,0,-1,0,0,0" + goal, "--start: joint j3");
  expectBadInput(start + " --goal 0,0,1,0,9,0", "--goal: joint j5");
  // Leaning into the middle shelf.
  expectBadInput(start + " --goal " + list(test::planCollidingGoal()),
                 "--goal: configuration is in collision");
  expectBadInput(start + goal + " --time 0", "--time");
  expectBadInput(start + goal + " --margin -1", "--margin");
  expectBadInput(start + goal + " --seed 0", "--seed");
  expectBadInput(start + goal, "nowhere.yaml", "nowhere.yaml");
  const CliRun r = manipcd("plan --scene " + kScene + start + goal + " --out /nonexistent/dir/x.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/dir/x.csv"), std::string::npos) << r.err;
}

TEST(PlanCli, NoPlanInTimeIsExitCodeOne) {
  const fs::path csv = scratch() / "none.csv";
  fs::remove(csv);
  const CliRun r = manipcd("plan --scene " + kScene + " --start " + list(test::planStart()) +
                           " --goal " + list(test::planGoal()) + " --time 0.0000001 --out " +
                           csv.string());
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("no path found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(csv));
}

}  // namespace
}  // namespace manipcd
