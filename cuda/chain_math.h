// Host/device math on plain structs (layer 1 of style section 4): the robot flattened into a joint
// chain, forward kinematics, link boxes and the box-box separating-axis test. No CUDA types and no
// Eigen, so the same code runs in kernels and in CPU-side unit tests against forwardKinematics.
#pragma once

#include <cmath>
#include <cstdint>

#include "collision/point_box_kernel.h"

namespace manipcd::gpu::detail {

// Fixed capacities keep ChainModel a flat struct that is copied to the device in one go. A 6-axis
// arm uses 8 links and 6 boxes; the limits leave room for a gripper. kMaxLinks sets the FK
// phase's stack (96 B per link and thread).
inline constexpr int kMaxLinks = 16;
inline constexpr int kMaxDof = 16;
inline constexpr int kMaxBoxes = 16;
inline constexpr int kMaxPairs = 128;

/// Rigid transform, rotation row-major: p_A = R * p_B + t for X_AB.
struct Pose {
  double R[9];
  double t[3];
};

enum ChainJointType : int { kChainFixed = 0, kChainRevolute = 1, kChainPrismatic = 2 };

/// One link of the chain, in parent-before-child order: X_WL(child) = X_WL(parent) X_PJ M(q_dof).
struct ChainStep {
  int parent = -1;  ///< step index of the parent link; -1: parent is the base (X_WB)
  int type = kChainFixed;
  int dof = -1;
  Pose X_PJ;
  double axis_J[3];
};

/// Everything static about the robot that a configuration check needs.
struct ChainModel {
  int num_steps = 0;  ///< links, in RobotModel order (step i is link i)
  int num_dof = 0;
  int num_boxes = 0;  ///< collision links (RobotModel::collisionLinks order = box slot)
  int num_pairs = 0;  ///< self-collision set I, as box slots
  Pose X_WB;
  ChainStep steps[kMaxLinks];
  int box_link[kMaxBoxes];
  Pose X_LB[kMaxBoxes];  ///< box frame in its link frame
  double half[kMaxBoxes][3];
  int pair_a[kMaxPairs];
  int pair_b[kMaxPairs];
};

MANIPCD_HD inline Pose identityPose() {
  Pose p{};
  p.R[0] = p.R[4] = p.R[8] = 1.0;
  return p;
}

MANIPCD_HD inline Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      c.R[3 * i + j] = a.R[3 * i] * b.R[j] + a.R[3 * i + 1] * b.R[3 + j] + a.R[3 * i + 2] * b.R[6 + j];
    c.t[i] = a.R[3 * i] * b.t[0] + a.R[3 * i + 1] * b.t[1] + a.R[3 * i + 2] * b.t[2] + a.t[i];
  }
  return c;
}

/// The joint's own motion M(q) in its frame J: rotation about axis_J (Rodrigues) or translation.
MANIPCD_HD inline Pose jointMotion(int type, const double axis[3], double q) {
  Pose m = identityPose();
  if (type == kChainRevolute) {
    double s, c;
#if defined(__CUDA_ARCH__)
    sincos(q, &s, &c);
#else
    s = std::sin(q);
    c = std::cos(q);
#endif
    const double x = axis[0], y = axis[1], z = axis[2], v = 1.0 - c;
    m.R[0] = c + x * x * v;     m.R[1] = x * y * v - z * s; m.R[2] = x * z * v + y * s;
    m.R[3] = y * x * v + z * s; m.R[4] = c + y * y * v;     m.R[5] = y * z * v - x * s;
    m.R[6] = z * x * v - y * s; m.R[7] = z * y * v + x * s; m.R[8] = c + z * z * v;
  } else if (type == kChainPrismatic) {
    for (int k = 0; k < 3; ++k) m.t[k] = axis[k] * q;
  }
  return m;
}

/// Forward kinematics: X_WL[i] for every link. q has model.num_dof entries (radians / metres).
MANIPCD_HD inline void forwardChain(const ChainModel& model, const double* q, Pose* X_WL) {
  for (int i = 0; i < model.num_steps; ++i) {
    const ChainStep& s = model.steps[i];
    const Pose& X_WP = s.parent < 0 ? model.X_WB : X_WL[s.parent];
    const double qi = s.dof >= 0 ? q[s.dof] : 0.0;
    X_WL[i] = compose(compose(X_WP, s.X_PJ), jointMotion(s.type, s.axis_J, qi));
  }
}

/// The two halves of forwardChain, for a warp: each lane computes one step's own transform
/// X_PJ M(q) (the sincos, in parallel), then one lane chains them in place, parents first.
/// Joint values may arrive as float (half the bytes over PCIe): QT is double or float, widened
/// exactly to double here, so a float batch is decided as the doubles of its values.
template <typename QT>
MANIPCD_HD inline Pose localStepPose(const ChainModel& model, int i, const QT* q) {
  const ChainStep& s = model.steps[i];
  return compose(s.X_PJ, jointMotion(s.type, s.axis_J, s.dof >= 0 ? static_cast<double>(q[s.dof]) : 0.0));
}

MANIPCD_HD inline void chainLocalPoses(const ChainModel& model, Pose* X) {
  for (int i = 0; i < model.num_steps; ++i) {
    const int p = model.steps[i].parent;
    X[i] = compose(p < 0 ? model.X_WB : X[p], X[i]);
  }
}

/// Box `slot` in the world, grown by `margin` on every face (raw::BoxW: axis[k] = k-th column).
MANIPCD_HD inline raw::BoxW<double> worldBox(const ChainModel& model, int slot, const Pose& X_WL,
                                             double margin) {
  const Pose X = compose(X_WL, model.X_LB[slot]);
  raw::BoxW<double> b;
  for (int k = 0; k < 3; ++k) {
    b.c[k] = X.t[k];
    for (int j = 0; j < 3; ++j) b.axis[k][j] = X.R[3 * j + k];
    b.h[k] = model.half[slot][k] + margin;
  }
  return b;
}

template <typename To, typename From>
MANIPCD_HD inline raw::BoxW<To> castBox(const raw::BoxW<From>& b) {
  raw::BoxW<To> o;
  for (int k = 0; k < 3; ++k) {
    o.c[k] = static_cast<To>(b.c[k]);
    o.h[k] = static_cast<To>(b.h[k]);
    for (int j = 0; j < 3; ++j) o.axis[k][j] = static_cast<To>(b.axis[k][j]);
  }
  return o;
}

/// The GPU's form of a box: row k is axis_k / h_k with w = -(axis_k . c) / h_k in the fourth
/// entry, so u_k / h_k = row_k . (p, 1) takes 3 fused multiply-adds and the inside test becomes
/// max_k |u_k / h_k| <= 1 (two max and no predicate work per point). Needs h_k > 0. (Kept here,
/// beside raw::BoxW's users, rather than in the CPU's point_box_kernel.h.)
template <typename T>
struct ScaledBoxW {
  T row[3][4];
};

template <typename T>
MANIPCD_HD inline ScaledBoxW<T> toScaledBox(const raw::BoxW<T>& b) {
  ScaledBoxW<T> s{};
  for (int k = 0; k < 3; ++k) {
    const T inv_h = T(1) / b.h[k];
    T w = 0;
    for (int j = 0; j < 3; ++j) {
      s.row[k][j] = b.axis[k][j] * inv_h;
      w -= b.axis[k][j] * b.c[j];
    }
    s.row[k][3] = w * inv_h;
  }
  return s;
}

/// World axis-aligned bounds of a box, grown by `pad` (metres) so that float rounding of the
/// points and of the box cannot put a point the float test sees inside outside these bounds.
MANIPCD_HD inline void boxBounds(const raw::BoxW<double>& b, double pad, float lo[3], float hi[3]) {
  for (int j = 0; j < 3; ++j) {
    double e = pad;
    for (int k = 0; k < 3; ++k) e += std::fabs(b.axis[k][j]) * b.h[k];
    lo[j] = static_cast<float>(b.c[j] - e);
    hi[j] = static_cast<float>(b.c[j] + e);
  }
}

/// Separating-axis test (15 axes, Gottschalk et al.): true when the boxes overlap or touch.
/// `eps` is added to |R_ij| so that near-parallel edges do not create spurious separating axes.
template <typename T>
MANIPCD_HD inline bool boxesOverlap(const raw::BoxW<T>& a, const raw::BoxW<T>& b, T eps) {
  T R[3][3], AR[3][3], t[3], d[3];
  for (int k = 0; k < 3; ++k) d[k] = b.c[k] - a.c[k];
  for (int i = 0; i < 3; ++i) {
    t[i] = a.axis[i][0] * d[0] + a.axis[i][1] * d[1] + a.axis[i][2] * d[2];
    for (int j = 0; j < 3; ++j) {
      R[i][j] = a.axis[i][0] * b.axis[j][0] + a.axis[i][1] * b.axis[j][1] +
                a.axis[i][2] * b.axis[j][2];
      AR[i][j] = std::fabs(R[i][j]) + eps;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const T rb = b.h[0] * AR[i][0] + b.h[1] * AR[i][1] + b.h[2] * AR[i][2];
    if (std::fabs(t[i]) > a.h[i] + rb) return false;
  }
  for (int j = 0; j < 3; ++j) {
    const T ra = a.h[0] * AR[0][j] + a.h[1] * AR[1][j] + a.h[2] * AR[2][j];
    const T tj = t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j];
    if (std::fabs(tj) > ra + b.h[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const T ra = a.h[i1] * AR[i2][j] + a.h[i2] * AR[i1][j];
      const T rb = b.h[j1] * AR[i][j2] + b.h[j2] * AR[i][j1];
      const T tt = t[i2] * R[i1][j] - t[i1] * R[i2][j];
      if (std::fabs(tt) > ra + rb) return false;
    }
  }
  return true;
}

/// Per-configuration verdict key, ordered like the CPU checker's scan (links, then obstacles, then
/// the self pairs of I): pair code in the high 32 bits, sample index within the obstacle in the
/// low 32. The smallest key of a configuration is the CPU's first colliding pair.
inline constexpr std::uint64_t kNoHit = ~std::uint64_t{0};

MANIPCD_HD inline std::uint64_t envKey(int slot, int obstacle, int num_obstacles, std::uint32_t point) {
  return (static_cast<std::uint64_t>(slot * num_obstacles + obstacle) << 32) | point;
}

MANIPCD_HD inline std::uint64_t selfKey(int pair, int num_boxes, int num_obstacles) {
  return (static_cast<std::uint64_t>(num_boxes * num_obstacles + pair) << 32) | 0xffffffffu;
}

}  // namespace manipcd::gpu::detail
