// `manipcd check`: per-step verdicts for a trajectory or a list of configurations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/distance.h"
#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/gpu_checker.h"
#include "sim/commands.h"
#include "sim/replay.h"
#include "sim/result_json.h"
#include "sim/run.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace manipcd::sim {

namespace {

struct CheckOptions {
  std::string scene;
  std::string trajectory;
  std::string configs;
  std::string method = "exact";
  bool method_given = false;
  std::string backend = "cpu";
  bool backend_given = false;
  double margin = 0.0;
  bool no_self = false;
  bool contacts = false;
  bool all_contacts = false;
  std::string json;
  bool clamp = false;
  int repeat = 1;
  bool quiet = false;
  bool naive = false;
  bool certified = false;
  bool distance = false;
};

std::string pairLabel(const RobotModel& robot, const Scene& scene, const PairHit& p) {
  const std::string link = robot.links()[p.link].name;
  if (p.obstacle >= 0) return link + "~" + scene.obstacles[p.obstacle].name;
  return link + "~" + robot.links()[p.other_link].name + " (self)";
}

// JSON has no infinity: a distance that was not computed (no sample, no pair) is null.
nlohmann::json finiteOrNull(double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(); }

nlohmann::json sampleDistanceJson(const RobotModel& robot, const Scene& scene, const SampleDistance& d) {
  if (d.obstacle < 0) return nullptr;
  return {{"link", robot.links()[d.link].name}, {"obstacle", scene.obstacles[d.obstacle].name},
          {"sample", d.point},      {"distance", d.distance},
          {"point", vec3Json(d.p_W)},    {"point_on_link", vec3Json(d.p_link_W)},
          {"normal", vec3Json(d.normal_W)}};
}

nlohmann::json pairDistanceJson(const RobotModel& robot, const LinkPairDistance& d) {
  if (d.link < 0) return nullptr;
  return {{"link", robot.links()[d.link].name}, {"other_link", robot.links()[d.other_link].name},
          {"distance", d.distance},           {"point", vec3Json(d.p_W)},
          {"point_on_link", vec3Json(d.p_link_W)}, {"normal", vec3Json(d.normal_W)}};
}

// --json names a file in an existing directory: checked before the (possibly long) run.
void checkJsonTarget(const std::string& json) {
  if (json.empty()) return;
  const std::filesystem::path p(json);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    fail(json, "output directory is not a directory");
  if (!std::filesystem::is_directory(dir, ec)) fail(json, "output directory does not exist");
}

// The Checker's request and the backend name ("cpu", "gpu" or "auto") from the options.
struct CheckRequest {
  Request req;
  std::string backend;
};

CheckRequest resolveRequest(const CheckOptions& o) {
  // points-gpu (the paper's method 3) is method points on the GPU backend.
  std::string backend_name = o.backend;
  std::string method_name = o.method;
  if (method_name == "points-gpu") {
    if (backend_name == "cpu" && o.backend_given)
      fail("--method", "points-gpu runs on the GPU: it cannot be combined with --backend cpu");
    method_name = "points";
    backend_name = "gpu";
  }
  parseBackendName(backend_name);
  // Certified mode belongs to the points method: asking for it picks that method unless another
  // was named (which the Checker then refuses with its one-line error).
  if (o.certified && !o.method_given && method_name == "exact") method_name = "points";
  Request req;
  req.method = parseMethod(method_name);
  if (backend_name == "gpu" && req.method != Method::kPoints && req.method != Method::kExact)
    fail("--backend", "only methods exact and points run on the GPU, not " + method_name);
  req.margin = o.margin;
  req.self_collision = !o.no_self;
  req.use_index = !o.naive;
  req.certified = o.certified;
  req.contacts = o.all_contacts ? ContactMode::kAll
                 : (o.contacts || !o.json.empty()) ? ContactMode::kPerPair
                                                   : ContactMode::kNone;
  return {req, backend_name};
}

// The GPU backend: GpuChecker answers with the CPU's Request/Result (contacts and certified
// mode exactly as the CPU, plain verdicts by the float kernel within its 1e-5 m band). Null
// where the CPU answers.
std::unique_ptr<gpu::GpuChecker> makeGpuChecker(const CheckRequest& cr, const Scenario& world) {
  if (cr.backend == "cpu" || (cr.req.method != Method::kPoints && cr.req.method != Method::kExact))
    return nullptr;
  std::string warning;
  const Backend b = resolveBackend(cr.backend == "gpu" ? Backend::kGpu : Backend::kAuto, &warning);
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  if (b != Backend::kGpu) return nullptr;
  return std::make_unique<gpu::GpuChecker>(world.robot, world.scene);
}

// One configuration's answers: the verdict (median time of the repeats) and, with --distance,
// the nearest obstacle sample and self pair.
struct StepAnswer {
  Result r;
  double time_us = 0.0;
  DistanceResult dist;
  SampleDistance obs;
  LinkPairDistance self;
};

// What answers a step: the Checker or its GPU twin, and the distance query with --distance.
struct CheckEngines {
  const Checker& checker;
  const gpu::GpuChecker* on_gpu;
  const DistanceQuery* distances;
  Request req;
  DistanceRequest dreq;
};

StepAnswer answerStep(const CheckEngines& e, std::span<const double> q, int repeat) {
  StepAnswer a;
  std::vector<double> rep_us;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    a.r = e.on_gpu ? e.on_gpu->check(q, e.req) : e.checker.check(q, e.req);
    const auto t1 = std::chrono::steady_clock::now();
    rep_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  a.time_us = percentile(rep_us, 0.5);
  if (e.distances) {
    a.dist = e.distances->compute(q, e.dreq);
    a.obs = a.dist.minObstacle();
    a.self = a.dist.minSelf();
  }
  return a;
}

// The smallest distance over the run, and the pair it belongs to.
struct MinDistance {
  double distance = std::numeric_limits<double>::infinity();
  long step = -1;
  std::string what;

  void update(const RobotModel& robot, const Scene& scene, std::size_t s, const StepAnswer& a) {
    const double m = std::min(a.obs.distance, a.self.distance);
    if (!(m < distance)) return;
    distance = m;
    step = static_cast<long>(s);
    what = a.obs.distance <= a.self.distance
               ? pairLabel(robot, scene, {a.obs.link, a.obs.obstacle, -1})
               : pairLabel(robot, scene, {a.self.link, -1, a.self.other_link});
  }
};

void printDistanceLine(const RobotModel& robot, const Scene& scene, const StepAnswer& a) {
  std::string line = "           min distance";
  char buf[64];
  if (a.obs.obstacle >= 0) {
    std::snprintf(buf, sizeof buf, " %.6f m ", a.obs.distance);
    line += buf + pairLabel(robot, scene, {a.obs.link, a.obs.obstacle, -1}) + " (sample " +
            std::to_string(a.obs.point) + ")";
  } else {
    line += " (no obstacle samples)";
  }
  if (a.self.link >= 0) {
    std::snprintf(buf, sizeof buf, "; self %.6f m ", a.self.distance);
    line += buf + pairLabel(robot, scene, {a.self.link, -1, a.self.other_link});
  }
  std::printf("%s\n", line.c_str());
}

void printStep(const RobotModel& robot, const Scene& scene, const CheckOptions& o, std::size_t s,
               const StepAnswer& a) {
  std::string what;
  for (const PairHit& p : a.r.pairs) what += (what.empty() ? "" : ", ") + pairLabel(robot, scene, p);
  std::printf("step %4zu  %-9s %s\n", s, a.r.colliding ? "COLLIDING" : "free", what.c_str());
  if (o.contacts || o.all_contacts) {
    for (const Contact& c : a.r.contacts)
      std::printf("           contact %s p=(%.4f, %.4f, %.4f) depth=%.5f n=(%.3f, %.3f, %.3f)\n",
                  pairLabel(robot, scene, {c.link, c.obstacle, c.other_link}).c_str(), c.p_W.x(),
                  c.p_W.y(), c.p_W.z(), c.depth, c.normal_W.x(), c.normal_W.y(), c.normal_W.z());
  }
  if (o.distance) printDistanceLine(robot, scene, a);
}

nlohmann::json distanceJson(const RobotModel& robot, const Scene& scene, const StepAnswer& a) {
  nlohmann::json links = nlohmann::json::array();
  for (const SampleDistance& d : a.dist.per_link) {
    nlohmann::json jl = {{"link", robot.links()[d.link].name}, {"distance", finiteOrNull(d.distance)}};
    if (d.obstacle >= 0) {
      jl["obstacle"] = scene.obstacles[d.obstacle].name;
      jl["sample"] = d.point;
    }
    links.push_back(jl);
  }
  return {{"min", finiteOrNull(std::min(a.obs.distance, a.self.distance))},
          {"obstacle", sampleDistanceJson(robot, scene, a.obs)},
          {"self", pairDistanceJson(robot, a.self)},
          {"links", links}};
}

nlohmann::json stepJson(const RobotModel& robot, const Scene& scene, bool with_distance,
                        std::size_t s, const std::vector<double>& q, const StepAnswer& a) {
  nlohmann::json step = {{"step", s},
                         {"q", q},
                         {"colliding", a.r.colliding},
                         {"pairs", pairsJson(robot, scene, a.r.pairs)},
                         {"contacts", contactsJson(robot, scene, a.r.contacts)},
                         {"time_us", a.time_us}};
  if (with_distance) step["distance"] = distanceJson(robot, scene, a);
  return step;
}

// What the run found, over all steps.
struct CheckTotals {
  std::vector<double> times_us;
  std::size_t colliding = 0;
  long first_contact = -1;
  MinDistance min_distance;
  nlohmann::json steps = nlohmann::json::array();
};

struct TimingSummary {
  double total_us = 0.0, mean = 0.0, median = 0.0, p99 = 0.0, worst = 0.0;
};

TimingSummary summarise(const std::vector<double>& times_us) {
  TimingSummary t;
  for (double x : times_us) t.total_us += x;
  t.mean = t.total_us / static_cast<double>(times_us.size());
  t.median = percentile(times_us, 0.5);
  t.p99 = percentile(times_us, 0.99);
  t.worst = percentile(times_us, 1.0);
  return t;
}

void printSummary(const CheckOptions& o, Method method, const CheckTotals& tot,
                  const TimingSummary& t) {
  std::printf("summary: %zu steps, %zu colliding, first contact at step %ld\n",
              tot.times_us.size(), tot.colliding, tot.first_contact);
  std::printf("timing (%s, per configuration, %d repeat%s): mean %.2f us, median %.2f us, "
              "p99 %.2f us, max %.2f us, total %.3f ms\n",
              methodName(method), o.repeat, o.repeat == 1 ? "" : "s, median of repeats", t.mean,
              t.median, t.p99, t.worst, t.total_us / 1000.0);
  if (!o.distance) return;
  const MinDistance& md = tot.min_distance;
  if (md.step >= 0)
    std::printf("distance: minimum %.6f m at step %ld (%s)\n", md.distance, md.step,
                md.what.c_str());
  else
    std::printf("distance: nothing to measure (no obstacle samples, no self pairs)\n");
}

void writeCheckJson(const CheckOptions& o, const Scene& scene, const std::string& traj_file,
                    const Request& req, bool used_gpu, const CheckTotals& tot,
                    const TimingSummary& t) {
  nlohmann::json out = {
      {"scene", scene.name},
      {"scene_file", scene.source.string()},
      {"trajectory", traj_file},
      {"method", methodName(req.method)},
      {"backend", used_gpu ? "gpu" : "cpu"},
      {"margin", req.margin},
      {"self_collision", req.self_collision},
      {"steps", tot.steps},
      {"summary",
       {{"steps", tot.times_us.size()},
        {"colliding_steps", tot.colliding},
        {"first_contact_step", tot.first_contact},
        {"time_us", {{"mean", t.mean}, {"median", t.median}, {"p99", t.p99}, {"max", t.worst}}}}}};
  if (o.distance)
    out["summary"]["min_distance"] = {{"distance", finiteOrNull(tot.min_distance.distance)},
                                      {"step", tot.min_distance.step},
                                      {"pair", tot.min_distance.what}};
  writeFileAtomic(o.json, out.dump(1) + "\n");
  if (!o.quiet) std::printf("wrote %s\n", o.json.c_str());
}

// The file of configurations: --configs, --trajectory, else the scene's own trajectory.
std::string trajectoryFile(const CheckOptions& o, const Scenario& world) {
  std::string traj_file = !o.configs.empty() ? o.configs : o.trajectory;
  if (!traj_file.empty()) return traj_file;
  if (!world.scene.trajectory)
    fail(world.scene.source.string(), "scene names no trajectory; pass --trajectory");
  return world.scene.trajectory->string();
}

void runCheck(const CheckOptions& o) {
  if (!o.trajectory.empty() && !o.configs.empty())
    fail("manipcd check", "give --trajectory or --configs, not both");
  if (o.repeat < 1) fail("--repeat", "must be >= 1");
  checkJsonTarget(o.json);
  const CheckRequest cr = resolveRequest(o);
  const Request& req = cr.req;

  Scenario world = loadScenario(o.scene);
  const std::string traj_file = trajectoryFile(o, world);
  const Trajectory traj = loadTrajectoryCsv(traj_file, world.robot, o.clamp);
  const Checker checker(world.robot, world.scene);
  const RobotModel& robot = checker.robot();
  const Scene& scene = checker.scene();
  const std::unique_ptr<gpu::GpuChecker> on_gpu = makeGpuChecker(cr, world);
  std::unique_ptr<DistanceQuery> distances;
  if (o.distance) distances = std::make_unique<DistanceQuery>(robot, scene);
  CheckEngines engines{checker, on_gpu.get(), distances.get(), req, {}};
  engines.dreq.margin = req.margin;
  engines.dreq.self_collision = req.self_collision;

  // A request the scene cannot serve (a method that needs solids on a point cloud, certified
  // mode without a covering bound) fails here, before any output.
  if (!traj.q.empty()) (void)checker.check(traj.q.front(), req);
  if (!o.quiet)
    std::printf("scene %s (%zu obstacles, %zu points), %zu configurations from %s, method %s%s\n",
                scene.name.c_str(), scene.obstacles.size(), scene.numPoints(), traj.q.size(),
                traj_file.c_str(), methodName(req.method),
                on_gpu && on_gpu->usesGpu() ? (", on the GPU (" + on_gpu->status() + ")").c_str() : "");

  CheckTotals tot;
  tot.times_us.reserve(traj.q.size());
  for (std::size_t s = 0; s < traj.q.size(); ++s) {
    const StepAnswer a = answerStep(engines, traj.q[s], o.repeat);
    tot.times_us.push_back(a.time_us);
    if (a.r.colliding) {
      ++tot.colliding;
      if (tot.first_contact < 0) tot.first_contact = static_cast<long>(s);
    }
    if (distances) tot.min_distance.update(robot, scene, s, a);
    if (!o.quiet) printStep(robot, scene, o, s, a);
    if (!o.json.empty()) tot.steps.push_back(stepJson(robot, scene, o.distance, s, traj.q[s], a));
  }

  const TimingSummary t = summarise(tot.times_us);
  printSummary(o, req.method, tot, t);
  if (!o.json.empty())
    writeCheckJson(o, scene, traj_file, req, on_gpu && on_gpu->usesGpu(), tot, t);
}

}  // namespace

void addCheckCommand(CLI::App& app) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Per-step collision verdicts for a trajectory (default: scene1 and its trajectory)");
  cmd->add_option("--scene", o->scene, "Scene YAML or built-in name (scene1, scene2, scene3)");
  cmd->add_option("--trajectory", o->trajectory, "Trajectory CSV (default: the scene's own)");
  cmd->add_option("--configs", o->configs, "Configurations CSV (same format as a trajectory)");
  cmd->add_option("--method", o->method,
                  "exact (the exact geometry: no miss, no false alarm), lp (method 1), points "
                  "(method 2, IV-B), link-points (IV-A), points-gpu (method 3: points on the GPU, "
                  "as --backend gpu)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->method_given = true; });
  cmd->add_option("--backend", o->backend,
                  "exact and points: cpu, gpu (the CPU with a one-line warning where no GPU is "
                  "usable) or auto (the GPU where usable)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->backend_given = true; });
  cmd->add_option("--margin", o->margin, "Safety margin in metres added around every link")
      ->capture_default_str();
  cmd->add_flag("--no-self", o->no_self, "Skip self-collision over the pair set I");
  cmd->add_flag("--contacts", o->contacts, "Print the deepest contact of each colliding pair");
  cmd->add_flag("--all-contacts", o->all_contacts, "Print every contact");
  cmd->add_option("--json", o->json, "Write per-step verdicts, contacts and timing as JSON");
  cmd->add_flag("--clamp", o->clamp, "Clamp joints outside their limits instead of failing");
  cmd->add_option("--repeat", o->repeat, "Time each configuration this many times (median)")
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "Print only the summary");
  cmd->add_flag("--naive", o->naive, "points: run Algorithm 1 as written, without the point index");
  cmd->add_flag("--certified", o->certified,
                "points: certified mode, no contact of the exact geometry is missed");
  cmd->add_flag("--distance", o->distance,
                "Per step: minimum signed distance of the link boxes to the obstacle samples and "
                "between the link pairs of I (JSON: a distance record per step)");
  cmd->callback([o] { runCheck(*o); });
}

}  // namespace manipcd::sim
