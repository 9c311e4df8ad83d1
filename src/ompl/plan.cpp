#include "manipcd/ompl/plan.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/RandomNumbers.h>

#include "manipcd/core/error.h"
#include "manipcd/ompl/adapters.h"

namespace manipcd::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// Halvings of delta allowed for a start or goal that is free at the margin but closer than
// delta to an obstacle: down to 1/1024 of the first value (10 um from the default 1 cm).
constexpr int kMaxDeltaHalvings = 10;

std::string pairLabel(const Checker& checker, const PairHit& p) {
  const RobotModel& robot = checker.robot();
  const std::string link = robot.links()[p.link].name;
  if (p.obstacle >= 0) return link + " and obstacle " + checker.scene().obstacles[p.obstacle].name;
  return link + " and " + robot.links()[p.other_link].name + " (self-collision)";
}

std::vector<double> validated(const Checker& checker, const ob::RealVectorStateSpace& space,
                              std::vector<double> q, const char* what, const Request& req) {
  const RobotModel& robot = checker.robot();
  robot.checkConfiguration(q, what, 0, false);
  const ob::RealVectorBounds& b = space.getBounds();
  for (int i = 0; i < robot.numDof(); ++i)
    if (q[i] < b.low[i] || q[i] > b.high[i])
      fail(what, "joint " + robot.joints()[robot.dofJoints()[i]].name + " = " +
                     std::to_string(q[i]) + " is outside the planning range [" +
                     std::to_string(b.low[i]) + ", " + std::to_string(b.high[i]) +
                     "] of a continuous joint");
  const Result r = checker.check(q, req);
  if (r.colliding) {
    char margin[64];
    std::snprintf(margin, sizeof margin, " at margin %g m", req.margin);
    fail(what, "configuration is in collision (" + pairLabel(checker, r.pairs.at(0)) + ")" +
                   (req.margin > 0 ? margin : "") + (req.certified ? ", certified mode" : ""));
  }
  return q;
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// The swept check tests obstacles with margin + delta at the ends of every motion too, so the
// start and the goal must pass that (self pairs get only their relative growth, step 4): delta
// halved until they do.
double endpointDelta(const Checker& checker, const std::vector<double>& start, const std::vector<double>& goal,
                     const Request& req, double delta) {
  Request grown = req;
  grown.self_collision = false;
  for (int i = 0;; ++i) {
    grown.margin = req.margin + delta;
    const bool start_ok = !checker.check(start, grown).colliding;
    const bool goal_ok = !checker.check(goal, grown).colliding;
    if (start_ok && goal_ok) return delta;
    if (i == kMaxDeltaHalvings)
      fail(start_ok ? "goal" : "start",
           "configuration is free but within " + std::to_string(delta) +
               " m of a collision; the swept check cannot leave it (use a smaller margin)");
    delta *= 0.5;
  }
}

// The planner's path without repeated states, from exactly the start to exactly the goal, and
// every edge swept once more, as it will be written out (a colliding edge is refused).
template <class Validator>
void takeSolutionPath(const og::PathGeometric& path, const std::vector<double>& start, const std::vector<double>& goal,
                      int dof, Validator& motion, PlanResult& result) {
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    std::vector<double> q = toConfiguration(path.getState(i), dof);
    if (!result.path.empty() && q == result.path.back()) continue;
    result.path.push_back(std::move(q));
  }
  if (result.path.empty() || result.path.front() != start || result.path.back() != goal)
    fail("planPath", "the planner's path does not run exactly from the start to the goal");
  if (result.path.size() == 1) result.path.push_back(goal);
  for (std::size_t i = 0; i + 1 < result.path.size(); ++i) {
    result.edges.push_back(motion.sweep(result.path[i], result.path[i + 1]));
    if (result.edges.back().colliding)
      fail("planPath", "edge " + std::to_string(i) + " of the final path fails the swept check "
                       "(first colliding t = " + std::to_string(result.edges.back().first_colliding_t) +
                       "); refusing to return it");
  }
}

}  // namespace

PlanResult planPath(const Checker& checker, const std::vector<double>& start_in,
                    const std::vector<double>& goal_in, const PlanOptions& options) {
  if (!(options.time_s > 0.0) || !std::isfinite(options.time_s))
    fail("planPath", "planning time must be a positive number of seconds");
  if (options.seed && *options.seed == 0) fail("planPath", "seed must be > 0 (OMPL: 0 means random)");
  const RobotModel& robot = checker.robot();
  const int dof = robot.numDof();
  Request req = options.request;
  req.contacts = ContactMode::kNone;
  auto space = makeJointStateSpace(robot);
  const std::vector<double> start = validated(checker, *space, start_in, "start", req);
  const std::vector<double> goal = validated(checker, *space, goal_in, "goal", req);

  PlanResult result;
  SweptOptions swept = options.swept;
  double delta = swept.delta > 0.0 ? swept.delta : defaultSweptDelta(checker.scene());
  if (!std::isfinite(delta)) fail("planPath", "swept-check delta must be finite");
  delta = endpointDelta(checker, start, goal, req, delta);
  swept.delta = delta;
  result.delta = delta;

  if (options.seed) ompl::RNG::setSeed(*options.seed);
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr si = ss.getSpaceInformation();
  auto validity = std::make_shared<CheckerValidityChecker>(si, checker, req);
  auto motion = std::make_shared<SweptMotionValidator>(si, checker, req, swept);
  ss.setStateValidityChecker(validity);
  si->setMotionValidator(motion);
  ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  ob::ScopedState<> s(space), g(space);
  fromConfiguration(start, s.get());
  fromConfiguration(goal, g.get());
  ss.setStartAndGoalStates(s, g);
  ss.setup();

  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = ss.solve(options.time_s);
  result.plan_time_s = seconds(t0);
  result.solved = status == ob::PlannerStatus::EXACT_SOLUTION && ss.haveExactSolutionPath();
  if (result.solved) {
    if (options.simplify) {
      const auto t1 = std::chrono::steady_clock::now();
      ss.simplifySolution(options.time_s);
      result.simplify_time_s = seconds(t1);
    }
    takeSolutionPath(ss.getSolutionPath(), start, goal, dof, *motion, result);
  }
  result.states_checked = validity->checks();
  result.motions_checked = motion->motionsChecked();
  result.motion_configurations = motion->configurationsChecked();
  return result;
}

}  // namespace manipcd::planning
