// Private small dense LP solver behind method 1 and Polyhedron::validate.
#pragma once

#include <Eigen/Core>

#include "manipcd/core/types.h"

namespace manipcd::detail {

/// Outcome of max c^T w s.t. E w = f, w >= 0 (E has at most 4 rows).
struct StandardLpResult {
  enum class Status { kOptimal, kInfeasible, kUnbounded };
  Status status = Status::kInfeasible;
  VecX w;                                        ///< primal solution (n entries), >= 0
  Eigen::Vector4d pi = Eigen::Vector4d::Zero();  ///< simplex multipliers: E^T pi >= c at optimum
  double objective = 0.0;                        ///< c^T w
  int iterations = 0;
};

/// Two-phase revised simplex with Bland's rule; the basis (at most 4x4) is LU-factored afresh from
/// E at every iteration, so no round-off accumulates across pivots. Throws Error naming `source`
/// only if the iteration cap is hit, which Bland's rule rules out in exact arithmetic.
StandardLpResult solveStandardLp(const Eigen::Ref<const Eigen::MatrixXd>& E,
                                 const Eigen::Ref<const VecX>& f, const Eigen::Ref<const VecX>& c,
                                 const char* source);

}  // namespace manipcd::detail
