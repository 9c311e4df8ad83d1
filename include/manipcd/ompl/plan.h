// Planning a collision-free joint-space path with OMPL's RRTConnect through the adapters of
// manipcd/ompl/adapters.h, with every edge of the result checked again by the swept check.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/collision/swept.h"

namespace manipcd::planning {

struct PlanOptions {
  /// margin: the clearance every configuration of the path keeps (metres); certified: against
  /// the exact geometry. method must be kPoints for certified; contacts are ignored.
  Request request;
  /// delta of the swept check (<= 0: defaultSweptDelta). It is halved (at most 10 times) while
  /// the start or the goal is free at margin but has an obstacle within margin + delta.
  SweptOptions swept;
  double time_s = 5.0;  ///< planning time limit (RRTConnect); simplification gets as much again
  /// OMPL's global random seed (ompl::RNG::setSeed; > 0). OMPL allows it to be set once per
  /// process before sampling starts: later calls with another seed are not deterministic.
  std::optional<std::uint32_t> seed;
  bool simplify = true;  ///< shortcutting and smoothing (PathSimplifier) of the found path
};

struct PlanResult {
  bool solved = false;  ///< false: no path within time_s (an exact one; approximate ones are not kept)
  /// Waypoints from start to goal (start and goal exactly as given); consecutive duplicates
  /// removed. Every straight edge between consecutive waypoints passed the swept check.
  std::vector<std::vector<double>> path;
  std::vector<SweptResult> edges;  ///< the final swept check of each edge (path.size() - 1)
  double delta = 0.0;              ///< the swept check's delta after any reduction
  double plan_time_s = 0.0, simplify_time_s = 0.0;
  std::uint64_t states_checked = 0;          ///< by the validity checker
  std::uint64_t motions_checked = 0;         ///< by the motion validator
  std::uint64_t motion_configurations = 0;   ///< checked by the motion validator in all
};

/// Plans from `start` to `goal` (radians / metres, numDof() each). Throws Error (one line, naming
/// "start" or "goal") when either has the wrong size, a non-finite value, a value outside the
/// joint limits (or outside [-pi, pi] for a continuous joint), or collides at request.margin
/// (naming the colliding pair), and for options out of range. Returns solved = false when no
/// path was found in time. Throws Error if an edge of the final path fails the swept check
/// (which would be a bug: the planner only keeps edges that passed it).
PlanResult planPath(const Checker& checker, const std::vector<double>& start,
                    const std::vector<double>& goal, const PlanOptions& options = {});

}  // namespace manipcd::planning
