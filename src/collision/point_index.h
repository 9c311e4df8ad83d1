// The static index behind the fast points path: built once per scene, it answers "which samples of
// obstacle O lie in this link box" while looking at few of them. Three conservative stages:
//   1. obstacle AABBs (world, structure of arrays) against the link box's AABB, vectorised;
//   2. the obstacle's bounding OBB (fitted around its samples and surface vertices) against the
//      link box by separating axes;
//   3. a BVH of point cells per obstacle (AABBs in the obstacle OBB's frame, <= kLeafSize points
//      per leaf), each node tested against the link box on 6 axes (its own 3 and the link's 3).
// A bound is skipped only when, in exact arithmetic, it is separated from the link box grown by
// kCullSlack (1e-9 m plus 1e-12 of the scene size), far above the round-off of the stages, so the
// leaves reached hold every sample inside the box. Leaves are then tested with the very predicate
// of Algorithm 1 (raw::pointInBox on the same world coordinates), so verdicts are identical.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "collision/point_box_kernel.h"
#include "manipcd/core/types.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

/// Separating axes between two world boxes, each grown by `grow` metres on every face (15 axes;
/// 1e-12 on |R| keeps near-parallel edge pairs from separating spuriously). False only when they
/// are apart; true when they may overlap.
bool boxesMayOverlap(const raw::BoxW<double>& a, const raw::BoxW<double>& b, double grow);

class PointIndex {
 public:
  static constexpr int kLeafSize = 32;

  PointIndex() = default;
  explicit PointIndex(const Scene& scene);

  std::size_t numObstacles() const { return obstacles_.size(); }

  std::size_t numMaskWords() const { return (obstacles_.size() + 63) / 64; }
  /// For every obstacle, whether its bound (stages 1 and 2) may meet `box_W` grown by `grow`
  /// metres on every face: bit o % 64 of mask[o / 64] is set when it may (numMaskWords() words).
  void candidates(const raw::BoxW<double>& box_W, double grow, std::uint64_t* mask) const;
  /// candidates() for n boxes at once, each grown by `margin` + `grow`: box i's mask is
  /// masks[i * numMaskWords() ...]. The same bits as n calls of candidates() on the boxes grown
  /// by `margin` with `grow`, in one pass (one dispatch, no per-box copies).
  void candidatesAll(const raw::BoxW<double>* boxes_W, std::size_t n, double margin, double grow,
                     std::uint64_t* masks) const;
  /// Calls visit(o) for each set bit of a candidates() mask, in increasing obstacle order; stops
  /// when visit returns true. Returns true if stopped.
  template <typename Visit>
  bool forCandidates(const std::uint64_t* mask, Visit&& visit) const {
    for (std::size_t w = 0, words = numMaskWords(); w < words; ++w)
      for (std::uint64_t bits = mask[w]; bits != 0; bits &= bits - 1)
        if (visit(static_cast<int>(64 * w + static_cast<std::size_t>(__builtin_ctzll(bits)))))
          return true;
    return false;
  }

  /// Stage 3 on one candidate obstacle: calls visit(first, count) for each leaf whose cell may
  /// meet box_W grown by `grow`; the leaf's samples are x()[first .. first + count) etc. (sorted
  /// order; originalIndex() maps back). visit returns true to stop. Returns true if stopped.
  template <typename Visit>
  bool forLeaves(int obstacle, const raw::BoxW<double>& box_W, double grow, Visit&& visit) const;

  const double* x() const { return x_.data(); }
  const double* y() const { return y_.data(); }
  const double* z() const { return z_.data(); }
  /// Sample index within its obstacle (Obstacle::samples order) of sorted sample i.
  std::int64_t originalIndex(std::size_t i) const { return orig_[i]; }

 private:
  struct Node {
    double lo[3], hi[3];  ///< AABB in the obstacle OBB frame
    int first = 0;        ///< leaf: first sorted sample; inner: index of the right child
    int count = -1;       ///< leaf: number of samples (>= 0); inner: -1 (left child: this + 1)
  };
  struct ObstacleBound {
    raw::BoxW<double> obb_W;  ///< the obstacle's bounding box (axis[k]: its k-th axis in W)
    int root = 0;             ///< first node in nodes_
  };
  int build(std::vector<int>& perm, int begin, int end, const std::vector<Vec3>& u_O, int base);

  double slack_ = 1e-9;
  std::vector<ObstacleBound> obstacles_;
  std::vector<double> min_x_, min_y_, min_z_, max_x_, max_y_, max_z_;  ///< obstacle AABBs (W)
  std::vector<Node> nodes_;
  std::vector<double> x_, y_, z_;
  std::vector<std::int64_t> orig_;
};

/// A link box expressed in an obstacle bound's frame, ready for stage 3's node tests.
struct BoxInFrame {
  double c[3];        ///< centre in the frame
  double axis[3][3];  ///< axis[j][k]: link axis j, component k in the frame
  double h[3];        ///< half extents, grown
  double ext[3];      ///< AABB half extents of the box in the frame
};

inline BoxInFrame boxInFrame(const raw::BoxW<double>& frame, const raw::BoxW<double>& box,
                             double grow) {
  BoxInFrame f;
  raw::toBoxFrame(frame, box.c[0], box.c[1], box.c[2], f.c);
  for (int j = 0; j < 3; ++j) {
    f.h[j] = box.h[j] + grow;
    for (int k = 0; k < 3; ++k)
      f.axis[j][k] = box.axis[j][0] * frame.axis[k][0] + box.axis[j][1] * frame.axis[k][1] +
                     box.axis[j][2] * frame.axis[k][2];
  }
  for (int k = 0; k < 3; ++k)
    f.ext[k] = std::fabs(f.axis[0][k]) * f.h[0] + std::fabs(f.axis[1][k]) * f.h[1] +
               std::fabs(f.axis[2][k]) * f.h[2];
  return f;
}

template <typename Visit>
bool PointIndex::forLeaves(int obstacle, const raw::BoxW<double>& box_W, double grow,
                           Visit&& visit) const {
  const BoxInFrame f = boxInFrame(obstacles_[obstacle].obb_W, box_W, grow + slack_);
  int stack[64];
  int top = 0;
  stack[top++] = obstacles_[obstacle].root;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    double nc[3], ne[3];
    bool apart = false;
    for (int k = 0; k < 3; ++k) {
      nc[k] = 0.5 * (n.lo[k] + n.hi[k]);
      ne[k] = 0.5 * (n.hi[k] - n.lo[k]);
      apart |= std::fabs(nc[k] - f.c[k]) > ne[k] + f.ext[k];
    }
    for (int j = 0; j < 3 && !apart; ++j) {
      const double d = f.axis[j][0] * (nc[0] - f.c[0]) + f.axis[j][1] * (nc[1] - f.c[1]) +
                       f.axis[j][2] * (nc[2] - f.c[2]);
      const double r = std::fabs(f.axis[j][0]) * ne[0] + std::fabs(f.axis[j][1]) * ne[1] +
                       std::fabs(f.axis[j][2]) * ne[2];
      apart = std::fabs(d) > f.h[j] + r;
    }
    if (apart) continue;
    if (n.count >= 0) {
      if (visit(static_cast<std::size_t>(n.first), static_cast<std::size_t>(n.count))) return true;
      continue;
    }
    const int self = static_cast<int>(&n - nodes_.data());
    stack[top++] = n.first;
    stack[top++] = self + 1;
  }
  return false;
}

}  // namespace manipcd
