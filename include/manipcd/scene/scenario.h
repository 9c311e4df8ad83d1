// A scenario in one call: the scene YAML, the robot it names (URDF + SRDF), the scene's
// `self_collision_pairs` applied to the robot, and the trajectory CSV (the scene's own or another).
// What the CLI does with `--scene`; library users get the same robot, self pairs included.
#pragma once

#include <filesystem>
#include <optional>

#include "manipcd/robot/robot_model.h"
#include "manipcd/robot/trajectory.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

struct ScenarioOptions {
  /// Read a trajectory: `trajectory` when set, else the scene's own (Scene::trajectory) when it
  /// names one; none when false.
  bool load_trajectory = true;
  std::optional<std::filesystem::path> trajectory;
  /// Clamp trajectory rows to the joint limits instead of refusing them (loadTrajectoryCsv).
  bool clamp = false;
};

struct Scenario {
  Scene scene;
  RobotModel robot;  ///< with the scene's self_collision_pairs applied when it has them
  std::optional<Trajectory> trajectory;
};

/// Replaces the robot's self-collision set I by the scene's `self_collision_pairs` when the scene
/// has them (link names looked up in `robot`); leaves it as it is otherwise. Throws Error naming
/// the scene file for an unknown link or a pair setSelfCollisionPairs refuses.
void applySceneSelfCollisionPairs(const Scene& scene, RobotModel& robot);

/// Loads the scene YAML, its robot (URDF + SRDF), applies the scene's self-collision override and
/// reads the trajectory as `options` say. Throws Error naming the file for any problem.
Scenario loadScenario(const std::filesystem::path& scene_yaml, const ScenarioOptions& options = {});

}  // namespace manipcd
