// Links the installed manipcd::manipcd and manipcd::ompl: loads an installed scene and its robot,
// checks two configurations and builds OMPL's joint space. Prints one line the install test reads.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/ompl/adapters.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer <installed assets directory>\n");
    return 2;
  }
  try {
    const std::filesystem::path assets = argv[1];
    const manipcd::RobotModel robot = manipcd::RobotModel::loadUrdf(
        assets / "robots/rv2fq/rv2fq.urdf", assets / "robots/rv2fq/rv2fq.srdf");
    const manipcd::Scene scene = manipcd::loadScene(assets / "scenes/scene1.yaml");
    const manipcd::Checker checker(robot, scene);
    std::vector<double> q(robot.numDof(), 0.0);
    const bool home = checker.check(q).colliding;
    const auto space = manipcd::planning::makeJointStateSpace(robot);
    std::printf("consumer: %d dof, %zu obstacles, home colliding %d, OMPL space dimension %u\n",
                robot.numDof(), scene.obstacles.size(), home ? 1 : 0, space->getDimension());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
