// The planning problem of the OMPL tests, in scene 2: the arm reaching out at shoulder height on
// the left (start) and on the right (goal); the straight swing about j1 between them runs through
// the middle level of the front shelf.
#pragma once

#include <vector>

namespace manipcd::test {

inline std::vector<double> planStart() { return {1.5, 0.8, 1.5, 0.0, 0.0, 0.0}; }
inline std::vector<double> planGoal() { return {-1.5, 0.8, 1.5, 0.0, 0.0, 0.0}; }
/// Facing the shelf on the way: in collision with it.
inline std::vector<double> planCollidingGoal() { return {0.0, 0.8, 1.5, 0.0, 0.0, 0.0}; }

}  // namespace manipcd::test
