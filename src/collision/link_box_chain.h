// Forward kinematics specialised for the checker's hot path: the joint chain flattened into plain
// arrays once, then per configuration one pass of 3x3 products into caller storage (no Eigen
// dynamic types, no allocation).
#pragma once

#include <span>
#include <vector>

#include "collision/point_box_kernel.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/robot/robot_model.h"

namespace manipcd {

/// sin and cos of n angles (radians, |x| < 1e5), within 2 ulp of the exact values: a Cody-Waite
/// reduction by pi/2 and minimax polynomials on [-pi/4, pi/4], branch free so that the loop
/// vectorises (6 joints cost about as much as one libm call).
void sinCos(const double* x, double* s, double* c, int n);

/// The Obb form of a raw box (X_FB's columns are the axes).
inline Obb toObb(const raw::BoxW<double>& r) {
  Obb out;
  Mat3 R;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) R(j, k) = r.axis[k][j];
  out.X_FB.linear() = R;
  out.X_FB.translation() = Vec3(r.c[0], r.c[1], r.c[2]);
  out.half_extents = Vec3(r.h[0], r.h[1], r.h[2]);
  return out;
}

/// The raw form of an Obb with every half extent grown by `margin`: the one construction the
/// checker, the distance queries and the Bullet algorithm share, so their boxes agree bit for bit.
inline raw::BoxW<double> toRawBox(const Obb& box, double margin = 0.0) {
  raw::BoxW<double> b{};
  const Vec3 c = box.X_FB.translation();
  const Mat3 R = box.X_FB.linear();
  for (int k = 0; k < 3; ++k) {
    b.c[k] = c[k];
    for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
    b.h[k] = box.half_extents[k] + margin;
  }
  return b;
}

/// A raw box with every half extent grown by `margin` (toRawBox(toObb(b), margin)).
inline raw::BoxW<double> grown(raw::BoxW<double> b, double margin) {
  for (double& h : b.h) h += margin;
  return b;
}

class LinkBoxChain {
 public:
  LinkBoxChain() = default;
  /// `links`: the collision links whose boxes are wanted, with their OBBs in link frames.
  LinkBoxChain(const RobotModel& robot, std::span<const int> links, std::span<const Obb> obb_L);

  std::size_t numBoxes() const { return box_link_.size(); }
  /// World boxes X_WB (robot base at the world origin) of the collision links for q (size
  /// numDof, unchecked), in `links` order: box_W.size() must be numBoxes().
  void boxes(std::span<const double> q, std::span<Obb> box_W) const;
  /// The same boxes in the raw layer's form (axis[k] = the box's k-th axis in W, h = half
  /// extents), bit for bit the values boxes() stores.
  void rawBoxes(std::span<const double> q, std::span<raw::BoxW<double>> box_W) const;

 private:
  struct Step {
    int parent = -1;  ///< parent link, -1 for the root
    int type = 0;     ///< 0 fixed, 1 revolute, 2 prismatic
    int dof = -1;
    int axis = -1;               ///< 0, 1, 2 when axis_J is +x, +y, +z exactly; else -1
    bool R_PJ_identity = false;  ///< X_PJ is a pure translation (the common URDF case)
    double R_PJ[9];              ///< row major
    double t_PJ[3];
    double axis_J[3];
  };
  std::vector<Step> steps_;  ///< one per link, parents first
  std::size_t steps_needed_ = 0;  ///< links up to the last one with a box
  std::vector<int> box_link_;
  std::vector<double> R_LB_, t_LB_;  ///< 9 and 3 per box
  std::vector<char> R_LB_identity_;
  std::vector<Vec3> half_;
};

}  // namespace manipcd
