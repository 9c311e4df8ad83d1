#include "manipcd/scene/scenario.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "manipcd/core/error.h"

namespace manipcd {

void applySceneSelfCollisionPairs(const Scene& scene, RobotModel& robot) {
  if (!scene.self_collision_pairs) return;
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [a, b] : *scene.self_collision_pairs) {
    const int ia = robot.linkIndex(a), ib = robot.linkIndex(b);
    if (ia < 0 || ib < 0)
      fail(scene.source.string(), "self_collision_pairs names unknown link '" +
                                      (ia < 0 ? a : b) + "'");
    pairs.emplace_back(std::min(ia, ib), std::max(ia, ib));
  }
  try {
    robot.setSelfCollisionPairs(std::move(pairs));
  } catch (const Error& e) {
    fail(scene.source.string(), std::string("self_collision_pairs: ") + e.what());
  }
}

Scenario loadScenario(const std::filesystem::path& scene_yaml, const ScenarioOptions& options) {
  Scene scene = loadScene(scene_yaml);
  RobotModel robot = RobotModel::loadUrdf(scene.robot_urdf, scene.robot_srdf);
  applySceneSelfCollisionPairs(scene, robot);
  std::optional<Trajectory> trajectory;
  if (options.load_trajectory) {
    const std::optional<std::filesystem::path> csv =
        options.trajectory ? options.trajectory : scene.trajectory;
    if (csv) trajectory = loadTrajectoryCsv(*csv, robot, options.clamp);
  }
  return {std::move(scene), std::move(robot), std::move(trajectory)};
}

}  // namespace manipcd
