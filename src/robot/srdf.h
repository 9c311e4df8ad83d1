// The SRDF's <disable_collisions> pairs: which link pairs leave the self-collision set I.
#pragma once

#include <filesystem>
#include <set>
#include <utility>

#include "manipcd/robot/robot_model.h"

namespace manipcd::robot {

/// The (lower, higher) link index pairs that `srdf` disables for `robot`; an unknown link is an
/// error naming the SRDF row, the robot and its URDF file (`urdf`).
std::set<std::pair<int, int>> readSrdfDisabledPairs(const std::filesystem::path& srdf,
                                                    const RobotModel& robot,
                                                    const std::filesystem::path& urdf);

}  // namespace manipcd::robot
