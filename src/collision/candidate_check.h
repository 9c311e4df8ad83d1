// The seam between a conservative candidate filter (the GPU) and the CPU's exact points-method
// code: the GPU says which samples may meet a pair's predicate, the CPU decides, so verdicts,
// pairs and contacts equal Checker::check's own.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "collision/point_box_kernel.h"
#include "manipcd/collision/checker.h"
#include "scene/point_cloud.h"

namespace manipcd::detail {

struct CandidateAccess {
  /// World boxes of the collision links at q (not grown by the margin), bit-identical to those
  /// Checker::check uses for method kPoints.
  static void rawBoxes(const Checker& c, std::span<const double> q, std::vector<raw::BoxW<double>>& out);
  /// Throws Error for what Checker::check rejects (size of q, margin, certified mode's needs).
  static void validate(const Checker& c, std::span<const double> q, const Request& request);
  /// Euclidean reach of obstacle o's samples in certified mode (covering radius + round-off
  /// slack); 0 in plain mode.
  static double reach(const Checker& c, int obstacle, bool certified);

  /// Sorted sample indices of obstacle `obstacle` to test against collision-link slot `slot`;
  /// they must include every sample that meets the pair's predicate (inside the link box grown by
  /// the margin; in certified mode within reach() of it). An empty span: none does.
  using Candidates = std::function<std::span<const std::int64_t>(std::size_t slot, int obstacle)>;

  /// Checker::check(q, request) for method kPoints (plain or certified, every contact mode,
  /// self-collision included) with the sample scans restricted to `candidates`. Result::tests
  /// counts the candidates tested. Validates q and request as check() does.
  static Result completePoints(const Checker& c, std::span<const double> q, const Request& request,
                               const Candidates& candidates);

  /// Checker::checkBatch with the batch kernel of `lanes` lanes (1: check() per row; a width
  /// this CPU lacks throws Error), for tests and the benchmark that compare the widths.
  /// *in_lanes (when given) receives how many rows the lanes decided without check(); `first`
  /// (when not empty, one per row) the first colliding pairs, as the public overload.
  static std::vector<std::uint8_t> checkBatchLanes(const Checker& c, std::span<const double> q,
                                                   const Request& request, int lanes,
                                                   int threads = 1,
                                                   std::size_t* in_lanes = nullptr,
                                                   std::span<PairHit> first = {});

  /// Checker::updatePointCloud in its two steps, for a caller that answers from the points
  /// alone until the index is needed (the GPU checker): replaceCloudPoints checks and copies
  /// the points (throwing, the checker unchanged, for what updatePointCloud rejects) and returns
  /// their bounds; until rebuildPendingClouds(c) rebuilds every cloud so replaced, only rawBoxes,
  /// reach, completePoints and validate may be called on c (they read the points, not the index).
  static CloudBounds replaceCloudPoints(Checker& c, int obstacle, const PointsSoA& points_W);
  static void rebuildPendingClouds(Checker& c);

  /// Test hook: plans made from now on move their float cull bounds (lanes::Plan::aabb_f,
  /// group_aabb_f) `floats` floats inward, a band too narrow by that much (0: as built).
  static void shrinkFloatBounds(int floats);

  /// Certified mode's containment test (b) alone: true when some link centre lies in some
  /// obstacle's polyhedron, which no sample near the link reveals.
  static bool anyCentreContained(const Checker& c, std::span<const double> q);
};

}  // namespace manipcd::detail
