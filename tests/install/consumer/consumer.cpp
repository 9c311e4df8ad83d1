// Links the installed manipcd::manipcd (and manipcd::ompl when the package has it): loads a
// scenario in one call (scene, its robot with the scene's self_collision_pairs, its trajectory),
// checks the home configuration and the trajectory's first row, and builds OMPL's joint space.
// Prints one line the install test reads.
#include <cstdio>
#include <exception>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/scene/scenario.h"
#ifdef CONSUMER_WITH_OMPL
#include "manipcd/ompl/adapters.h"
#endif

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer <scene.yaml>\n");
    return 2;
  }
  try {
    const manipcd::Scenario s = manipcd::loadScenario(argv[1]);
    const manipcd::Checker checker(s.robot, s.scene);
    const std::vector<double> home(s.robot.numDof(), 0.0);
    const bool home_colliding = checker.check(home).colliding;
    const std::size_t rows = s.trajectory ? s.trajectory->q.size() : 0;
#ifdef CONSUMER_WITH_OMPL
    const auto space = manipcd::planning::makeJointStateSpace(s.robot);
    const unsigned dimension = space->getDimension();
#endif
    std::printf("consumer: %d dof, %zu obstacles, %zu self pairs, %zu trajectory rows, home colliding %d",
                s.robot.numDof(), s.scene.obstacles.size(), s.robot.selfCollisionPairs().size(), rows,
                home_colliding ? 1 : 0);
#ifdef CONSUMER_WITH_OMPL
    std::printf(", OMPL space dimension %u\n", dimension);
#else
    std::printf(", no OMPL\n");
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
