#include "sim/dynamics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "manipcd/robot/kinematics.h"

namespace manipcd::sim {

DynamicsStepEngine::DynamicsStepEngine(const RobotModel& robot, const Scene& scene,
                                       const ManipulatorDynamicsWorldOptions& options)
    : robot_(robot),
      scene_(scene),
      world_(std::make_unique<ManipulatorDynamicsWorld>(robot, scene, options)) {
  for (const Obstacle& ob : scene.obstacles) any_dynamic_ |= ob.mass.has_value();
  no_obstacles_.name = scene.name;
  self_ = std::make_unique<Checker>(robot, no_obstacles_);
}

std::string DynamicsStepEngine::describe() const {
  const ManipulatorDynamicsWorldOptions& o = world_->options();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "bullet dynamics (btMultiBody with joint motors <= %g N m, %g Hz, gravity %g "
                "m/s^2; link-obstacle contacts from our narrow phase; self-collision reported, "
                "not resolved)",
                o.max_joint_torque, 1.0 / o.time_step, o.gravity_z);
  return buf;
}

StepOutcome DynamicsStepEngine::step(std::span<const double> q, double time_s) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const double dt = world_->options().time_step;
  auto track = [&] {
    for (const Contact& c : world_->contacts()) deepest_ = std::min(deepest_, c.depth);
  };
  if (!started_) {
    world_->resetConfiguration(q);
    world_->detectCollisions();
    track();
    started_ = true;
  } else {
    const double span_s = time_s - t_prev_;
    const long n = std::max(1L, std::lround(span_s / dt));
    std::vector<double> target(q.size()), qd(q.size());
    for (std::size_t j = 0; j < q.size(); ++j)
      qd[j] = span_s > 0.0 ? (q[j] - q_prev_[j]) / span_s : 0.0;
    for (long k = 1; k <= n; ++k) {
      const double a = double(k) / double(n);
      for (std::size_t j = 0; j < q.size(); ++j) target[j] = (1.0 - a) * q_prev_[j] + a * q[j];
      world_->setJointTargets(target, qd);
      world_->stepSimulation();
      ++substeps_;
      track();
    }
  }
  t_prev_ = time_s;
  q_prev_.assign(q.begin(), q.end());

  StepOutcome out;
  out.q_measured = world_->jointPositions();
  out.X_WL = forwardKinematics(robot_, out.q_measured);
  out.result.pairs = world_->collidingPairs();
  out.result.contacts = world_->contacts();
  Request self_only;
  self_only.contacts = ContactMode::kPerPair;  // every colliding self pair, not just the first
  for (const PairHit& p : self_->check(out.q_measured, self_only).pairs)
    if (p.other_link >= 0) out.result.pairs.push_back(p);
  out.result.colliding = !out.result.pairs.empty();
  if (any_dynamic_)
    for (std::size_t o = 0; o < scene_.obstacles.size(); ++o)
      out.obstacle_poses.push_back(world_->obstacleMotion(static_cast<int>(o)));
  out.check_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  return out;
}

}  // namespace manipcd::sim
