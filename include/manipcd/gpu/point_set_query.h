// Point sets resident on the device and one classification of their points against many boxes
// per call: the building block of the GPU contact path (GpuChecker with contacts, certified mode
// or balls) and of the batched Bullet dispatcher (btGpuCollisionDispatcher). CUDA-free header.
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

/// One point that PointSetQuery::classify() reports for a query.
struct alignas(8) PointRecord {
  /// Index of the point within the query's set (the low 31 bits); the top bit is set for a band
  /// point.
  std::uint32_t bits = 0;
  /// Float estimate of the point's smallest face slack min_k (h_k - |u_k|) (metres, >= 0 inside
  /// the box, u = the point in box coordinates), within PointClassification::slack_tol of the
  /// double value the CPU computes (raw::smallestSlack).
  float slack = 0.0f;
  std::int64_t point() const { return static_cast<std::int64_t>(bits & 0x7fffffffu); }
  /// False: the float test decided that the point meets the predicate (inside the box, so within
  /// any reach). True: it may or may not; the caller's double test decides.
  bool band() const { return (bits >> 31) != 0; }
};

/// What classify() returns: every point of each query that is not surely outside, query by
/// query, in increasing point order. `all` points into the PointSetQuery's buffers: valid until
/// its next classify(), candidates() or set change. Reuse one PointClassification across calls
/// (its vectors keep their capacity).
struct PointClassification {
  std::span<const PointRecord> all;
  std::vector<std::size_t> begin;  ///< query i's records are all[begin[i], begin[i + 1])
  /// Per query: |slack - the CPU's double slack| <= slack_tol[i] for each of its records
  /// (infinite where slack is not computed: the CPU answer, a non-finite box).
  std::vector<double> slack_tol;
  std::size_t numQueries() const { return begin.empty() ? 0 : begin.size() - 1; }
  std::span<const PointRecord> records(std::size_t i) const {
    return all.subspan(begin[i], begin[i + 1] - begin[i]);
  }
};

/// The GPU answers in float, so it classifies: for each query and each point p of its set, with
/// the double predicate P(p) = "the Euclidean distance from p to the box, as the CPU computes it
/// (raw::toBoxFrame in double), is <= reach" (reach 0: p inside the closed box),
///  - surely outside: P(p) is false; the point is not reported (none that meets P is missed);
///  - sure (PointRecord::band() false): P(p) is true, p is inside the box itself;
///  - band: anything else, a thin shell around the box's faces, for the caller's double test.
/// candidates() returns the reported points of each query as sorted indices. Callers run their
/// exact double test on the band points (and on any point whose contact they compute): results
/// then equal the CPU's bit for bit, and only the test count differs.
///
/// Why the classes are right (cuda/contact_classify.h has the full bound): each set lives on the
/// device as float(p - o) around its own origin o (the centre of its bounding box), so rounding
/// is relative to the set's extent L, not to the distance from the world origin. For a box
/// (centre c, axes a_k, half extents h_k) the float estimate v_k of u_k = a_k . (p - c), three
/// fmaf from rows rounded to float, differs from the CPU's double value by less than E_k / 2,
/// E_k = 2^-22 |a_k|_1 (5L + 4|c - o|_inf) + 2^-40 (h_k + reach) (about 4e-6 m for a set reaching
/// 1 m from its origin, the box within it). Outside means |v_k| > h_k + reach + E_k on some axis: the double
/// u_k is then beyond the box grown by reach on that face, and growing every face by reach
/// contains the Euclidean reach-neighbourhood. Sure means |v_k| <= h_k - E_k on every axis: the
/// double u_k is inside. Thresholds are rounded outward to float. Far from its origin (or for a
/// huge set) a box's band widens with E: more band points, never a wrong class. The band is
/// about 2 E_k thick around each face. (PointSetQuery::kPad, 1e-5 m, is the band GpuChecker's
/// float verdict paths allow for; the classification does not use it.)
///
/// Without a usable device (or after a CUDA failure, reported once on stderr) usesGpu() is false,
/// candidates() returns every point of each set and classify() every point as band: still
/// correct, answered on the CPU.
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

  /// Classifies every point of each query's set (see the class comment), all queries in one
  /// ordered compaction on the device (one kernel launch; MANIPCD_GPU_CLASSIFY=three-step, read
  /// at construction, selects the count / scan / write launches instead: the same records), the
  /// records copied once (written by the kernel into page-locked host memory, grown and written
  /// again when they overflow it). Throws Error on an unknown set id or a negative or non-finite
  /// reach.
  void classify(std::span<const BoxQuery> queries, PointClassification& out) const;

  /// out[i] = sorted indices (within query i's set) of the points classify() reports for
  /// queries[i] (sure and band). Throws as classify().
  void candidates(std::span<const BoxQuery> queries,
                  std::vector<std::vector<std::int64_t>>& out) const;

  /// Point tests the last classify() or candidates() call performed (sum of the queried sets'
  /// sizes).
  std::uint64_t lastTests() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::gpu
