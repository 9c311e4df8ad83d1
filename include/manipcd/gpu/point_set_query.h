// Point sets resident on the device and one launch that tests many boxes against them: the
// building block of the GPU contact path (GpuChecker with contacts or certified mode) and of the
// batched Bullet dispatcher (btGpuCollisionDispatcher). CUDA-free header.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"

namespace manipcd::gpu {

/// A box against one point set: centre, unit axes (axis[k] = k-th box axis in the set's frame),
/// half extents, in the frame the set's points are given in (double, as the CPU computes it).
struct BoxQuery {
  double c[3] = {0, 0, 0};
  double axis[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double h[3] = {0, 0, 0};
  /// Also report points up to this Euclidean distance outside the box (certified mode's ρ).
  double reach = 0.0;
  int set = -1;  ///< id from addPointSet
};

/// The GPU answers in float, so it is used as a conservative filter: candidates() returns every
/// point of the set whose double-precision distance to the box is <= reach (none is missed), and
/// possibly a few more near the boundary. Callers run their exact double test on the candidates:
/// results then equal the CPU's bit for bit, and only the test count differs.
///
/// How "none is missed" holds: each box is grown by reach + kPad (kPad = 1e-5 m) on every face
/// and the float test accepts |u_k| <= h_k (1 + 1e-4). Growing every face by r contains the
/// Minkowski sum with a ball of radius r (the Euclidean reach); the pad and the relative slack
/// exceed the float rounding of points, box rows and the three dot products (about 1e-7 relative
/// at robot scale) by two orders of magnitude.
///
/// Without a usable device (or after a CUDA failure, reported once on stderr) usesGpu() is false
/// and candidates() returns every point of each set: still a superset, answered on the CPU.
/// Not thread-safe: one instance per thread.
class PointSetQuery {
 public:
  static constexpr double kPad = 1e-5;

  PointSetQuery();
  ~PointSetQuery();
  PointSetQuery(PointSetQuery&&) noexcept;
  PointSetQuery& operator=(PointSetQuery&&) noexcept;

  bool usesGpu() const;
  /// The device description, or why the CPU answers.
  const std::string& status() const;

  /// Uploads a point set once (float on the device); returns its id. Throws Error on a
  /// non-finite coordinate.
  int addPointSet(const PointsSoA& points);
  /// Replaces set `set`'s points (a point cloud's new frame) and re-uploads. Throws Error on an
  /// unknown set or a non-finite coordinate, leaving the sets unchanged.
  void replacePointSet(int set, const PointsSoA& points);
  int numSets() const;
  std::size_t setSize(int set) const;

  /// out[i] = sorted indices (within query i's set) of the candidate points of queries[i], all
  /// queries in one launch. Throws Error on an unknown set id or a negative reach.
  void candidates(std::span<const BoxQuery> queries, std::vector<std::vector<std::int64_t>>& out) const;

  /// Point tests the last candidates() call performed (sum of the queried sets' sizes).
  std::uint64_t lastTests() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::gpu
