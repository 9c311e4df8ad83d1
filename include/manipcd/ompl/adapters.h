// OMPL (1.5, Debian libompl-dev) adapters: the robot's joint space as an OMPL state space, the
// Checker as a state validity checker, and the swept check as a motion validator, so that any
// OMPL geometric planner plans with manipcd's collision model and its motion guarantee.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"
#include "manipcd/robot/robot_model.h"

namespace manipcd::planning {

/// R^numDof() with the robot's joint limits as bounds (radians / metres), dimensions named after
/// the joints, in RobotModel::dofJoints() order. A continuous joint (infinite limits) is bounded
/// to [-pi, pi]: straight motions in joint space do not wrap around. Throws Error for a robot
/// without degrees of freedom or with a joint whose range is empty.
std::shared_ptr<ompl::base::RealVectorStateSpace> makeJointStateSpace(const RobotModel& robot);

/// The joint values of an OMPL state of that space.
std::vector<double> toConfiguration(const ompl::base::State* state, int dof);
/// Writes q (size dof) into an OMPL state of that space.
void fromConfiguration(const std::vector<double>& q, ompl::base::State* state);

/// A state is valid when it lies within the space's bounds and Checker::check(q, request) finds
/// no collision (plain or certified, with request.margin; contacts are not computed). Beside a
/// SweptMotionValidator with the same request, a valid state closer than delta to an obstacle
/// is no valid motion endpoint (the swept check grows links by delta there too); the planner
/// only loses such samples, since a tree state is added only once a motion to it passed. The
/// checker must outlive this object. Thread-safe (Checker::check is).
class CheckerValidityChecker : public ompl::base::StateValidityChecker {
 public:
  CheckerValidityChecker(const ompl::base::SpaceInformationPtr& si, const Checker& checker,
                         const Request& request);
  bool isValid(const ompl::base::State* state) const override;
  /// States checked so far.
  std::uint64_t checks() const { return checks_.load(); }

 private:
  const Checker& checker_;
  Request request_;
  int dof_;
  mutable std::atomic<std::uint64_t> checks_{0};
};

/// checkMotion(s1, s2) is checkMotion (include/manipcd/collision/swept.h) on the straight
/// motion s1 -> s2 with `request` (margin = the clearance the motion guarantees, certified or
/// not) and `options` (delta): true means the motion is free at every configuration on it.
/// OMPL interpolates RealVectorStateSpace states linearly, which is the motion the bound covers.
/// The variant with lastValid reports, on failure, the last parameter t (and, when lastValid.first
/// is not null, the state) up to which the motion is proven free (SweptResult::last_free_t), as
/// OMPL's planners expect of it. Thread-safe; the checker must outlive this object.
class SweptMotionValidator : public ompl::base::MotionValidator {
 public:
  SweptMotionValidator(const ompl::base::SpaceInformationPtr& si, const Checker& checker,
                       const Request& request, const SweptOptions& options);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override;

  /// The swept check of one motion, as this validator runs it.
  SweptResult sweep(const std::vector<double>& q_a, const std::vector<double>& q_b) const;
  /// Configurations checked by all motions so far.
  std::uint64_t configurationsChecked() const { return configurations_.load(); }
  std::uint64_t motionsChecked() const { return motions_.load(); }

 private:
  const Checker& checker_;
  Request request_;
  SweptOptions options_;
  int dof_;
  mutable std::atomic<std::uint64_t> configurations_{0};
  mutable std::atomic<std::uint64_t> motions_{0};
};

}  // namespace manipcd::planning
