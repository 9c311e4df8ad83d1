#include "collision/link_box_chain.h"

#include <algorithm>
#include <cmath>

namespace manipcd {

namespace {

// Link poses are kept on the stack for chains up to this many links; longer chains allocate.
constexpr std::size_t kStackLinks = 32;

// GCC 12 finds no vector type for this loop inside a target_clones function itself ("no
// vectype"); inlined into each clone from a plain function it vectorises.
[[gnu::always_inline]] inline void sinCosLoop(const double* __restrict x, double* __restrict s,
                                              double* __restrict c, int n) {
#pragma omp simd
  for (int i = 0; i < n; ++i) sinCosKernel(x[i], s[i], c[i]);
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
    ChainView::Step& s = steps_[i];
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
    for (int k = 0; k < 3; ++k) half_.push_back(obb_L[b].half_extents[k]);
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

ChainView LinkBoxChain::view() const {
  ChainView v;
  v.steps = steps_.data();
  v.num_steps = steps_needed_;
  v.box_link = box_link_.data();
  v.num_boxes = box_link_.size();
  v.R_LB = R_LB_.data();
  v.t_LB = t_LB_.data();
  v.R_LB_identity = R_LB_identity_.data();
  v.half = half_.data();
  return v;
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
  const ChainView v = view();
  chainPoses(v, q.data(), sin_q, cos_q, R_WL, t_WL);
  chainBoxes(v, R_WL, t_WL, box_W.data());
}

}  // namespace manipcd
