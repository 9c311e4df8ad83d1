// The set-up of `manipcd run` (scenario, trajectory, engine), shared by the CLI and the Python
// module's replay(), so that both replay the same steps through the same engine.
#pragma once

#include <memory>
#include <string>

#include "manipcd/collision/checker.h"
#include "sim/replay.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace manipcd::sim {

/// What `manipcd run` is asked for (its options of the same names).
struct RunSettings {
  std::string scene;              ///< scene YAML or built-in name; empty: scene1
  std::string trajectory;         ///< trajectory CSV; empty: the scene's own
  std::string engine = "bullet";  ///< bullet | checker
  /// exact | points, for either engine (the physics replay always uses the exact method)
  std::string method = methodName(Request{}.method);
  std::string backend = "auto";   ///< the Bullet engine's narrow phase: cpu | gpu | auto
  bool dynamics = false;          ///< physics replay (Bullet engine only)
  double rate_hz = 0.0;           ///< resampling rate; 0: the waypoints as they are
  double waypoint_dt_s = 0.1;     ///< seconds between waypoints without a time column
  bool clamp = false;             ///< clamp joints outside their limits instead of failing
};

/// A replay ready to run. The engine refers into `world` (and `checker`), so it is held by
/// pointer and never moved.
struct PreparedRun {
  Scenario world;
  std::string trajectory_file;
  Trajectory trajectory;             ///< resampled
  std::unique_ptr<Checker> checker;  ///< the checker engine's
  std::unique_ptr<StepEngine> engine;
};

/// The --backend option of run and check: "cpu", "gpu" or "auto"; anything else fails with
/// "--backend: 'x' is not cpu, gpu or auto".
Backend parseBackendName(const std::string& name);

/// Validates the settings (Error naming the CLI option, e.g. "--engine: 'x' is not checker or
/// bullet"), loads the scenario and trajectory, resamples it and builds the engine. The one-line
/// warning of a GPU backend that falls back to the CPU goes to *warning.
std::unique_ptr<PreparedRun> prepareRun(const RunSettings& settings, std::string* warning);

}  // namespace manipcd::sim
