#include "collision/link_box_chain.h"

#include <algorithm>
#include <cmath>

namespace manipcd {

namespace {

// Link poses are kept on the stack for chains up to this many links; longer chains allocate.
constexpr std::size_t kStackLinks = 32;

inline void mul33(const double* A, const double* B, double* C) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

inline void mul3(const double* A, const double* v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = A[3 * i] * v[0] + A[3 * i + 1] * v[1] + A[3 * i + 2] * v[2];
}

}  // namespace

namespace {

// Round to nearest integer for |y| < 2^51 by adding and removing 1.5 * 2^52 (a fused multiply-add
// in front rounds once, which is the same).
[[gnu::always_inline]] inline double roundNearest(double y) {
  constexpr double kRound = 6755399441055744.0;
  return (y + kRound) - kRound;
}

// GCC 12 finds no vector type for this loop inside a target_clones function itself ("no
// vectype"); inlined into each clone from a plain function it vectorises.
[[gnu::always_inline]] inline void sinCosLoop(const double* __restrict x, double* __restrict s,
                                              double* __restrict c, int n) {
  // fdlibm's three-part pi/2 (33 + 33 + 53 bits): k * pio2_1 and k * pio2_2 are exact.
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2_1 = 1.57079632673412561417e+00;
  constexpr double kPio2_2 = 6.07710050630396597660e-11;
  constexpr double kPio2_3 = 2.02226624871116645580e-21;
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double k = roundNearest(x[i] * kTwoOverPi);
    const double r = ((x[i] - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
    const double z = r * r;
    // Cephes sin/cos kernels on [-pi/4, pi/4].
    const double ps = ((((1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                         2.75573136213857245213e-6) *
                            z -
                        1.98412698295895385996e-4) *
                           z +
                       8.33333333332211858878e-3) *
                          z -
                      1.66666666666666307295e-1;
    const double sr = r + r * z * ps;
    const double pc = ((((-1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                         2.75573141792967388112e-7) *
                            z +
                        2.48015872888517045348e-5) *
                           z -
                       1.38888888888730564116e-3) *
                          z +
                      4.16666666666665929218e-2;
    const double cr = 1.0 - 0.5 * z + z * z * pc;
    // Quadrant q = k mod 4 in exact double arithmetic (floor(j / 4) of an integer j as
    // roundNearest((j - 1.5) / 4): GCC 12 vectorises neither std::floor nor
    // std::nearbyint here); the selections below
    // are exact too (products with 0 and 1, sums with 0).
    const double q = k - 4.0 * roundNearest((k - 1.5) * 0.25);
    const double half = roundNearest((q - 0.5) * 0.5);  // 1 for q = 2, 3
    const double odd = q - 2.0 * half;                  // 1 for q = 1, 3
    const double sign_s = 1.0 - 2.0 * half;
    const double q1 = (q + 1.0) - 4.0 * roundNearest((q - 0.5) * 0.25);  // (q + 1) mod 4
    const double sign_c = 1.0 - 2.0 * roundNearest((q1 - 0.5) * 0.5);    // -1 for q = 1, 2
    s[i] = sign_s * (odd * cr + (1.0 - odd) * sr);
    c[i] = sign_c * (odd * sr + (1.0 - odd) * cr);
  }
}

}  // namespace

__attribute__((target_clones("avx2", "default"))) void sinCos(const double* x, double* s, double* c,
                                                              int n) {
  sinCosLoop(x, s, c, n);
}

LinkBoxChain::LinkBoxChain(const RobotModel& robot, std::span<const int> links,
                           std::span<const Obb> obb_L) {
  const auto& model_links = robot.links();
  steps_.resize(model_links.size());
  for (std::size_t i = 0; i < model_links.size(); ++i) {
    Step& s = steps_[i];
    if (model_links[i].parent_joint < 0) {
      const Mat3 I = Mat3::Identity();
      for (int r = 0; r < 9; ++r) s.R_PJ[r] = I(r / 3, r % 3);
      s.t_PJ[0] = s.t_PJ[1] = s.t_PJ[2] = 0.0;
      s.axis_J[0] = s.axis_J[1] = 0.0;
      s.axis_J[2] = 1.0;
      continue;
    }
    const Joint& j = robot.joints()[model_links[i].parent_joint];
    s.parent = j.parent_link;
    s.type = j.type == JointType::kRevolute ? 1 : j.type == JointType::kPrismatic ? 2 : 0;
    s.dof = j.dof;
    const Mat3 R = j.X_PJ.linear();
    for (int r = 0; r < 9; ++r) s.R_PJ[r] = R(r / 3, r % 3);
    for (int k = 0; k < 3; ++k) {
      s.t_PJ[k] = j.X_PJ.translation()[k];
      s.axis_J[k] = j.axis_J[k];
    }
    s.R_PJ_identity = R == Mat3::Identity();
    for (int k = 0; k < 3; ++k)
      if (j.axis_J == Vec3::Unit(k)) s.axis = k;
  }
  for (std::size_t b = 0; b < links.size(); ++b) {
    box_link_.push_back(links[b]);
    const Mat3 R = obb_L[b].X_FB.linear();
    for (int r = 0; r < 9; ++r) R_LB_.push_back(R(r / 3, r % 3));
    R_LB_identity_.push_back(R == Mat3::Identity());
    steps_needed_ = std::max(steps_needed_, static_cast<std::size_t>(links[b]) + 1);
    for (int k = 0; k < 3; ++k) t_LB_.push_back(obb_L[b].X_FB.translation()[k]);
    half_.push_back(obb_L[b].half_extents);
  }
}

void LinkBoxChain::boxes(std::span<const double> q, std::span<Obb> box_W) const {
  raw::BoxW<double> stack[kStackLinks];
  std::vector<raw::BoxW<double>> heap;
  raw::BoxW<double>* raw_W = stack;
  if (box_link_.size() > kStackLinks) {
    heap.resize(box_link_.size());
    raw_W = heap.data();
  }
  rawBoxes(q, std::span(raw_W, box_link_.size()));
  for (std::size_t b = 0; b < box_link_.size(); ++b) box_W[b] = toObb(raw_W[b]);
}

void LinkBoxChain::rawBoxes(std::span<const double> q, std::span<raw::BoxW<double>> box_W) const {
  // Links after the last one with a box need no pose.
  const std::size_t n = steps_needed_;
  double stack_R[kStackLinks * 9], stack_t[kStackLinks * 3];
  std::vector<double> heap;
  double* R_WL = stack_R;
  double* t_WL = stack_t;
  if (n > kStackLinks) {
    heap.resize(n * 12);
    R_WL = heap.data();
    t_WL = heap.data() + n * 9;
  }
  // All joint sines and cosines in one vectorised pass.
  constexpr int kStackDof = 64;
  double sin_buf[kStackDof], cos_buf[kStackDof];
  std::vector<double> trig_heap;
  double* sin_q = sin_buf;
  double* cos_q = cos_buf;
  const int dof = static_cast<int>(q.size());
  if (dof > kStackDof) {
    trig_heap.resize(2 * q.size());
    sin_q = trig_heap.data();
    cos_q = trig_heap.data() + q.size();
  }
  sinCos(q.data(), sin_q, cos_q, dof);
  for (std::size_t i = 0; i < n; ++i) {
    const Step& s = steps_[i];
    double* R = R_WL + 9 * i;
    double* t = t_WL + 3 * i;
    if (s.parent < 0) {
      for (int k = 0; k < 9; ++k) R[k] = s.R_PJ[k];
      t[0] = t[1] = t[2] = 0.0;
      continue;
    }
    // X_WJ = X_WP X_PJ, then the joint's own motion. The products are exact shortcuts of the
    // general ones where the structure allows (identity rotations, coordinate axes), so every
    // caller of boxes() sees the same bits whichever branch runs.
    const double* Rp = R_WL + 9 * s.parent;
    const double* tp = t_WL + 3 * s.parent;
    double R_WJ_buf[9];
    const double* R_WJ = Rp;
    if (!s.R_PJ_identity) {
      mul33(Rp, s.R_PJ, R_WJ_buf);
      R_WJ = R_WJ_buf;
    }
    mul3(Rp, s.t_PJ, t);
    for (int k = 0; k < 3; ++k) t[k] += tp[k];
    const double v = s.dof >= 0 ? q[s.dof] : 0.0;
    if (s.type == 1 && s.axis >= 0 && s.dof >= 0) {
      // Rotation about coordinate axis a: columns a1 = a+1, a2 = a+2 (mod 3) turn by v.
      const double c = cos_q[s.dof], sn = sin_q[s.dof];
      const int a = s.axis, a1 = (a + 1) % 3, a2 = (a + 2) % 3;
      for (int r = 0; r < 3; ++r) {
        const double x1 = R_WJ[3 * r + a1], x2 = R_WJ[3 * r + a2];
        R[3 * r + a] = R_WJ[3 * r + a];
        R[3 * r + a1] = c * x1 + sn * x2;
        R[3 * r + a2] = c * x2 - sn * x1;
      }
    } else if (s.type == 1) {
      // Rodrigues: R(a, v) = c I + s [a]x + (1 - c) a a^T.
      const double c = s.dof >= 0 ? cos_q[s.dof] : 1.0, sn = s.dof >= 0 ? sin_q[s.dof] : 0.0;
      const double w = 1.0 - c;
      const double ax = s.axis_J[0], ay = s.axis_J[1], az = s.axis_J[2];
      const double M[9] = {c + w * ax * ax,       w * ax * ay - sn * az, w * ax * az + sn * ay,
                           w * ay * ax + sn * az, c + w * ay * ay,       w * ay * az - sn * ax,
                           w * az * ax - sn * ay, w * az * ay + sn * ax, c + w * az * az};
      mul33(R_WJ, M, R);
    } else {
      for (int k = 0; k < 9; ++k) R[k] = R_WJ[k];
      if (s.type == 2) {
        const double d[3] = {v * s.axis_J[0], v * s.axis_J[1], v * s.axis_J[2]};
        double dW[3];
        mul3(R_WJ, d, dW);
        for (int k = 0; k < 3; ++k) t[k] += dW[k];
      }
    }
  }
  for (std::size_t b = 0; b < box_link_.size(); ++b) {
    const double* R = R_WL + 9 * box_link_[b];
    const double* t = t_WL + 3 * box_link_[b];
    double R_WB_buf[9], c_W[3];
    const double* R_WB = R;
    if (!R_LB_identity_[b]) {
      mul33(R, R_LB_.data() + 9 * b, R_WB_buf);
      R_WB = R_WB_buf;
    }
    mul3(R, t_LB_.data() + 3 * b, c_W);
    raw::BoxW<double>& out = box_W[b];
    for (int k = 0; k < 3; ++k) {
      out.c[k] = c_W[k] + t[k];
      out.h[k] = half_[b][k];
      for (int j = 0; j < 3; ++j) out.axis[k][j] = R_WB[3 * j + k];
    }
  }
}

}  // namespace manipcd
