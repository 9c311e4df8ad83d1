// `manipcd run`: the main job. Replays a trajectory, writes contacts and a summary as JSON, and
// renders frames and a contact sheet off-screen.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "sim/commands.h"
#include "sim/replay.h"
#include "sim/run.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace manipcd::sim {

namespace {

struct RunOptions {
  std::string scene;
  std::string trajectory;
  std::string out = "out";
  std::string backend = "auto";
  std::string engine = "bullet";
  std::string method = methodName(Request{}.method);
  bool dynamics = false;
  int every = 1;
  std::string size = "640x480";
  std::string camera;
  bool video = false;
  bool no_render = false;
  double rate = 0.0;
  double waypoint_dt = 0.1;
  bool clamp = false;
  bool quiet = false;
};

std::atomic<bool> g_stop{false};

extern "C" void onInterrupt(int) { g_stop.store(true); }

// SIGINT and SIGTERM only set a flag while the replay runs; the replay finishes the file it is
// writing, marks the summary incomplete and returns.
class InterruptGuard {
 public:
  InterruptGuard() {
    struct sigaction sa {};
    sa.sa_handler = onInterrupt;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptGuard() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

void parseSize(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  try {
    std::size_t used_w = 0, used_h = 0;
    if (x == std::string::npos) throw std::invalid_argument(s);
    w = std::stoi(s.substr(0, x), &used_w);
    h = std::stoi(s.substr(x + 1), &used_h);
    if (used_w != x || used_h != s.size() - x - 1) throw std::invalid_argument(s);
  } catch (const std::logic_error&) {
    fail("--size", "'" + s + "' is not WIDTHxHEIGHT, e.g. 640x480");
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    fail("--size", "each side must be between 16 and 8192 pixels");
}

void runRun(const RunOptions& o) {
  int width = 0, height = 0;
  parseSize(o.size, width, height);
  if (o.every < 1) fail("--every", "must be >= 1");
  RunSettings settings;
  settings.scene = o.scene;
  settings.trajectory = o.trajectory;
  settings.engine = o.engine;
  settings.method = o.method;
  settings.backend = o.backend;
  settings.dynamics = o.dynamics;
  settings.rate_hz = o.rate;
  settings.waypoint_dt_s = o.waypoint_dt;
  settings.clamp = o.clamp;
  std::string warning;
  const std::unique_ptr<PreparedRun> run = prepareRun(settings, &warning);
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  const Scenario& world = run->world;
  const Trajectory& traj = run->trajectory;
  const std::string& traj_file = run->trajectory_file;
  StepEngine& engine = *run->engine;

  ReplayOptions ro;
  ro.out_dir = o.out;
  ro.render = !o.no_render;
  ro.every = o.every;
  ro.width = width;
  ro.height = height;
  if (!o.camera.empty()) ro.camera_file = o.camera;
  ro.video = o.video;
  ro.progress = !o.quiet;
  ro.scene_label = world.scene.source.string();
  ro.trajectory_label = traj_file;
  ro.rate_hz = o.rate;
  ro.stop = &g_stop;

  if (!o.quiet) {
    char rate[48] = "";
    if (o.rate > 0.0) std::snprintf(rate, sizeof rate, " at %g Hz", o.rate);
    std::printf("scene %s (%zu obstacles, %zu points), %zu steps from %s%s, engine %s\n",
                world.scene.name.c_str(), world.scene.obstacles.size(), world.scene.numPoints(),
                traj.q.size(), traj_file.c_str(), rate, engine.describe().c_str());
  }
  std::fflush(stdout);

  ReplayReport rep;
  {
    g_stop.store(false);
    InterruptGuard guard;
    rep = runReplay(world, traj, engine, ro);
  }
  std::printf("summary: %zu of %zu steps, %zu colliding, first contact at step %ld", rep.steps_done,
              rep.steps, rep.colliding_steps, rep.first_contact_step);
  if (rep.deepest_contact_step >= 0)
    std::printf(", deepest %.1f mm at step %ld", -rep.deepest_depth * 1000.0,
                rep.deepest_contact_step);
  std::printf("\n");
  if (!rep.render_note.empty()) std::printf("note: %s\n", rep.render_note.c_str());
  if (!rep.video_note.empty()) std::printf("note: %s\n", rep.video_note.c_str());
  const std::string dir = ro.out_dir.string();
  std::printf("wrote %s/contacts.jsonl, %s/summary.json", dir.c_str(), dir.c_str());
  if (rep.frames_written > 0)
    std::printf(", %s/frames/ (%zu frames)%s", dir.c_str(), rep.frames_written,
                rep.complete ? (", " + dir + "/contact_sheet.png").c_str() : "");
  std::printf("\n");
  if (!rep.complete) {
    std::printf("interrupted: outputs are complete files; summary.json says \"complete\": false\n");
    std::fflush(stdout);
    std::exit(130);
  }
}

}  // namespace

void addRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Replay a trajectory: contacts and summary as JSON, rendered frames, contact sheet "
      "(default: scene1 and its trajectory, into out/)");
  cmd->add_option("--scene", o->scene, "Scene YAML or built-in name (scene1, scene2, scene3)");
  cmd->add_option("--trajectory", o->trajectory, "Trajectory CSV (default: the scene's own)");
  cmd->add_option("--out", o->out, "Output directory")->capture_default_str();
  cmd->add_option("--engine", o->engine,
                  "bullet (our narrow phase in a btCollisionWorld) or checker (the Checker facade)")
      ->capture_default_str();
  cmd->add_option("--method", o->method,
                  "exact (the exact geometry) or points (the paper's method 2), for either engine")
      ->capture_default_str();
  cmd->add_option("--backend", o->backend,
                  "Bullet engine's narrow phase: cpu, gpu or auto (gpu without a GPU warns and "
                  "uses the CPU)")
      ->capture_default_str();
  cmd->add_flag("--dynamics", o->dynamics,
                "Physics replay: the arm as a btMultiBody whose joint motors track the "
                "trajectory (240 Hz), obstacles with a scene mass are dynamic");
  cmd->add_option("--every", o->every, "Render every K-th step")->capture_default_str();
  cmd->add_option("--size", o->size, "Frame size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--camera", o->camera, "Camera YAML (eye, target, fov; optional up, near, far)");
  cmd->add_flag("--video", o->video, "Also write replay.mp4 (needs ffmpeg)");
  cmd->add_flag("--no-render", o->no_render, "Verdicts and JSON only, as fast as the checker");
  cmd->add_option("--rate", o->rate,
                  "Interpolate between waypoints at this rate in Hz (0: the waypoints as they are)")
      ->capture_default_str();
  cmd->add_option("--waypoint-dt", o->waypoint_dt,
                  "Seconds between waypoints when the CSV has no time column")
      ->capture_default_str();
  cmd->add_flag("--clamp", o->clamp, "Clamp joints outside their limits instead of failing");
  cmd->add_flag("--quiet", o->quiet, "No progress, only the summary");
  cmd->callback([o] { runRun(*o); });
}

}  // namespace manipcd::sim
