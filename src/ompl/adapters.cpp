#include "manipcd/ompl/adapters.h"

#include <cmath>
#include <numbers>
#include <string>

#include "manipcd/core/error.h"

namespace manipcd::planning {

namespace ob = ompl::base;

std::shared_ptr<ob::RealVectorStateSpace> makeJointStateSpace(const RobotModel& robot) {
  const int dof = robot.numDof();
  if (dof <= 0) fail(robot.urdfPath().string(), "robot has no movable joint to plan for");
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
  for (int i = 0; i < dof; ++i) {
    const Joint& j = robot.joints()[robot.dofJoints()[i]];
    const double lo = std::isfinite(j.lower) ? j.lower : -std::numbers::pi;
    const double hi = std::isfinite(j.upper) ? j.upper : std::numbers::pi;
    if (!(lo < hi))
      fail(robot.urdfPath().string(), "joint " + j.name + " has an empty range to plan in");
    bounds.setLow(static_cast<unsigned>(i), lo);
    bounds.setHigh(static_cast<unsigned>(i), hi);
    space->setDimensionName(static_cast<unsigned>(i), j.name);
  }
  space->setBounds(bounds);
  return space;
}

std::vector<double> toConfiguration(const ob::State* state, int dof) {
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return std::vector<double>(s->values, s->values + dof);
}

void fromConfiguration(const std::vector<double>& q, ob::State* state) {
  auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  for (std::size_t i = 0; i < q.size(); ++i) s->values[i] = q[i];
}

CheckerValidityChecker::CheckerValidityChecker(const ob::SpaceInformationPtr& si,
                                               const Checker& checker, const Request& request)
    : ob::StateValidityChecker(si),
      checker_(checker),
      request_(request),
      dof_(checker.robot().numDof()) {
  request_.contacts = ContactMode::kNone;
}

bool CheckerValidityChecker::isValid(const ob::State* state) const {
  ++checks_;
  if (!si_->satisfiesBounds(state)) return false;
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  return !checker_.check(std::span<const double>(s->values, static_cast<std::size_t>(dof_)),
                         request_)
              .colliding;
}

SweptMotionValidator::SweptMotionValidator(const ob::SpaceInformationPtr& si,
                                           const Checker& checker, const Request& request,
                                           const SweptOptions& options)
    : ob::MotionValidator(si),
      checker_(checker),
      request_(request),
      options_(options),
      dof_(checker.robot().numDof()) {
  request_.contacts = ContactMode::kNone;
  // One delta for the validator's lifetime, so that every motion is judged alike.
  if (!(options_.delta > 0.0)) options_.delta = defaultSweptDelta(checker.scene());
}

SweptResult SweptMotionValidator::sweep(const std::vector<double>& q_a,
                                        const std::vector<double>& q_b) const {
  const SweptResult r = manipcd::checkMotion(checker_, q_a, q_b, request_, options_);
  ++motions_;
  configurations_ += r.configurations_checked;
  return r;
}

bool SweptMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const bool ok = !sweep(toConfiguration(s1, dof_), toConfiguration(s2, dof_)).colliding;
  if (ok) ++valid_;
  else ++invalid_;
  return ok;
}

bool SweptMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                       std::pair<ob::State*, double>& lastValid) const {
  const SweptResult r = sweep(toConfiguration(s1, dof_), toConfiguration(s2, dof_));
  if (!r.colliding) {
    ++valid_;
    return true;
  }
  ++invalid_;
  lastValid.second = r.last_free_t;
  if (lastValid.first != nullptr)
    si_->getStateSpace()->interpolate(s1, s2, r.last_free_t, lastValid.first);
  return false;
}

}  // namespace manipcd::planning
