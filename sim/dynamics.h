// The physics replay (`manipcd run --dynamics`): the robot's joint motors track the trajectory in a
// Bullet simulation whose link–obstacle contacts come from our narrow phase.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/bullet/Dynamics/ManipulatorDynamicsWorld.h"
#include "sim/replay.h"

namespace manipcd::sim {

/// Each step(q, t) runs the physics from the previous step's time to t at the world's fixed
/// rate, with the motor targets interpolated linearly in joint space between the previous
/// commanded configuration and q (velocity target: the segment's slope). The first step puts
/// the arm at q (no motion) and only detects contacts. The outcome carries the measured joint
/// positions (q_measured), the links at their forward kinematics, the dynamic obstacles' motion
/// and the narrow phase's contacts after the last substep; deepestPenetration() covers every
/// substep. The physics does not resolve self-collision (links pass through each other), but the
/// outcome reports it: the self pairs of set I that collide at q_measured, by the Checker's own
/// test (separating axes for box pairs, as the kinematic replay), so a self-colliding step is
/// never reported free.
class DynamicsStepEngine : public StepEngine {
 public:
  DynamicsStepEngine(const RobotModel& robot, const Scene& scene,
                     const ManipulatorDynamicsWorldOptions& options = {});
  std::string describe() const override;
  StepOutcome step(std::span<const double> q, double time_s) override;

  /// The most negative contact depth seen at any substep so far (0 if none), metres.
  double deepestPenetration() const { return deepest_; }
  /// Physics steps run so far.
  long substeps() const { return substeps_; }
  ManipulatorDynamicsWorld& world() { return *world_; }

 private:
  const RobotModel& robot_;
  const Scene& scene_;
  Scene no_obstacles_;           // the self pairs' checker sees the robot alone
  std::unique_ptr<Checker> self_;
  std::unique_ptr<ManipulatorDynamicsWorld> world_;
  bool any_dynamic_ = false;
  bool started_ = false;
  double t_prev_ = 0.0;
  std::vector<double> q_prev_;
  double deepest_ = 0.0;
  long substeps_ = 0;
};

}  // namespace manipcd::sim
