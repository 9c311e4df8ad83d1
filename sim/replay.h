// Trajectory replay: step a trajectory through a collision engine, then write per-step contacts,
// a summary, rendered frames and a contact sheet under one output directory.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/core/types.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace manipcd {
class ManipulatorWorld;
}
namespace manipcd::render {
struct Camera;
}

namespace manipcd::sim {

/// What one replay step produced: the pose of every link (world frame, as forwardKinematics
/// gives it) and the check's result, with the contacts in Bullet's convention (checker.h).
struct StepOutcome {
  std::vector<Iso3> X_WL;
  Result result;
  double check_us = 0.0;  ///< wall time of the check alone (poses included), microseconds
  /// The configuration the links were actually at (a physics engine's measured joint positions);
  /// empty when it is the commanded one.
  std::vector<double> q_measured;
  /// World pose of each obstacle (index as in Scene::obstacles) where it differs from the
  /// scene's (a dynamic obstacle moved): obstacle_poses[o] = X_WO, the motion of the obstacle's
  /// world-frame geometry. Empty when every obstacle is where the scene put it.
  std::vector<Iso3> obstacle_poses;
};

/// The seam between replay and collision checking: CheckerStepEngine answers through the Checker
/// facade, BulletStepEngine through a ManipulatorWorld (our narrow phase inside Bullet's
/// pipeline), DynamicsStepEngine (sim/dynamics.h) through a physics simulation; the rest of the
/// replay (outputs, rendering) is the same for all.
class StepEngine {
 public:
  virtual ~StepEngine() = default;
  /// One line for logs and summary.json, e.g. "checker (points, all contacts)".
  virtual std::string describe() const = 0;
  /// Poses and result for configuration q (validated by the caller) at trajectory time time_s
  /// (seconds; steps come in increasing time). Kinematic engines ignore the time.
  virtual StepOutcome step(std::span<const double> q, double time_s) = 0;
};

/// FK, then Checker::check with the given request (replay: the given method, ContactMode::kAll).
class CheckerStepEngine : public StepEngine {
 public:
  explicit CheckerStepEngine(const Checker& checker,
                             Request request = defaultRequest(Request{}.method));
  /// Method `method` (kExact or kPoints), every contact. Throws Error for another method.
  static Request defaultRequest(Method method);
  std::string describe() const override;
  StepOutcome step(std::span<const double> q, double time_s = 0.0) override;

 private:
  const Checker& checker_;
  Request request_;
};

/// Which hardware a Bullet world's narrow phase runs on. kGpu and kAuto fall back to the CPU
/// when no GPU is available (resolveBackend says so).
enum class Backend { kCpu, kGpu, kAuto };

/// Configurations per call from which kAuto takes the GPU (when one is usable). Below it the CPU
/// is the faster choice: one exact GPU check costs 22-27 us end to end on an H100 against the
/// CPU's 0.3-0.8 us, and GpuChecker::crossover() measured the batch crossover at 141-178
/// configurations on the built-in scenes (docs/benchmarks.md, "GPU batches end to end"), so 1024
/// does not pick the slower one there. Every CLI command checks one configuration per step, so
/// there kAuto always means the CPU; library batches go by GpuChecker::checkBatchAuto.
inline constexpr std::size_t kAutoGpuMinBatch = 1024;

/// The backend a run actually uses: kCpu or kGpu. kGpu without a usable GPU gives kCpu and a
/// one-line warning in *warning; kAuto gives kGpu only for batches of at least
/// kAutoGpuMinBatch configurations per call on a usable GPU, else kCpu, silently.
Backend resolveBackend(Backend requested, std::string* warning = nullptr, std::size_t batch = 1);

/// The kinematic replay through Bullet: a ManipulatorWorld (links as kinematic objects with
/// btLinkPolyhedronShape, obstacles with btSampledObstacleShape, decided in the Checker's mode
/// for `method` (kExact or kPoints, self pairs of I as that method decides them) through the same
/// narrow phase) whose links are moved to the forward kinematics of
/// q and teleported (manifolds cleared) at every step; pairs and contacts are read back from our
/// algorithms after btCollisionWorld::performDiscreteCollisionDetection. Contacts are sorted by
/// (link, obstacle, other link, sample).
class BulletStepEngine : public StepEngine {
 public:
  BulletStepEngine(const RobotModel& robot, const Scene& scene, Backend backend = Backend::kCpu,
                   Method method = Request{}.method);
  ~BulletStepEngine() override;
  std::string describe() const override;
  StepOutcome step(std::span<const double> q, double time_s = 0.0) override;
  Backend backend() const { return backend_; }

 private:
  const RobotModel& robot_;
  Backend backend_;
  Method method_;
  std::unique_ptr<ManipulatorWorld> world_;
};

/// Linear interpolation in joint space between waypoints, sampled at `rate_hz` from the first
/// waypoint's time to the last one's (both included). Waypoint times come from the CSV's time
/// column, else the waypoints are `waypoint_dt_s` apart. rate_hz <= 0 returns the waypoints as
/// they are (with their times filled in). Each result row keeps the file line of the waypoint at
/// or before it.
Trajectory resampleTrajectory(const Trajectory& waypoints, double rate_hz, double waypoint_dt_s);

struct ReplayOptions {
  std::filesystem::path out_dir = "out";
  bool render = true;  ///< false: verdicts and JSON only
  int every = 1;       ///< render every K-th step (key frames of the contact sheet always)
  int width = 640, height = 480;
  std::optional<std::filesystem::path> camera_file;
  bool video = false;    ///< replay.mp4 through ffmpeg when installed
  bool progress = true;  ///< progress to stderr: a bar on a terminal, log lines otherwise
  std::string scene_label, trajectory_label;  ///< for summary.json
  double rate_hz = 0.0;                       ///< recorded in summary.json
  /// Set (e.g. by a SIGINT handler) to stop early: complete files stay, summary says incomplete.
  const std::atomic<bool>* stop = nullptr;
};

struct ReplayReport {
  std::size_t steps = 0, steps_done = 0, colliding_steps = 0;
  long first_contact_step = -1;
  long deepest_contact_step = -1;
  double deepest_depth = 0.0;
  std::size_t frames_written = 0;
  bool complete = false;
  std::vector<bool> verdicts;  ///< per step done
  std::string render_note;     ///< why frames were not rendered, when they were not
  std::string video_note;
};

/// The camera of a replay without a camera file: render::frameBox around the obstacles' bounds,
/// the world origin and every link box at every outcome's poses, for images of `aspect`
/// (width / height).
render::Camera frameReplay(const RobotModel& robot, const Scene& scene,
                           std::span<const StepOutcome> outcomes, double aspect);

/// Runs the replay and writes under options.out_dir (created; stale frames removed):
///  contacts.jsonl (one line per step), summary.json (also written at the start, marked
///  incomplete, and rewritten at the end), frames/frame_NNNN.png (NNNN = step), contact_sheet.png,
///  and replay.mp4 with options.video. Every file is written to a temporary name and renamed.
/// When rendering is unavailable the replay still runs and report.render_note says why.
ReplayReport runReplay(const Scenario& world, const Trajectory& trajectory, StepEngine& engine,
                       const ReplayOptions& options);

}  // namespace manipcd::sim
