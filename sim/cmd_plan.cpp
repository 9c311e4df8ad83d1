// `manipcd plan`: a collision-free joint-space path with OMPL's RRTConnect, every edge proven
// free by the swept check, written as a trajectory CSV that `manipcd run` replays.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <ompl/util/Console.h>

#include "manipcd/collision/checker.h"
#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"
#include "manipcd/ompl/plan.h"
#include "sim/commands.h"
#include "sim/scenario.h"

namespace manipcd::sim {

namespace {

// Nominal joint speed for the CSV's time column (rad/s or m/s): only `run --rate` uses it.
constexpr double kNominalSpeed = 1.0;

struct PlanCliOptions {
  std::string scene = "scene2";
  std::string start, goal;
  bool deg = false;
  double time = 5.0;
  unsigned seed = 1;
  std::string out = "plan.csv";
  double margin = 0.0;
  double delta = 0.0;
  bool certified = false;
  bool no_simplify = false;
};

// "a,b,c" -> numbers; the count and the values are checked against the robot later.
std::vector<double> parseList(const std::string& text, const char* option, bool deg) {
  std::vector<double> q;
  std::stringstream ss(text);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto a = cell.find_first_not_of(" \t");
    const auto b = cell.find_last_not_of(" \t");
    const std::string v = a == std::string::npos ? "" : cell.substr(a, b - a + 1);
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (v.empty() || used != v.size()) fail(option, "'" + v + "' is not a number");
    q.push_back(deg ? x * std::numbers::pi / 180.0 : x);
  }
  if (!text.empty() && text.back() == ',') fail(option, "trailing comma");
  return q;
}

void checkOutputPath(const std::string& out) {
  const std::filesystem::path p(out);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail(out, "output directory does not exist");
  if (std::filesystem::is_directory(p, ec)) fail(out, "output path is a directory");
}

std::string csvText(const RobotModel& robot, const Scene& scene, const PlanCliOptions& o,
                    const planning::PlanResult& r) {
  std::string text = "# planned by manipcd plan: scene " + scene.name + ", RRTConnect, seed " +
                     std::to_string(o.seed) + ", margin " + std::to_string(o.margin) +
                     " m, swept-check delta " + std::to_string(r.delta) + " m" +
                     (o.certified ? ", certified" : "") +
                     "; time assumes 1 rad/s on the fastest-moving joint\n";
  text += "time";
  for (int j : robot.dofJoints()) text += "," + robot.joints()[j].name;
  text += "\n";
  double t = 0.0;
  char buf[32];
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    if (i > 0) {
      double step = 0.0;
      for (std::size_t k = 0; k < r.path[i].size(); ++k)
        step = std::max(step, std::fabs(r.path[i][k] - r.path[i - 1][k]));
      t += step / kNominalSpeed;
    }
    std::snprintf(buf, sizeof buf, "%.6f", t);
    text += buf;
    // 17 significant digits: the values read back are the waypoints that were checked.
    for (double v : r.path[i]) {
      std::snprintf(buf, sizeof buf, ",%.17g", v);
      text += buf;
    }
    text += "\n";
  }
  return text;
}

void runPlan(const PlanCliOptions& o) {
  if (o.start.empty() || o.goal.empty()) fail("manipcd plan", "--start and --goal are required");
  if (!(o.time > 0.0) || !std::isfinite(o.time)) fail("--time", "must be a positive number of seconds");
  if (o.seed == 0) fail("--seed", "must be > 0");
  if (!(o.margin >= 0.0) || !std::isfinite(o.margin)) fail("--margin", "must be a finite value >= 0");
  if (!(o.delta >= 0.0) || !std::isfinite(o.delta)) fail("--delta", "must be a finite value >= 0");
  const std::vector<double> start = parseList(o.start, "--start", o.deg);
  const std::vector<double> goal = parseList(o.goal, "--goal", o.deg);
  checkOutputPath(o.out);

  Scenario world = loadScenario(o.scene);
  const Checker checker(world.robot, world.scene);
  const RobotModel& robot = checker.robot();
  for (const auto& [q, name] : {std::pair{&start, "--start"}, std::pair{&goal, "--goal"}})
    if (static_cast<int>(q->size()) != robot.numDof())
      fail(name, std::to_string(q->size()) + " values given, robot " + robot.name() + " has " +
                     std::to_string(robot.numDof()) + " joints");

  planning::PlanOptions po;
  po.request.margin = o.margin;
  po.request.certified = o.certified;
  // Certified mode belongs to the points method; the default is exact.
  if (o.certified) po.request.method = Method::kPoints;
  po.swept.delta = o.delta;
  po.time_s = o.time;
  po.seed = o.seed;
  po.simplify = !o.no_simplify;
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  planning::PlanResult r;
  try {
    r = planning::planPath(checker, start, goal, po);
  } catch (const Error& e) {
    // Name the option the user typed rather than the library's "start"/"goal".
    const std::string what = e.what();
    for (const char* name : {"start", "goal"})
      if (what.rfind(std::string(name) + ":", 0) == 0) throw Error("--" + what);
    throw;
  }
  const Scene& scene = checker.scene();
  std::printf("scene %s (%zu obstacles, %zu points), robot %s, margin %g m%s\n",
              scene.name.c_str(), scene.obstacles.size(), scene.numPoints(),
              robot.name().c_str(), o.margin, o.certified ? ", certified" : "");
  if (!r.solved) {
    std::fprintf(stderr,
                 "manipcd plan: no path found in %.1f s (%llu states, %llu motions checked); "
                 "try a longer --time, another --seed or a smaller --margin\n",
                 o.time, static_cast<unsigned long long>(r.states_checked),
                 static_cast<unsigned long long>(r.motions_checked));
    throw ExitStatus{1};
  }
  std::size_t configs = 0;
  double length = 0.0;
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    configs += r.edges[i].configurations_checked;
    double d2 = 0.0;
    for (std::size_t k = 0; k < r.path[i].size(); ++k)
      d2 += (r.path[i + 1][k] - r.path[i][k]) * (r.path[i + 1][k] - r.path[i][k]);
    length += std::sqrt(d2);
  }
  std::printf("planned in %.3f s (+ %.3f s simplification): %zu waypoints, joint-space length "
              "%.3f rad; %llu states and %llu motions checked\n",
              r.plan_time_s, r.simplify_time_s, r.path.size(), length,
              static_cast<unsigned long long>(r.states_checked),
              static_cast<unsigned long long>(r.motions_checked));
  std::printf("every edge free by the swept check: %zu edges, %zu configurations at margin "
              "%g + delta %.4g m\n",
              r.edges.size(), configs, o.margin, r.delta);
  writeFileAtomic(o.out, csvText(robot, scene, o, r));
  std::printf("wrote %s\nreplay: manipcd run --scene %s --trajectory %s --rate 25\n",
              o.out.c_str(), o.scene.c_str(), o.out.c_str());
}

}  // namespace

void addPlanCommand(CLI::App& app) {
  auto o = std::make_shared<PlanCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan a collision-free joint-space path (OMPL RRTConnect + swept check)");
  cmd->add_option("--scene", o->scene, "Scene YAML or built-in name (scene1, scene2, scene3)")
      ->capture_default_str();
  cmd->add_option("--start", o->start, "Start configuration: comma-separated joint values")
      ->required();
  cmd->add_option("--goal", o->goal, "Goal configuration: comma-separated joint values")
      ->required();
  cmd->add_flag("--deg", o->deg, "--start and --goal are in degrees (default radians)");
  cmd->add_option("--time", o->time, "Planning time limit in seconds")->capture_default_str();
  cmd->add_option("--seed", o->seed, "OMPL random seed (> 0)")->capture_default_str();
  cmd->add_option("--out", o->out, "Trajectory CSV to write")->capture_default_str();
  cmd->add_option("--margin", o->margin, "Clearance in metres kept along the whole path")
      ->capture_default_str();
  cmd->add_option("--delta", o->delta,
                  "Swept-check delta in metres (0: min(covering radius, 1 cm))")
      ->capture_default_str();
  cmd->add_flag("--certified", o->certified,
                "Free against the exact geometry, not only the sample points");
  cmd->add_flag("--no-simplify", o->no_simplify, "Keep RRTConnect's path as found");
  cmd->callback([o] { runPlan(*o); });
}

}  // namespace manipcd::sim
