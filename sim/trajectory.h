// The CLI's name for the library's trajectory CSV reader (include/manipcd/robot/trajectory.h).
#pragma once

#include "manipcd/robot/trajectory.h"

namespace manipcd::sim {
using manipcd::loadTrajectoryCsv;
using manipcd::Trajectory;
}  // namespace manipcd::sim
