#include "sim/replay.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>

#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"
#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/kinematics.h"
#include "render/text.h"
#include "render/image.h"
#include "render/osmesa_renderer.h"
#include "render/scene_view.h"
#include "sim/camera_file.h"
#include "sim/result_json.h"

namespace manipcd::sim {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

CheckerStepEngine::CheckerStepEngine(const Checker& checker, Request request)
    : checker_(checker), request_(request) {}

Request CheckerStepEngine::defaultRequest(Method method) {
  if (method != Method::kExact && method != Method::kPoints)
    fail("--method", std::string("the replay runs exact or points, not ") + methodName(method));
  Request r;
  r.method = method;
  r.contacts = ContactMode::kAll;
  return r;
}

std::string CheckerStepEngine::describe() const {
  std::string contacts = request_.contacts == ContactMode::kAll       ? "all contacts"
                         : request_.contacts == ContactMode::kPerPair ? "deepest contact per pair"
                                                                      : "verdicts only";
  return std::string("checker (") + methodName(request_.method) + ", " + contacts + ")";
}

StepOutcome CheckerStepEngine::step(std::span<const double> q, double) {
  StepOutcome out;
  const auto t0 = Clock::now();
  out.X_WL = forwardKinematics(checker_.robot(), q);
  out.result = checker_.check(q, request_);
  out.check_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  return out;
}

Backend resolveBackend(Backend requested, std::string* warning, std::size_t batch) {
  if (requested == Backend::kCpu) return Backend::kCpu;
  if (requested == Backend::kAuto && batch < kAutoGpuMinBatch) return Backend::kCpu;
  std::string why;
  if (gpu::gpuAvailable(&why)) return Backend::kGpu;
  if (requested == Backend::kGpu && warning)
    *warning = "warning: --backend gpu: no usable GPU (" + why + "), using the CPU";
  return Backend::kCpu;
}

namespace {
ManipulatorWorldOptions bulletWorldOptions(Backend backend, Method method) {
  CheckerStepEngine::defaultRequest(method);  // the same methods as the checker engine
  ManipulatorWorldOptions o;
  o.self_collision = true;
  // The Checker's tests for the method, so that the two engines' verdicts are identical: kPoints
  // decides box-box self pairs by obbsOverlapSat, kExact by the narrow phase's SAT.
  o.self_test = method == Method::kExact ? SelfPairTest::kExact : SelfPairTest::kSat;
  o.obstacle_test = method == Method::kExact ? LinkObstacleTest::kExact : LinkObstacleTest::kPoints;
  // The batched dispatcher: each step's link–obstacle pairs in one GPU launch.
  o.gpu_dispatch = backend == Backend::kGpu;
  return o;
}
}  // namespace

BulletStepEngine::BulletStepEngine(const RobotModel& robot, const Scene& scene, Backend backend,
                                   Method method)
    : robot_(robot),
      backend_(backend),
      method_(method),
      world_(
          std::make_unique<ManipulatorWorld>(robot, scene, bulletWorldOptions(backend, method))) {}

BulletStepEngine::~BulletStepEngine() = default;

std::string BulletStepEngine::describe() const {
  std::string where = "cpu";
  if (const btGpuCollisionDispatcher* d = world_->gpuDispatcher())
    where = d->usesGpu() ? "gpu: " + d->status() : "cpu, gpu unusable: " + d->status();
  return std::string("bullet (ManipulatorWorld, ") + methodName(method_) + ", all contacts, " +
         where + ")";
}

StepOutcome BulletStepEngine::step(std::span<const double> q, double) {
  StepOutcome out;
  const auto t0 = Clock::now();
  world_->setConfiguration(q, /*teleport=*/true);
  out.X_WL = world_->linkTransforms();
  world_->step();
  out.result.pairs = world_->collidingPairs();
  out.result.contacts = world_->contacts();
  out.result.colliding = !out.result.pairs.empty();
  out.check_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  std::sort(out.result.contacts.begin(), out.result.contacts.end(),
            [](const Contact& a, const Contact& b) {
              return std::tie(a.link, a.obstacle, a.other_link, a.point) <
                     std::tie(b.link, b.obstacle, b.other_link, b.point);
            });
  return out;
}

Trajectory resampleTrajectory(const Trajectory& w, double rate_hz, double waypoint_dt_s) {
  if (w.q.empty()) return w;
  Trajectory out = w;
  if (out.time.empty()) {
    if (!(waypoint_dt_s > 0.0)) throw Error("waypoint spacing must be positive");
    for (std::size_t i = 0; i < w.q.size(); ++i) out.time.push_back(double(i) * waypoint_dt_s);
  }
  if (!(rate_hz > 0.0) || w.q.size() < 2) return out;
  const std::vector<double> t = out.time;
  const double t0 = t.front(), t1 = t.back();
  const auto n = static_cast<std::size_t>(std::floor((t1 - t0) * rate_hz + 1e-9)) + 1;
  if (n > 10'000'000) throw Error("--rate gives more than 10 million steps");
  Trajectory r;
  r.source = w.source;
  std::size_t seg = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = t0 + double(k) / rate_hz;
    while (seg + 2 < t.size() && t[seg + 1] <= tk) ++seg;
    const double a = std::clamp((tk - t[seg]) / (t[seg + 1] - t[seg]), 0.0, 1.0);
    std::vector<double> q(w.q[seg].size());
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = (1.0 - a) * w.q[seg][j] + a * w.q[seg + 1][j];
    r.q.push_back(std::move(q));
    r.time.push_back(tk);
    r.line.push_back(w.line[a >= 1.0 ? seg + 1 : seg]);
  }
  return r;
}

namespace {

// A bar redrawn in place on a terminal, a log line every 10 % otherwise.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled)
      : label_(std::move(label)),
        total_(total),
        enabled_(enabled && total > 0),
        tty_(::isatty(STDERR_FILENO) == 1),
        start_(Clock::now()) {}

  void update(std::size_t done) {
    if (!enabled_) return;
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    if (tty_) {
      constexpr int kWidth = 30;
      const int fill = static_cast<int>(kWidth * done / total_);
      std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %.1f s", label_.c_str(),
                   std::string(fill, '#').c_str(), std::string(kWidth - fill, '-').c_str(), done,
                   total_, s);
      std::fflush(stderr);
    } else {
      const std::size_t decile = 10 * done / total_;
      if (decile > last_decile_ || done == total_) {
        last_decile_ = decile;
        std::fprintf(stderr, "%s: %zu/%zu (%.1f s)\n", label_.c_str(), done, total_, s);
      }
    }
  }
  void finish() {
    if (enabled_ && tty_) std::fputc('\n', stderr);
  }

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_, tty_;
  Clock::time_point start_;
  std::size_t last_decile_ = 0;
};

nlohmann::json stepJson(const Scenario& w, std::size_t s, double time_s, std::span<const double> q,
                        const StepOutcome& o) {
  const nlohmann::json pairs = pairsJson(w.robot, w.scene, o.result.pairs);
  const nlohmann::json contacts = contactsJson(w.robot, w.scene, o.result.contacts);
  return {{"step", s},
          {"time", time_s},
          {"q", o.q_measured.empty() ? std::vector<double>(q.begin(), q.end()) : o.q_measured},
          {"colliding", o.result.colliding},
          {"pairs", pairs},
          {"contacts", contacts},
          {"check_us", o.check_us}};
}


nlohmann::json stats(const std::vector<double>& v) {
  double total = 0.0;
  for (double x : v) total += x;
  return {{"mean", v.empty() ? 0.0 : total / double(v.size())},
          {"median", percentile(v, 0.5)},
          {"p99", percentile(v, 0.99)},
          {"max", percentile(v, 1.0)},
          {"total", total}};
}

bool stopRequested(const ReplayOptions& o) {
  return o.stop && o.stop->load(std::memory_order_relaxed);
}

std::string frameName(std::size_t step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04zu.png", step);
  return buf;
}

// Removes what an earlier run left that this one might not overwrite.
void removeStaleOutputs(const fs::path& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "frames", ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("frame_") && e.path().extension() == ".png") fs::remove(e.path(), ec);
  }
  fs::remove(out / "contact_sheet.png", ec);
  fs::remove(out / "replay.mp4", ec);
}

std::optional<fs::path> findOnPath(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string p(path);
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    const fs::path candidate = fs::path(p.substr(start, end - start)) / exe;
    if (end > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return std::nullopt;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The scene with obstacle o's world-frame geometry moved by X[o] (dynamic obstacles), for drawing.
Scene movedScene(const Scene& scene, const std::vector<Iso3>& X) {
  Scene out = scene;
  for (std::size_t o = 0; o < out.obstacles.size() && o < X.size(); ++o) {
    Obstacle& ob = out.obstacles[o];
    if (X[o].matrix() == Iso3::Identity().matrix()) continue;
    ob.polyhedron_W = ob.polyhedron_W.transformed(X[o]);
    ob.surface_W = ob.surface_W.transformed(X[o]);
    PointsSoA& p = ob.samples.points;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 v = X[o] * p[i];
      p.x[i] = v.x();
      p.y[i] = v.y();
      p.z[i] = v.z();
    }
    ob.aabb_min_W = ob.aabb_max_W = ob.surface_W.vertices.front();
    for (const Vec3& v : ob.surface_W.vertices) {
      ob.aabb_min_W = ob.aabb_min_W.cwiseMin(v);
      ob.aabb_max_W = ob.aabb_max_W.cwiseMax(v);
    }
  }
  return out;
}

struct KeyFrame {
  std::size_t step;
  std::string label;
};

// First contact, deepest contact, then evenly spaced steps, up to eight in step order.
std::vector<KeyFrame> pickKeyFrames(std::size_t steps, long first, long deepest) {
  std::vector<KeyFrame> keys;
  auto add = [&](std::size_t s, const std::string& label) {
    for (const KeyFrame& k : keys)
      if (k.step == s) return;
    keys.push_back({s, label});
  };
  if (first >= 0) add(std::size_t(first), "First contact");
  if (deepest >= 0) add(std::size_t(deepest), "Deepest contact");
  const std::size_t want = std::min<std::size_t>(8, steps);
  for (std::size_t i = 0; keys.size() < want && i < want; ++i)
    add(want == 1 ? 0 : i * (steps - 1) / (want - 1), "");
  for (std::size_t s = 0; keys.size() < want && s < steps; ++s) add(s, "");
  std::sort(keys.begin(), keys.end(),
            [](const KeyFrame& a, const KeyFrame& b) { return a.step < b.step; });
  return keys;
}

render::Image contactSheet(const std::vector<std::pair<KeyFrame, render::Image>>& thumbs,
                           const std::string& title) {
  using render::Rgb8;
  const int cols = std::min<int>(4, static_cast<int>(thumbs.size()));
  const int rows = (static_cast<int>(thumbs.size()) + cols - 1) / cols;
  const int tw = thumbs.front().second.width, th = thumbs.front().second.height;
  const int gap = 6, label_h = 18, title_h = 28;
  render::Image sheet(cols * tw + (cols + 1) * gap, title_h + rows * (th + label_h + gap) + gap,
                      Rgb8{255, 255, 255});
  render::drawText(sheet, gap, 8, title, Rgb8{30, 30, 30}, 2);
  for (std::size_t i = 0; i < thumbs.size(); ++i) {
    const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
    const int x = gap + c * (tw + gap), y = title_h + r * (th + label_h + gap);
    std::string label = "Step " + std::to_string(thumbs[i].first.step);
    if (!thumbs[i].first.label.empty()) label += "  " + thumbs[i].first.label;
    render::drawText(sheet, x, y + 4, label, Rgb8{30, 30, 30}, 1);
    render::blit(sheet, thumbs[i].second, x, y + label_h);
  }
  return sheet;
}

}  // namespace

render::Camera frameReplay(const RobotModel& robot, const Scene& scene,
                           std::span<const StepOutcome> outcomes, double aspect) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  auto grow = [&](const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const Obstacle& ob : scene.obstacles) {
    grow(ob.aabb_min_W);
    grow(ob.aabb_max_W);
  }
  for (const StepOutcome& so : outcomes)
    for (std::size_t l = 0; l < so.X_WL.size(); ++l) {
      grow(so.X_WL[l].translation());
      if (const auto& obb = robot.links()[l].obb_L)
        for (const Vec3& c : obb->transformed(so.X_WL[l]).corners()) grow(c);
    }
  grow(Vec3::Zero());
  return render::frameBox(lo, hi, aspect);
}

namespace {

double stepTime(const Trajectory& traj, std::size_t s) {
  return s < traj.time.size() ? traj.time[s] : double(s);
}

// Checking: nothing else happens here, so without rendering the replay runs as fast as the
// engine does. Fills the report's verdict fields and writes contacts.jsonl.
std::vector<StepOutcome> checkSteps(const Scenario& world, const Trajectory& traj,
                                    StepEngine& engine, const ReplayOptions& o, ReplayReport& rep,
                                    std::vector<double>& check_us) {
  std::vector<StepOutcome> outcomes;
  outcomes.reserve(traj.q.size());
  std::string jsonl;
  Progress check_progress("checking", traj.q.size(), o.progress && traj.q.size() >= 10000);
  for (std::size_t s = 0; s < traj.q.size() && !stopRequested(o); ++s) {
    const double t_s = stepTime(traj, s);
    // Kept by copy, after the timed step: the step's own buffers are freed here and reused by
    // the next step, so that no step's time includes first touches of fresh heap pages (with all
    // outcomes kept, every allocation would otherwise land on new memory: about 10 us of page
    // faults every fourth step on this machine, in both engines).
    {
      const StepOutcome fresh = engine.step(traj.q[s], t_s);
      outcomes.push_back(fresh);
    }
    const StepOutcome& so = outcomes.back();
    check_us.push_back(so.check_us);
    rep.verdicts.push_back(so.result.colliding);
    if (so.result.colliding) {
      ++rep.colliding_steps;
      if (rep.first_contact_step < 0) rep.first_contact_step = static_cast<long>(s);
    }
    for (const Contact& c : so.result.contacts)
      if (c.depth < rep.deepest_depth) {
        rep.deepest_depth = c.depth;
        rep.deepest_contact_step = static_cast<long>(s);
      }
    jsonl += stepJson(world, s, t_s, traj.q[s], so).dump() + "\n";
    check_progress.update(s + 1);
  }
  check_progress.finish();
  rep.steps_done = outcomes.size();
  writeFileAtomic(o.out_dir / "contacts.jsonl", jsonl);
  return outcomes;
}

// What the rendering stage leaves for the summary.
struct RenderedFiles {
  std::vector<double> render_ms;
  std::vector<std::string> frame_files;
  nlohmann::json camera_json;
  std::string sheet_file;
};

// Draws one step from the checked outcomes; nothing here calls the checker.
class StepPainter {
 public:
  StepPainter(const Scenario& world, const Trajectory& traj,
              const std::vector<StepOutcome>& outcomes, const render::Camera& camera,
              const ReplayOptions& o)
      : world_(world), traj_(traj), outcomes_(outcomes), camera_(camera), o_(o),
        meshes_(render::RobotMeshes::load(world.robot)), renderer_(o.width, o.height) {}

  render::Image operator()(std::size_t s) {
    render::FrameContent fc;
    fc.robot = &world_.robot;
    fc.meshes = &meshes_;
    std::optional<Scene> moved;
    if (!outcomes_[s].obstacle_poses.empty())
      moved = movedScene(world_.scene, outcomes_[s].obstacle_poses);
    fc.scene = moved ? &*moved : &world_.scene;
    fc.X_WL = outcomes_[s].X_WL;
    fc.result = &outcomes_[s].result;
    fc.step = static_cast<long>(s);
    fc.num_steps = static_cast<long>(outcomes_.size());
    fc.time_s = stepTime(traj_, s);
    return renderer_.render(render::buildFrameView(fc, camera_, o_.width, o_.height));
  }

 private:
  const Scenario& world_;
  const Trajectory& traj_;
  const std::vector<StepOutcome>& outcomes_;
  const render::Camera& camera_;
  const ReplayOptions& o_;
  const render::RobotMeshes meshes_;
  render::OsMesaRenderer renderer_;
};

using Thumbs = std::vector<std::pair<KeyFrame, render::Image>>;

// Every --every-th frame into frames/, keeping the thumbnails of the key frames; false when
// interrupted before the last.
bool renderFrames(StepPainter& paint, std::size_t steps, const std::vector<KeyFrame>& keys,
                  const ReplayOptions& o, RenderedFiles& files, Thumbs& thumbs,
                  std::set<std::size_t>& rendered) {
  const int tw = std::max(16, o.width / 2), th = std::max(16, o.height / 2);
  const std::size_t n_frames = (steps + o.every - 1) / o.every;
  Progress frame_progress("rendering", n_frames, o.progress);
  for (std::size_t s = 0; s < steps; s += o.every) {
    if (stopRequested(o)) break;
    const auto t0 = Clock::now();
    const render::Image img = paint(s);
    render::writePngAtomic(o.out_dir / "frames" / frameName(s), img);
    files.render_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    files.frame_files.push_back("frames/" + frameName(s));
    rendered.insert(s);
    for (const KeyFrame& k : keys)
      if (k.step == s) thumbs.emplace_back(k, render::resized(img, tw, th));
    frame_progress.update(files.frame_files.size());
  }
  frame_progress.finish();
  return files.frame_files.size() == n_frames;
}

// The contact sheet: the key frames not rendered yet are drawn now.
void writeContactSheet(StepPainter& paint, const Scenario& world, const ReplayReport& rep,
                       const std::vector<KeyFrame>& keys, const std::set<std::size_t>& rendered,
                       const ReplayOptions& o, Thumbs& thumbs) {
  const int tw = std::max(16, o.width / 2), th = std::max(16, o.height / 2);
  for (const KeyFrame& k : keys)
    if (!rendered.count(k.step)) thumbs.emplace_back(k, render::resized(paint(k.step), tw, th));
  std::sort(thumbs.begin(), thumbs.end(),
            [](const auto& a, const auto& b) { return a.first.step < b.first.step; });
  char title[160];
  std::snprintf(
      title, sizeof title, "%s: %zu steps, %zu colliding, first contact %s",
      world.scene.name.c_str(), rep.steps, rep.colliding_steps,
      rep.first_contact_step < 0 ? "none" : std::to_string(rep.first_contact_step).c_str());
  render::writePngAtomic(o.out_dir / "contact_sheet.png", contactSheet(thumbs, title));
}

// replay.mp4 from the frames through ffmpeg; returns the note for the summary ("" on success).
std::string writeVideo(const fs::path& out, const Trajectory& traj, std::size_t frames) {
  const std::optional<fs::path> ffmpeg = findOnPath("ffmpeg");
  if (!ffmpeg) return "replay.mp4 not written: ffmpeg is not installed (Debian: apt install ffmpeg)";
  double duration = traj.time.size() >= 2 ? traj.time.back() - traj.time.front() : 0.0;
  const double fps =
      duration > 0.0 ? std::clamp(double(frames) / duration, 1.0, 60.0) : 10.0;
  const fs::path tmp = out / ("replay.tmp." + std::to_string(::getpid()) + ".mp4");
  const std::string cmd =
      shellQuote(ffmpeg->string()) + " -y -loglevel error -framerate " + std::to_string(fps) +
      " -pattern_type glob -i " + shellQuote((out / "frames" / "frame_*.png").string()) +
      " -c:v libx264 -pix_fmt yuv420p -vf " + shellQuote("pad=ceil(iw/2)*2:ceil(ih/2)*2") + " " +
      shellQuote(tmp.string());
  std::error_code ec;
  if (std::system(cmd.c_str()) == 0 && fs::exists(tmp)) {
    fs::rename(tmp, out / "replay.mp4", ec);
    return ec ? "replay.mp4 not written: " + ec.message() : "";
  }
  fs::remove(tmp, ec);
  return "replay.mp4 not written: ffmpeg failed";
}

// Rendering, the contact sheet and the video; sets rep's notes and frame count. Returns
// whether it was interrupted.
bool renderReplay(const Scenario& world, const Trajectory& traj,
                  const std::vector<StepOutcome>& outcomes,
                  const std::optional<render::Camera>& user_camera, const ReplayOptions& o,
                  ReplayReport& rep, RenderedFiles& files) {
  bool interrupted = rep.steps_done < rep.steps;
  if (!o.render) rep.render_note = "rendering off (--no-render)";
  std::string why;
  if (o.render && !interrupted && !render::offscreenRenderingAvailable(&why))
    rep.render_note = "no frames rendered: " + why;
  if (!o.render || interrupted || !rep.render_note.empty() || outcomes.empty()) {
    if (o.video) rep.video_note = "replay.mp4 not written: no frames were rendered";
    return interrupted;
  }
  const render::Camera camera =
      user_camera ? *user_camera
                  : frameReplay(world.robot, world.scene, outcomes, double(o.width) / double(o.height));
  files.camera_json = {{"eye", vec3Json(camera.eye_W)},
                       {"target", vec3Json(camera.target_W)},
                       {"up", vec3Json(camera.up_W)},
                       {"fov", camera.fov_y_deg}};
  StepPainter paint(world, traj, outcomes, camera, o);
  const std::vector<KeyFrame> keys =
      pickKeyFrames(outcomes.size(), rep.first_contact_step, rep.deepest_contact_step);
  Thumbs thumbs;
  std::set<std::size_t> rendered;
  interrupted = !renderFrames(paint, outcomes.size(), keys, o, files, thumbs, rendered);
  rep.frames_written = files.frame_files.size();
  if (interrupted) return true;
  writeContactSheet(paint, world, rep, keys, rendered, o, thumbs);
  files.sheet_file = "contact_sheet.png";
  if (o.video) rep.video_note = writeVideo(o.out_dir, traj, files.frame_files.size());
  return false;
}

void finishSummary(nlohmann::json& summary, const ReplayReport& rep, const ReplayOptions& o,
                   const RenderedFiles& files, const std::vector<double>& check_us,
                   Clock::time_point wall0) {
  summary["complete"] = rep.complete;
  summary["status"] = rep.complete ? "complete" : "interrupted";
  summary["steps_done"] = rep.steps_done;
  summary["colliding_steps"] = rep.colliding_steps;
  summary["first_contact_step"] = rep.first_contact_step;
  summary["deepest_contact"] = {{"step", rep.deepest_contact_step}, {"depth", rep.deepest_depth}};
  summary["verdicts"] = rep.verdicts;
  summary["contacts_file"] = "contacts.jsonl";
  summary["frames"] = files.frame_files;
  summary["every"] = o.every;
  summary["size"] = {o.width, o.height};
  summary["camera"] = files.camera_json;
  summary["contact_sheet"] =
      files.sheet_file.empty() ? nlohmann::json() : nlohmann::json(files.sheet_file);
  summary["video"] =
      fs::exists(o.out_dir / "replay.mp4") ? nlohmann::json("replay.mp4") : nlohmann::json();
  summary["notes"] = nlohmann::json::array();
  if (!rep.render_note.empty()) summary["notes"].push_back(rep.render_note);
  if (!rep.video_note.empty()) summary["notes"].push_back(rep.video_note);
  summary["timing"] = {{"check_us", stats(check_us)},
                       {"check_us_per_step", check_us},
                       {"render_ms", stats(files.render_ms)},
                       {"wall_s", std::chrono::duration<double>(Clock::now() - wall0).count()}};
  writeFileAtomic(o.out_dir / "summary.json", summary.dump(1) + "\n");
}

}  // namespace

ReplayReport runReplay(const Scenario& world, const Trajectory& traj, StepEngine& engine,
                       const ReplayOptions& o) {
  if (o.every < 1) fail("--every", "must be >= 1");
  const auto wall0 = Clock::now();
  // Bad camera files fail before anything is written.
  std::optional<render::Camera> user_camera;
  if (o.camera_file && o.render) user_camera = loadCameraYaml(*o.camera_file);
  const fs::path out = o.out_dir;
  std::error_code ec;
  fs::create_directories(out / "frames", ec);
  if (ec) fail(out.string(), "cannot create output directory: " + ec.message());
  removeStaleOutputs(out);

  ReplayReport rep;
  rep.steps = traj.q.size();
  nlohmann::json summary = {{"complete", false},
                            {"status", "running"},
                            {"scene", world.scene.name},
                            {"scene_file", o.scene_label},
                            {"trajectory", o.trajectory_label},
                            {"rate_hz", o.rate_hz},
                            {"engine", engine.describe()},
                            {"steps", rep.steps}};
  writeFileAtomic(out / "summary.json", summary.dump(1) + "\n");

  std::vector<double> check_us;
  const std::vector<StepOutcome> outcomes = checkSteps(world, traj, engine, o, rep, check_us);
  RenderedFiles files;
  const bool interrupted = renderReplay(world, traj, outcomes, user_camera, o, rep, files);
  rep.complete = !interrupted;
  finishSummary(summary, rep, o, files, check_us, wall0);
  return rep;
}

}  // namespace manipcd::sim
