// The manipcd tool as a user runs it: exit codes, one-line errors, no partial outputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "manipcd/collision/checker.h"
#include "manipcd/gpu/gpu_checker.h"
#include "sim/trajectory.h"
#include "util/cli.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::slurp;

fs::path scratch() { return test::scratchDir("cli"); }
CliRun manipcd(const std::string& args) { return test::runCli(MANIPCD_CLI, args, scratch()); }

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// A failure: exit code 2 and exactly one line on stderr that names `needle`.
void expectUserError(const CliRun& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
}

TEST(Cli, HelpAndNoArguments) {
  EXPECT_EQ(manipcd("--help").code, 0);
  EXPECT_EQ(manipcd("check --help").code, 0);
  EXPECT_EQ(manipcd("info --help").code, 0);
  EXPECT_EQ(manipcd("").code, 0);
  EXPECT_EQ(manipcd("frobnicate").code, 2);
}

TEST(Cli, InfoPrintsThePapersPointCounts) {
  const std::pair<const char*, const char*> cases[] = {
      {"scene1", "total points 1204"}, {"scene2", "total points 18060"}, {"3", "total points 5240"}};
  for (const auto& [scene, expect] : cases) {
    const CliRun r = manipcd(std::string("info --scene ") + scene);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(expect), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("6 joints"), std::string::npos) << r.out;
  }
}

TEST(Cli, CheckDefaultRunsSceneOneTrajectory) {
  const CliRun r = manipcd("check");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("summary: 100 steps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step   99"), std::string::npos);
  EXPECT_NE(r.out.find("COLLIDING"), std::string::npos);
  EXPECT_NE(r.out.find("free"), std::string::npos);
  EXPECT_NE(r.out.find("timing (exact"), std::string::npos);
}

TEST(Cli, NaiveAndIndexedPathsPrintTheSameVerdicts) {
  for (const char* scene : {"scene1", "scene2", "scene3"}) {
    const CliRun fast = manipcd(std::string("check --scene ") + scene);
    const CliRun naive = manipcd(std::string("check --naive --scene ") + scene);
    ASSERT_EQ(fast.code, 0) << fast.err;
    ASSERT_EQ(naive.code, 0) << naive.err;
    // Everything but the timing line must be identical.
    auto verdicts = [](const std::string& out) { return out.substr(0, out.find("timing (")); };
    EXPECT_EQ(verdicts(fast.out), verdicts(naive.out)) << scene;
    const CliRun certified = manipcd(std::string("check --quiet --certified --scene ") + scene);
    EXPECT_EQ(certified.code, 0) << certified.err;
  }
}

// Method 3 from the command line: points on the GPU, with the CPU's verdicts and contacts (the
// GPU's contact path is exact), where it ran said once: on the header line, or, with no usable
// GPU, in one warning line while the CPU answers.
TEST(Cli, PointsGpuGivesTheCpuVerdictsAndSaysWhereItRan) {
  const bool gpu = gpu::gpuAvailable();
  for (const char* scene : {"scene1", "scene2", "scene3"}) {
    const CliRun cpu = manipcd(std::string("check --contacts --method points --scene ") + scene);
    const CliRun g = manipcd(std::string("check --contacts --method points-gpu --scene ") + scene);
    ASSERT_EQ(cpu.code, 0) << cpu.err;
    ASSERT_EQ(g.code, 0) << g.err;
    // Everything between the header line and the timing line must be identical.
    auto body = [](const std::string& out) {
      const std::size_t from = out.find('\n') + 1;
      return out.substr(from, out.find("timing (") - from);
    };
    EXPECT_EQ(body(cpu.out), body(g.out)) << scene;
    const std::string header = g.out.substr(0, g.out.find('\n'));
    if (gpu) {
      EXPECT_NE(header.find(", on the GPU ("), std::string::npos) << header;
      EXPECT_EQ(g.err, "") << g.err;
    } else {
      EXPECT_EQ(header.find("GPU"), std::string::npos) << header;
      EXPECT_NE(g.err.find("no usable GPU"), std::string::npos) << g.err;
      EXPECT_EQ(g.err.find('\n'), g.err.size() - 1) << "not one line: " << g.err;
    }
    const CliRun quiet_auto = manipcd(std::string("check --quiet --backend auto --scene ") + scene);
    EXPECT_EQ(quiet_auto.code, 0);
    EXPECT_EQ(quiet_auto.err, "") << "auto falls back silently";
  }
  const fs::path json = scratch() / "points_gpu.json";
  fs::remove(json);
  const CliRun r = manipcd("check --quiet --method points-gpu --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(json))["backend"].get<std::string>(), gpu ? "gpu" : "cpu");
}

TEST(Cli, JsonAgreesWithTheLibrary) {
  for (const char* scene : {"scene1", "scene2", "scene3"}) {
    const fs::path json = scratch() / (std::string(scene) + ".json");
    fs::remove(json);
    const CliRun r = manipcd(std::string("check --quiet --scene ") + scene + " --json " + json.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json doc = nlohmann::json::parse(slurp(json));
    const test::LoadedScenario& w = test::loadBuiltinScenario(scene);
    const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
    ASSERT_EQ(doc["steps"].size(), t.q.size());
    const Checker checker(w.robot, w.scene);
    int colliding = 0;
    for (std::size_t s = 0; s < t.q.size(); ++s) {
      const bool c = checker.check(t.q[s]).colliding;
      EXPECT_EQ(doc["steps"][s]["colliding"].get<bool>(), c) << scene << " step " << s;
      colliding += c;
    }
    EXPECT_EQ(doc["summary"]["colliding_steps"].get<int>(), colliding);
  }
}

TEST(Cli, BadInputsGiveOneLineErrorsAndNoOutputFile) {
  const fs::path json = scratch() / "never.json";
  fs::remove(json);
  expectUserError(manipcd("check --scene /nonexistent/scene.yaml --json " + json.string()),
                  "/nonexistent/scene.yaml");
  expectUserError(manipcd("check --scene nosuchscene"), "nosuchscene");
  const fs::path bad = write("limits.csv", "j1,j2,j3,j4,j5,j6\n0,0,0.2,0,0,0\n0,0,-1,0,0,0\n");
  CliRun r = manipcd("check --trajectory " + bad.string() + " --json " + json.string());
  expectUserError(r, bad.string() + ":3");
  EXPECT_NE(r.err.find("j3"), std::string::npos);
  EXPECT_FALSE(fs::exists(json));
  r = manipcd("check --quiet --clamp --trajectory " + bad.string() + " --json " + json.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(json));
  fs::remove(json);
  const fs::path nan = write("nan.csv", "j1,j2,j3,j4,j5,j6\nnan,0,0.2,0,0,0\n");
  expectUserError(manipcd("check --trajectory " + nan.string()), nan.string() + ":2");
  expectUserError(manipcd("check --json /nonexistent/dir/out.json"), "/nonexistent/dir/out.json");
  expectUserError(manipcd("check --method magic"), "magic");
  expectUserError(manipcd("check --margin -1"), "margin");
  const fs::path yaml = write("broken.yaml", "obstacles: [ {name: a, box: {size: [1, 2]}\n");
  expectUserError(manipcd("info --scene " + yaml.string()), yaml.string());
  // Nothing half-written stays behind.
  for (const auto& e : fs::directory_iterator(scratch()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

}  // namespace
}  // namespace manipcd
