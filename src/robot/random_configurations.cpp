#include <cmath>
#include <random>

#include "manipcd/robot/robot_model.h"

namespace manipcd {

std::vector<double> randomConfigurations(const RobotModel& robot, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uniform_real_distribution<double>> joint;
  for (int j : robot.dofJoints()) {
    const Joint& J = robot.joints()[static_cast<std::size_t>(j)];
    const bool bounded = std::isfinite(J.lower) && std::isfinite(J.upper);
    joint.emplace_back(bounded ? J.lower : -M_PI, bounded ? J.upper : M_PI);
  }
  std::vector<double> q;
  q.reserve(n * joint.size());
  for (std::size_t i = 0; i < n; ++i)
    for (auto& u : joint) q.push_back(u(rng));
  return q;
}

}  // namespace manipcd
