// Joint trajectories and configuration lists as CSV.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "manipcd/robot/robot_model.h"

namespace manipcd {

/// Rows of configurations in the robot's dof order (radians / metres).
struct Trajectory {
  std::filesystem::path source;
  std::vector<std::vector<double>> q;
  std::vector<double> time;  ///< seconds, when the file has a `time` column; else empty
  std::vector<int> line;     ///< the file line of each row, for messages
};

/// Reads a CSV whose header names the robot's joints (any order, every actuated joint once) and
/// optionally `time`. A joint column named `j1[deg]` or `j1_deg`, or a first comment line
/// `# units: deg`, means degrees. Blank lines and lines starting with '#' are skipped. Each row is
/// validated with RobotModel::checkConfiguration (clamping when `clamp`). Throws Error naming
/// the file and line for any problem; an empty file or one without rows is an error.
Trajectory loadTrajectoryCsv(const std::filesystem::path& csv, const RobotModel& robot, bool clamp);

}  // namespace manipcd
