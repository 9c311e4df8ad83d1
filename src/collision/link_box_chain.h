// Forward kinematics specialised for the checker's hot path: the joint chain flattened into plain
// arrays once, then per configuration one pass of 3x3 products into caller storage (no Eigen
// dynamic types, no allocation).
#pragma once

#include <span>
#include <vector>

#include "collision/lanes.h"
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

/// The chain flattened into plain arrays: what chainPoses/chainBoxes read (raw pointers, so that
/// the batch path's SIMD translation units call no shared inline code compiled for another ISA).
struct ChainView {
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
  const Step* steps = nullptr;  ///< one per link, parents first
  std::size_t num_steps = 0;    ///< links up to the last one with a box
  const int* box_link = nullptr;
  std::size_t num_boxes = 0;
  const double* R_LB = nullptr;  ///< 9 per box, row major
  const double* t_LB = nullptr;  ///< 3 per box
  const char* R_LB_identity = nullptr;
  const double* half = nullptr;  ///< 3 per box
};

namespace chain_detail {

// Round to nearest integer for |y| < 2^51 by adding and removing 1.5 * 2^52 (a fused multiply-add
// in front rounds once, which is the same).
template <typename T>
[[gnu::always_inline]] inline T roundNearest(T y) {
  constexpr double kRound = 6755399441055744.0;
  return (y + kRound) - kRound;
}

template <typename A, typename B, typename C>
[[gnu::always_inline]] inline void mul33(const A* a, const B* b, C* c) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

template <typename A, typename B, typename C>
[[gnu::always_inline]] inline void mul3(const A* a, const B* v, C* out) {
  for (int i = 0; i < 3; ++i) out[i] = a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2];
}

}  // namespace chain_detail

/// sin and cos of x (one value or one per lane), as sinCos() computes them: the one kernel both
/// the scalar loop and the batch path's lanes run.
template <typename T>
[[gnu::always_inline]] inline void sinCosKernel(T x, T& s, T& c) {
  using chain_detail::roundNearest;
  // fdlibm's three-part pi/2 (33 + 33 + 53 bits): k * pio2_1 and k * pio2_2 are exact.
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2_1 = 1.57079632673412561417e+00;
  constexpr double kPio2_2 = 6.07710050630396597660e-11;
  constexpr double kPio2_3 = 2.02226624871116645580e-21;
  const T k = roundNearest<T>(x * kTwoOverPi);
  const T r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const T z = r * r;
  // Cephes sin/cos kernels on [-pi/4, pi/4].
  const T ps = ((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                  2.75573136213857245213e-6) *
                     z -
                 1.98412698295895385996e-4) *
                    z +
                8.33333333332211858878e-3) *
                   z -
               1.66666666666666307295e-1;
  const T sr = r + r * z * ps;
  const T pc = ((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                  2.75573141792967388112e-7) *
                     z +
                 2.48015872888517045348e-5) *
                    z -
                1.38888888888730564116e-3) *
                   z +
               4.16666666666665929218e-2;
  const T cr = 1.0 - 0.5 * z + z * z * pc;
  // Quadrant q = k mod 4 in exact double arithmetic (floor(j / 4) of an integer j as
  // roundNearest((j - 1.5) / 4): GCC 12 vectorises neither std::floor nor std::nearbyint in
  // the scalar loop); the selections below are exact too (products with 0 and 1, sums with 0).
  const T q = k - 4.0 * roundNearest<T>((k - 1.5) * 0.25);
  const T half = roundNearest<T>((q - 0.5) * 0.5);  // 1 for q = 2, 3
  const T odd = q - 2.0 * half;                     // 1 for q = 1, 3
  const T sign_s = 1.0 - 2.0 * half;
  const T q1 = (q + 1.0) - 4.0 * roundNearest<T>((q - 0.5) * 0.25);  // (q + 1) mod 4
  const T sign_c = 1.0 - 2.0 * roundNearest<T>((q1 - 0.5) * 0.5);    // -1 for q = 1, 2
  s = sign_s * (odd * cr + (1.0 - odd) * sr);
  c = sign_c * (odd * sr + (1.0 - odd) * cr);
}

/// Link poses R_WL (9 per link, row major) and t_WL (3 per link) for the first v.num_steps
/// links, from joint values q and their sines and cosines (T: one configuration or one per
/// lane). The products are exact shortcuts of the general ones where the structure allows
/// (identity rotations, coordinate axes), the same for every lane.
template <typename T>
[[gnu::always_inline]] inline void chainPoses(const ChainView& v, const T* q, const T* sin_q,
                                              const T* cos_q, T* R_WL, T* t_WL) {
  using chain_detail::mul3;
  using chain_detail::mul33;
  for (std::size_t i = 0; i < v.num_steps; ++i) {
    const ChainView::Step& s = v.steps[i];
    T* R = R_WL + 9 * i;
    T* t = t_WL + 3 * i;
    if (s.parent < 0) {
      for (int k = 0; k < 9; ++k) R[k] = lanes::splat<T>(s.R_PJ[k]);
      t[0] = t[1] = t[2] = lanes::splat<T>(0.0);
      continue;
    }
    // X_WJ = X_WP X_PJ, then the joint's own motion.
    const T* Rp = R_WL + 9 * s.parent;
    const T* tp = t_WL + 3 * s.parent;
    T R_WJ_buf[9];
    const T* R_WJ = Rp;
    if (!s.R_PJ_identity) {
      mul33(Rp, s.R_PJ, R_WJ_buf);
      R_WJ = R_WJ_buf;
    }
    mul3(Rp, s.t_PJ, t);
    for (int k = 0; k < 3; ++k) t[k] += tp[k];
    if (s.type == 1 && s.axis >= 0 && s.dof >= 0) {
      // Rotation about coordinate axis a: columns a1 = a+1, a2 = a+2 (mod 3) turn by v.
      const T c = cos_q[s.dof], sn = sin_q[s.dof];
      const int a = s.axis, a1 = (a + 1) % 3, a2 = (a + 2) % 3;
      for (int r = 0; r < 3; ++r) {
        const T x1 = R_WJ[3 * r + a1], x2 = R_WJ[3 * r + a2];
        R[3 * r + a] = R_WJ[3 * r + a];
        R[3 * r + a1] = c * x1 + sn * x2;
        R[3 * r + a2] = c * x2 - sn * x1;
      }
    } else if (s.type == 1) {
      // Rodrigues: R(a, v) = c I + s [a]x + (1 - c) a a^T.
      const T c = s.dof >= 0 ? cos_q[s.dof] : lanes::splat<T>(1.0);
      const T sn = s.dof >= 0 ? sin_q[s.dof] : lanes::splat<T>(0.0);
      const T w = 1.0 - c;
      const double ax = s.axis_J[0], ay = s.axis_J[1], az = s.axis_J[2];
      const T M[9] = {c + w * ax * ax,       w * ax * ay - sn * az, w * ax * az + sn * ay,
                      w * ay * ax + sn * az, c + w * ay * ay,       w * ay * az - sn * ax,
                      w * az * ax - sn * ay, w * az * ay + sn * ax, c + w * az * az};
      mul33(R_WJ, M, R);
    } else {
      for (int k = 0; k < 9; ++k) R[k] = R_WJ[k];
      if (s.type == 2) {
        const T qv = s.dof >= 0 ? q[s.dof] : lanes::splat<T>(0.0);
        const T d[3] = {qv * s.axis_J[0], qv * s.axis_J[1], qv * s.axis_J[2]};
        T dW[3];
        mul3(R_WJ, d, dW);
        for (int k = 0; k < 3; ++k) t[k] += dW[k];
      }
    }
  }
}

/// The world boxes of v's collision links from the poses chainPoses wrote.
template <typename T>
[[gnu::always_inline]] inline void chainBoxes(const ChainView& v, const T* R_WL, const T* t_WL,
                                              raw::BoxW<T>* box_W) {
  for (std::size_t b = 0; b < v.num_boxes; ++b) {
    const T* R = R_WL + 9 * v.box_link[b];
    const T* t = t_WL + 3 * v.box_link[b];
    T R_WB_buf[9], c_W[3];
    const T* R_WB = R;
    if (!v.R_LB_identity[b]) {
      chain_detail::mul33(R, v.R_LB + 9 * b, R_WB_buf);
      R_WB = R_WB_buf;
    }
    chain_detail::mul3(R, v.t_LB + 3 * b, c_W);
    raw::BoxW<T>& out = box_W[b];
    for (int k = 0; k < 3; ++k) {
      out.c[k] = c_W[k] + t[k];
      out.h[k] = lanes::splat<T>(v.half[3 * b + k]);
      for (int j = 0; j < 3; ++j) out.axis[k][j] = R_WB[3 * j + k];
    }
  }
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
  /// The flattened chain (valid while this object lives and is not moved).
  ChainView view() const;

 private:
  std::vector<ChainView::Step> steps_;  ///< one per link, parents first
  std::size_t steps_needed_ = 0;  ///< links up to the last one with a box
  std::vector<int> box_link_;
  std::vector<double> R_LB_, t_LB_;  ///< 9 and 3 per box
  std::vector<char> R_LB_identity_;
  std::vector<double> half_;  ///< 3 per box
};

}  // namespace manipcd
