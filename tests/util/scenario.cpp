#include "util/scenario.h"

#include <map>
#include <mutex>

#include "sim/scenario.h"

namespace manipcd::test {

const LoadedScenario& loadBuiltinScenario(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, LoadedScenario> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it == cache.end()) {
    sim::Scenario s = sim::loadScenario(std::string(MANIPCD_TEST_ASSETS_DIR) + "/scenes/" + name +
                                        ".yaml");
    it = cache.emplace(name, LoadedScenario{std::move(s.scene), std::move(s.robot)}).first;
  }
  return it->second;
}

std::vector<double> randomConfiguration(const RobotModel& robot, Random& rng) {
  std::vector<double> q;
  for (int j : robot.dofJoints()) {
    const Joint& joint = robot.joints()[j];
    q.push_back(rng.uniform(joint.lower, joint.upper));
  }
  return q;
}

}  // namespace manipcd::test
