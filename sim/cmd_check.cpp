// `manipcd check`: per-step verdicts for a trajectory or a list of configurations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/distance.h"
#include "manipcd/core/error.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/gpu_checker.h"
#include "sim/commands.h"
#include "sim/output_file.h"
#include "sim/replay.h"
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

nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// JSON has no infinity: a distance that was not computed (no sample, no pair) is null.
nlohmann::json finiteOrNull(double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(); }

nlohmann::json sampleDistanceJson(const RobotModel& robot, const Scene& scene, const SampleDistance& d) {
  if (d.obstacle < 0) return nullptr;
  return {{"link", robot.links()[d.link].name}, {"obstacle", scene.obstacles[d.obstacle].name},
          {"sample", d.point},      {"distance", d.distance},
          {"point", vec(d.p_W)},    {"point_on_link", vec(d.p_link_W)},
          {"normal", vec(d.normal_W)}};
}

nlohmann::json pairDistanceJson(const RobotModel& robot, const LinkPairDistance& d) {
  if (d.link < 0) return nullptr;
  return {{"link", robot.links()[d.link].name}, {"other_link", robot.links()[d.other_link].name},
          {"distance", d.distance},           {"point", vec(d.p_W)},
          {"point_on_link", vec(d.p_link_W)}, {"normal", vec(d.normal_W)}};
}


void runCheck(const CheckOptions& o) {
  if (!o.trajectory.empty() && !o.configs.empty())
    fail("manipcd check", "give --trajectory or --configs, not both");
  if (o.repeat < 1) fail("--repeat", "must be >= 1");
  if (!o.json.empty()) {
    const std::filesystem::path p(o.json);
    const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
      fail(o.json, "output directory is not a directory");
    if (!std::filesystem::is_directory(dir, ec)) fail(o.json, "output directory does not exist");
  }
  // points-gpu (the paper's method 3) is method points on the GPU backend.
  std::string backend_name = o.backend;
  std::string method_name = o.method;
  if (method_name == "points-gpu") {
    if (backend_name == "cpu" && o.backend_given)
      fail("--method", "points-gpu runs on the GPU: it cannot be combined with --backend cpu");
    method_name = "points";
    backend_name = "gpu";
  }
  if (backend_name != "cpu" && backend_name != "gpu" && backend_name != "auto")
    fail("--backend", "'" + backend_name + "' is not cpu, gpu or auto");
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

  Scenario world = loadScenario(o.scene);
  std::string traj_file = !o.configs.empty() ? o.configs : o.trajectory;
  if (traj_file.empty()) {
    if (!world.scene.trajectory)
      fail(world.scene.source.string(), "scene names no trajectory; pass --trajectory");
    traj_file = world.scene.trajectory->string();
  }
  const Trajectory traj = loadTrajectoryCsv(traj_file, world.robot, o.clamp);
  const Checker checker(world.robot, world.scene);
  const RobotModel& robot = checker.robot();
  const Scene& scene = checker.scene();
  // The GPU backend: GpuChecker answers with the CPU's Request/Result (contacts and certified
  // mode exactly as the CPU, plain verdicts by the float kernel within its 1e-5 m band).
  std::unique_ptr<gpu::GpuChecker> on_gpu;
  if (backend_name != "cpu" && (req.method == Method::kPoints || req.method == Method::kExact)) {
    std::string warning;
    const Backend b = resolveBackend(backend_name == "gpu" ? Backend::kGpu : Backend::kAuto, &warning);
    if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
    if (b == Backend::kGpu) on_gpu = std::make_unique<gpu::GpuChecker>(world.robot, world.scene);
  }
  std::unique_ptr<DistanceQuery> distances;
  DistanceRequest dreq;
  dreq.margin = req.margin;
  dreq.self_collision = req.self_collision;
  if (o.distance) distances = std::make_unique<DistanceQuery>(robot, scene);
  double min_distance = std::numeric_limits<double>::infinity();
  long min_distance_step = -1;
  std::string min_distance_what;

  // A request the scene cannot serve (a method that needs solids on a point cloud, certified
  // mode without a covering bound) fails here, before any output.
  if (!traj.q.empty()) (void)checker.check(traj.q.front(), req);
  if (!o.quiet)
    std::printf("scene %s (%zu obstacles, %zu points), %zu configurations from %s, method %s%s\n",
                scene.name.c_str(), scene.obstacles.size(), scene.numPoints(), traj.q.size(),
                traj_file.c_str(), methodName(req.method),
                on_gpu && on_gpu->usesGpu() ? (", on the GPU (" + on_gpu->status() + ")").c_str() : "");

  nlohmann::json steps = nlohmann::json::array();
  std::vector<double> times_us;
  times_us.reserve(traj.q.size());
  std::size_t colliding = 0;
  long first_contact = -1;
  for (std::size_t s = 0; s < traj.q.size(); ++s) {
    Result r;
    std::vector<double> rep_us;
    for (int k = 0; k < o.repeat; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      r = on_gpu ? on_gpu->check(traj.q[s], req) : checker.check(traj.q[s], req);
      const auto t1 = std::chrono::steady_clock::now();
      rep_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    times_us.push_back(percentile(rep_us, 0.5));
    if (r.colliding) {
      ++colliding;
      if (first_contact < 0) first_contact = static_cast<long>(s);
    }
    DistanceResult dist;
    SampleDistance dist_obs;
    LinkPairDistance dist_self;
    if (distances) {
      dist = distances->compute(traj.q[s], dreq);
      dist_obs = dist.minObstacle();
      dist_self = dist.minSelf();
      const double m = std::min(dist_obs.distance, dist_self.distance);
      if (m < min_distance) {
        min_distance = m;
        min_distance_step = static_cast<long>(s);
        min_distance_what = dist_obs.distance <= dist_self.distance
                                ? pairLabel(robot, scene, {dist_obs.link, dist_obs.obstacle, -1})
                                : pairLabel(robot, scene, {dist_self.link, -1, dist_self.other_link});
      }
    }
    if (!o.quiet) {
      std::string what;
      for (const PairHit& p : r.pairs) what += (what.empty() ? "" : ", ") + pairLabel(robot, scene, p);
      std::printf("step %4zu  %-9s %s\n", s, r.colliding ? "COLLIDING" : "free", what.c_str());
      if (o.contacts || o.all_contacts) {
        for (const Contact& c : r.contacts)
          std::printf("           contact %s p=(%.4f, %.4f, %.4f) depth=%.5f n=(%.3f, %.3f, %.3f)\n",
                      pairLabel(robot, scene, {c.link, c.obstacle, c.other_link}).c_str(),
                      c.p_W.x(), c.p_W.y(), c.p_W.z(), c.depth, c.normal_W.x(), c.normal_W.y(),
                      c.normal_W.z());
      }
      if (distances) {
        std::string line = "           min distance";
        char buf[64];
        if (dist_obs.obstacle >= 0) {
          std::snprintf(buf, sizeof buf, " %.6f m ", dist_obs.distance);
          line += buf + pairLabel(robot, scene, {dist_obs.link, dist_obs.obstacle, -1}) +
                  " (sample " + std::to_string(dist_obs.point) + ")";
        } else {
          line += " (no obstacle samples)";
        }
        if (dist_self.link >= 0) {
          std::snprintf(buf, sizeof buf, "; self %.6f m ", dist_self.distance);
          line += buf + pairLabel(robot, scene, {dist_self.link, -1, dist_self.other_link});
        }
        std::printf("%s\n", line.c_str());
      }
    }
    if (!o.json.empty()) {
      nlohmann::json pairs = nlohmann::json::array();
      for (const PairHit& p : r.pairs) {
        nlohmann::json jp = {{"link", robot.links()[p.link].name}};
        if (p.obstacle >= 0) jp["obstacle"] = scene.obstacles[p.obstacle].name;
        else jp["other_link"] = robot.links()[p.other_link].name;
        pairs.push_back(jp);
      }
      nlohmann::json contacts = nlohmann::json::array();
      for (const Contact& c : r.contacts) {
        nlohmann::json jc = {{"link", robot.links()[c.link].name},
                             {"point", vec(c.p_W)},
                             {"normal", vec(c.normal_W)},
                             {"depth", c.depth}};
        if (c.obstacle >= 0) {
          jc["obstacle"] = scene.obstacles[c.obstacle].name;
          jc["sample"] = c.point;
        } else {
          jc["other_link"] = robot.links()[c.other_link].name;
        }
        contacts.push_back(jc);
      }
      steps.push_back({{"step", s},
                       {"q", traj.q[s]},
                       {"colliding", r.colliding},
                       {"pairs", pairs},
                       {"contacts", contacts},
                       {"time_us", times_us.back()}});
      if (distances) {
        nlohmann::json links = nlohmann::json::array();
        for (const SampleDistance& d : dist.per_link) {
          nlohmann::json jl = {{"link", robot.links()[d.link].name}, {"distance", finiteOrNull(d.distance)}};
          if (d.obstacle >= 0) {
            jl["obstacle"] = scene.obstacles[d.obstacle].name;
            jl["sample"] = d.point;
          }
          links.push_back(jl);
        }
        steps.back()["distance"] = {
            {"min", finiteOrNull(std::min(dist_obs.distance, dist_self.distance))},
            {"obstacle", sampleDistanceJson(robot, scene, dist_obs)},
            {"self", pairDistanceJson(robot, dist_self)},
            {"links", links}};
      }
    }
  }

  double total_us = 0.0;
  for (double t : times_us) total_us += t;
  const double mean = total_us / static_cast<double>(times_us.size());
  const double median = percentile(times_us, 0.5), p99 = percentile(times_us, 0.99),
               worst = percentile(times_us, 1.0);
  std::printf("summary: %zu steps, %zu colliding, first contact at step %ld\n", traj.q.size(),
              colliding, first_contact);
  std::printf("timing (%s, per configuration, %d repeat%s): mean %.2f us, median %.2f us, "
              "p99 %.2f us, max %.2f us, total %.3f ms\n",
              methodName(req.method), o.repeat, o.repeat == 1 ? "" : "s, median of repeats", mean,
              median, p99, worst, total_us / 1000.0);
  if (distances) {
    if (min_distance_step >= 0)
      std::printf("distance: minimum %.6f m at step %ld (%s)\n", min_distance, min_distance_step,
                  min_distance_what.c_str());
    else
      std::printf("distance: nothing to measure (no obstacle samples, no self pairs)\n");
  }

  if (!o.json.empty()) {
    const nlohmann::json doc = {
        {"scene", scene.name},
        {"scene_file", scene.source.string()},
        {"trajectory", traj_file},
        {"method", methodName(req.method)},
        {"backend", on_gpu && on_gpu->usesGpu() ? "gpu" : "cpu"},
        {"margin", req.margin},
        {"self_collision", req.self_collision},
        {"steps", steps},
        {"summary",
         {{"steps", traj.q.size()},
          {"colliding_steps", colliding},
          {"first_contact_step", first_contact},
          {"time_us", {{"mean", mean}, {"median", median}, {"p99", p99}, {"max", worst}}}}}};
    nlohmann::json out = doc;
    if (distances)
      out["summary"]["min_distance"] = {{"distance", finiteOrNull(min_distance)},
                                        {"step", min_distance_step},
                                        {"pair", min_distance_what}};
    writeFileAtomic(o.json, out.dump(1) + "\n");
    if (!o.quiet) std::printf("wrote %s\n", o.json.c_str());
  }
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
