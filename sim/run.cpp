#include "sim/run.h"

#include <cmath>

#include "manipcd/core/error.h"
#include "sim/dynamics.h"

namespace manipcd::sim {

Backend parseBackendName(const std::string& name) {
  if (name == "cpu") return Backend::kCpu;
  if (name == "gpu") return Backend::kGpu;
  if (name == "auto") return Backend::kAuto;
  fail("--backend", "'" + name + "' is not cpu, gpu or auto");
}

std::unique_ptr<PreparedRun> prepareRun(const RunSettings& o, std::string* warning) {
  // NaN and infinity fail too (a NaN rate passed `< 0` and replayed the waypoints as if 0).
  if (!(o.rate_hz >= 0.0 && std::isfinite(o.rate_hz)))
    fail("--rate", "must be a finite rate > 0 (or 0 for the waypoints as they are)");
  if (!(o.waypoint_dt_s > 0.0 && std::isfinite(o.waypoint_dt_s)))
    fail("--waypoint-dt", "must be a finite time > 0");
  const Backend requested = parseBackendName(o.backend);
  if (o.engine != "checker" && o.engine != "bullet")
    fail("--engine", "'" + o.engine + "' is not checker or bullet");
  if (o.dynamics && o.engine != "bullet")
    fail("--dynamics", "the physics replay runs in Bullet; drop --engine checker");
  const Method method = parseMethod(o.method);

  auto run = std::unique_ptr<PreparedRun>(
      new PreparedRun{loadScenario(o.scene), o.trajectory, {}, {}, {}});
  const Scenario& world = run->world;
  if (run->trajectory_file.empty()) {
    if (!world.scene.trajectory)
      fail(world.scene.source.string(), "scene names no trajectory; pass --trajectory");
    run->trajectory_file = world.scene.trajectory->string();
  }
  const Trajectory waypoints = loadTrajectoryCsv(run->trajectory_file, world.robot, o.clamp);
  run->trajectory = resampleTrajectory(waypoints, o.rate_hz, o.waypoint_dt_s);
  if (o.dynamics) {
    run->engine = std::make_unique<DynamicsStepEngine>(world.robot, world.scene);
  } else if (o.engine == "checker") {
    run->checker = std::make_unique<Checker>(world.robot, world.scene);
    run->engine = std::make_unique<CheckerStepEngine>(*run->checker,
                                                      CheckerStepEngine::defaultRequest(method));
  } else {
    std::string why;
    const Backend backend = resolveBackend(requested, &why);
    if (warning) *warning = why;
    run->engine = std::make_unique<BulletStepEngine>(world.robot, world.scene, backend, method);
  }
  return run;
}

}  // namespace manipcd::sim
