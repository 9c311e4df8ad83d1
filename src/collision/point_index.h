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

#include "collision/narrow_phase/narrow_phase.h"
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
  static constexpr int kLeafSize = 32;  ///< samples per leaf of stage 3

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

  /// Obstacle o's samples as the narrow phase reads them (its tree over the sorted copy).
  narrow::Samples samples(const Scene& scene, int obstacle) const;

 private:
  struct ObstacleBound {
    raw::BoxW<double> obb_W;  ///< the obstacle's bounding box (axis[k]: its k-th axis in W)
  };

  double slack_ = 1e-9;
  std::vector<ObstacleBound> obstacles_;
  std::vector<double> min_x_, min_y_, min_z_, max_x_, max_y_, max_z_;  ///< obstacle AABBs (W)
  std::vector<narrow::BoxTree> trees_;  ///< stage 3, one per obstacle (in its bound's frame)
  std::vector<std::size_t> base_;       ///< first sorted sample of each obstacle
  std::vector<double> x_, y_, z_;
  std::vector<std::int64_t> orig_;
};

template <typename Visit>
bool PointIndex::forLeaves(int obstacle, const raw::BoxW<double>& box_W, double grow,
                           Visit&& visit) const {
  const std::size_t base = base_[static_cast<std::size_t>(obstacle)];
  return trees_[static_cast<std::size_t>(obstacle)].forLeaves(
      box_W, grow, [&](std::size_t first, std::size_t n) { return visit(base + first, n); });
}

}  // namespace manipcd
