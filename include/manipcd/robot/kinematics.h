// Forward kinematics (paper section II and eq. 6-8).
#pragma once

#include <span>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/robot/robot_model.h"

namespace manipcd {

/// World pose X_WL of every link for configuration q (radians / metres, size numDof()). The robot
/// base (root link) sits at X_WB. No limit checks here: callers validate q at their boundary.
std::vector<Iso3> forwardKinematics(const RobotModel& robot, std::span<const double> q,
                                    const Iso3& X_WB = Iso3::Identity());

/// Paper eq. 8: the model matrix of each link, M_k(q) = X_WL_k(q) * X_WL_k(0)^-1, which moves a
/// point given in the world at the zero configuration to where it is at q.
std::vector<Iso3> modelMatrices(const RobotModel& robot, std::span<const double> q,
                                const Iso3& X_WB = Iso3::Identity());

/// Paper eq. 8 evaluated literally as the product T01 R1 T12 R2 ... Rk ... T12^-1 T01^-1 of joint
/// rotations about their zero-pose world axes (an independent formulation, used by tests).
/// T_{i-1,i} is the zero-pose transform between consecutive movable joint frames along the chain
/// to link k (fixed joints folded in, T_{0,1} starting at the world), R_i(q_i) the rotation about
/// (or, for prismatic joints, the translation along) joint i's axis. The root link's M is I.
std::vector<Iso3> modelMatricesProductForm(const RobotModel& robot, std::span<const double> q,
                                           const Iso3& X_WB = Iso3::Identity());

}  // namespace manipcd
