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
//
// Point clouds (Obstacle::cloud_radius) differ in two ways, both for speed of the rebuild that
// updateCloud does every frame: their bound is the AABB of the points grown by the radius (no
// fitted OBB), and stage 3 is BoxTree::buildPointGrid (a counting sort, no median splits). Their
// balls are found by querying the tree with the box grown by the radius.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "collision/narrow_phase/narrow_phase.h"
#include "collision/point_box_kernel.h"
#include "manipcd/core/types.h"
#include "manipcd/scene/scene.h"
#include "scene/point_cloud.h"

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
  /// The obstacles' world AABBs (grown by the round-off slack) that stage 1 of candidates()
  /// tests: min x, y, z then max x, y, z, one value per obstacle (an empty cloud's is empty:
  /// min = +inf, max = -inf). Valid until the index changes.
  void aabbArrays(const double* out[6]) const {
    out[0] = min_x_.data();
    out[1] = min_y_.data();
    out[2] = min_z_.data();
    out[3] = max_x_.data();
    out[4] = max_y_.data();
    out[5] = max_z_.data();
  }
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
  /// meet box_W grown by `grow`; the leaf's samples are x(obstacle)[first .. first + count) etc.
  /// (sorted order; originalIndex() maps back). visit returns true to stop. Returns true if
  /// stopped.
  template <typename Visit>
  bool forLeaves(int obstacle, const raw::BoxW<double>& box_W, double grow, Visit&& visit) const {
    return trees_[static_cast<std::size_t>(obstacle)].forLeaves(box_W, grow, visit);
  }

  const double* x(int obstacle) const { return sorted_[static_cast<std::size_t>(obstacle)].x.data(); }
  const double* y(int obstacle) const { return sorted_[static_cast<std::size_t>(obstacle)].y.data(); }
  const double* z(int obstacle) const { return sorted_[static_cast<std::size_t>(obstacle)].z.data(); }
  /// Sample index within its obstacle (Obstacle::samples order) of its sorted sample i.
  std::int64_t originalIndex(int obstacle, std::size_t i) const {
    return sorted_[static_cast<std::size_t>(obstacle)].orig[i];
  }

  /// Obstacle o's samples in their own order (Obstacle::samples), from the sorted copy: how
  /// updatePointCloud puts back a cloud it began to overwrite with a frame that failed its checks.
  void originalPoints(int obstacle, PointsSoA& out) const;

  /// Obstacle o's samples as the narrow phase reads them (its tree over the sorted copy).
  narrow::Samples samples(const Scene& scene, int obstacle) const;

  /// Rebuilds what the index holds of point-cloud obstacle `obstacle` (bound, AABB, tree, sorted
  /// copy) from `points` (validated by the caller, whose checkPointCloud gave `bounds`) with
  /// balls of `radius`: O(n), and allocation free once the buffers have grown to the cloud's
  /// size. The result is the index a fresh
  /// PointIndex would build for a scene holding that cloud, up to the round-off slack, which
  /// never shrinks below the one of construction.
  void updateCloud(int obstacle, const PointsSoA& points, double radius, const CloudBounds& bounds);
  /// Obstacle o's bound (stage 2's box; a cloud's: the AABB of its balls).
  const raw::BoxW<double>& bound(int obstacle) const {
    return obstacles_[static_cast<std::size_t>(obstacle)].obb_W;
  }

 private:
  struct ObstacleBound {
    raw::BoxW<double> obb_W;  ///< the obstacle's bounding box (axis[k]: its k-th axis in W)
    double slack = 1e-9;      ///< stage 2's round-off slack for this obstacle
  };
  struct Sorted {
    std::vector<double> x, y, z;
    std::vector<std::int32_t> orig;  ///< kMaxScenePoints < 2^31
  };
  void buildCloud(std::size_t o, const PointsSoA& points, double radius, double slack,
                  const CloudBounds& bounds);
  void setAabb(std::size_t o, const ObstacleBound& b);
  /// Stage 3 of a solid obstacle: the median-split tree over its samples and their sorted copy.
  void buildSampleTree(std::size_t o, const PointsSoA& points);

  double slack_ = 1e-9;
  std::vector<ObstacleBound> obstacles_;
  std::vector<double> min_x_, min_y_, min_z_, max_x_, max_y_, max_z_;  ///< obstacle AABBs (W)
  std::vector<narrow::BoxTree> trees_;  ///< stage 3, one per obstacle (in its bound's frame)
  std::vector<Sorted> sorted_;          ///< each obstacle's samples in tree order
  narrow::PointGridScratch grid_scratch_;  ///< of buildPointGrid
};

}  // namespace manipcd
