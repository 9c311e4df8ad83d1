// Built-in scenes and random configurations for tests.
#pragma once

#include <string>
#include <vector>

#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"
#include "util/random_geometry.h"

namespace manipcd::test {

struct LoadedScenario {
  Scene scene;
  RobotModel robot;
};

/// Loads assets/scenes/<name>.yaml and its robot (cached: scenes are immutable in tests).
const LoadedScenario& loadBuiltinScenario(const std::string& name);

/// Uniform within the joint limits.
std::vector<double> randomConfiguration(const RobotModel& robot, Random& rng);

}  // namespace manipcd::test
