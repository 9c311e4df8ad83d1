// Finding the built-in assets and loading a scene with the robot it names.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::sim {

/// The assets directory: $MANIPCD_ASSETS_DIR, else <exe>/../share/manipcd/assets (installed),
/// else the source tree's assets/ (build tree). Throws Error when none exists.
std::filesystem::path assetsDir();

/// A scene argument is a YAML path, or a built-in name: "scene1", "1", ... Default: scene1.
std::filesystem::path resolveScene(const std::string& arg);

struct Scenario {
  Scene scene;
  RobotModel robot;
};

/// Replaces the robot's self-collision set I by the scene's `self_collision_pairs` when the scene
/// has them (link names looked up in `robot`); leaves it as it is otherwise. Throws Error naming
/// the scene file for an unknown link or a pair setSelfCollisionPairs refuses.
void applySceneSelfCollisionPairs(const Scene& scene, RobotModel& robot);

/// Loads the scene and its robot, applying the scene's self-collision override.
Scenario loadScenario(const std::string& scene_arg);

}  // namespace manipcd::sim
