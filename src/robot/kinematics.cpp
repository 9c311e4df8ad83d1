// Forward kinematics and the paper's model matrices (eq. 8), in two independent formulations.
#include "manipcd/robot/kinematics.h"

#include <string>

#include "manipcd/core/error.h"

namespace manipcd {
namespace {

void checkSize(const RobotModel& robot, std::span<const double> q, const char* function) {
  if (static_cast<int>(q.size()) != robot.numDof()) {
    fail(function, "q has " + std::to_string(q.size()) + " values but robot '" + robot.name() +
                       "' has " + std::to_string(robot.numDof()) + " degrees of freedom");
  }
}

double jointValue(const Joint& joint, std::span<const double> q) {
  return joint.dof >= 0 ? q[joint.dof] : 0.0;
}

/// The joint's own motion in its frame J: R_i(q_i) or a translation along the axis (eq. 8).
Iso3 jointMotion(const Joint& joint, double q) {
  switch (joint.type) {
    case JointType::kRevolute:
      return Iso3(Eigen::AngleAxisd(q, joint.axis_J));
    case JointType::kPrismatic:
      return Iso3(Eigen::Translation3d(q * joint.axis_J));
    case JointType::kFixed:
      break;
  }
  return Iso3::Identity();
}

std::vector<Iso3> poses(const RobotModel& robot, std::span<const double> q, const Iso3& X_WB,
                        bool zero) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  std::vector<Iso3> X_WL(links.size(), X_WB);
  // Links are stored parents first, so one forward pass suffices.
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].parent_joint < 0) continue;
    const Joint& joint = joints[links[i].parent_joint];
    const double value = zero ? 0.0 : jointValue(joint, q);
    X_WL[i] = X_WL[joint.parent_link] * joint.X_PJ * jointMotion(joint, value);
  }
  return X_WL;
}

}  // namespace

std::vector<Iso3> forwardKinematics(const RobotModel& robot, std::span<const double> q,
                                    const Iso3& X_WB) {
  checkSize(robot, q, "forwardKinematics");
  return poses(robot, q, X_WB, false);
}

std::vector<Iso3> modelMatrices(const RobotModel& robot, std::span<const double> q,
                                const Iso3& X_WB) {
  checkSize(robot, q, "modelMatrices");
  std::vector<Iso3> M = poses(robot, q, X_WB, false);
  const std::vector<Iso3> X_WL0 = poses(robot, q, X_WB, true);
  for (std::size_t i = 0; i < M.size(); ++i) M[i] = M[i] * X_WL0[i].inverse();
  return M;
}

std::vector<Iso3> modelMatricesProductForm(const RobotModel& robot, std::span<const double> q,
                                           const Iso3& X_WB) {
  checkSize(robot, q, "modelMatricesProductForm");
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  // Per link, along the chain of movable joints from the root (T_{i-1,i} are zero-pose
  // transforms between consecutive movable joint frames, the first one from the world):
  //   left  = T_{0,1} R_1(q_1) T_{1,2} R_2(q_2) ... T_{k-1,k} R_k(q_k)
  //   chain = T_{0,1} T_{1,2} ... T_{k-1,k}, so that M_k = left * chain^-1 is eq. 8 with
  //   T_{k-1,k}^-1 ... T_{0,1}^-1 = chain^-1;
  //   pending = the zero-pose transform from joint k's frame to the link (fixed joints).
  struct Chain {
    Iso3 left = Iso3::Identity(), chain = Iso3::Identity(), pending = Iso3::Identity();
  };
  std::vector<Chain> c(links.size());
  std::vector<Iso3> M(links.size(), Iso3::Identity());
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].parent_joint < 0) {
      c[i].pending = X_WB;
      continue;
    }
    const Joint& joint = joints[links[i].parent_joint];
    const Chain& parent = c[joint.parent_link];
    const Iso3 T = parent.pending * joint.X_PJ;
    if (joint.type == JointType::kFixed) {
      c[i] = {parent.left, parent.chain, T};
    } else {
      c[i] = {parent.left * T * jointMotion(joint, jointValue(joint, q)), parent.chain * T,
              Iso3::Identity()};
    }
    M[i] = c[i].left * c[i].chain.inverse();
  }
  return M;
}

}  // namespace manipcd
