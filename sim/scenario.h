// Finding the built-in assets and loading a scene (built-in name or file) with the robot it names.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scenario.h"
#include "manipcd/scene/scene.h"

namespace manipcd::sim {

/// The assets directory: $MANIPCD_ASSETS_DIR, else <exe>/../share/manipcd/assets (installed),
/// else the source tree's assets/ (build tree). Throws Error when none exists.
std::filesystem::path assetsDir();

/// A scene argument is a YAML path, or a built-in name: "scene1", "1", ... Default: scene1.
std::filesystem::path resolveScene(const std::string& arg);

using manipcd::applySceneSelfCollisionPairs;
using manipcd::Scenario;

/// manipcd::loadScenario of resolveScene(scene_arg), without a trajectory (the commands read
/// theirs with their own options).
Scenario loadScenario(const std::string& scene_arg);

/// For the commands that compare against references on solids (validate, bench): fails naming
/// the scene file and the first point-cloud obstacle, "...is a point cloud; <why>".
void requireSolidObstacles(const Scene& scene, const std::string& why);

}  // namespace manipcd::sim
