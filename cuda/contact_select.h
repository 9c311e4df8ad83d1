// The host side of the GPU contact path (GpuChecker::check with contacts, certified mode, or
// balls): the box queries of one configuration, and, from the device's classification of their
// samples, the candidates that the CPU's own completion (CandidateAccess::completePoints) needs
// for the request's contact mode. Every decision and every contact is then the CPU's, in
// double, so results equal Checker::check's bit for bit; the classification only says which
// samples the CPU may skip. Buffers are kept between calls (no allocation once large enough).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "collision/candidate_check.h"
#include "collision/point_box_kernel.h"
#include "manipcd/collision/checker.h"
#include "manipcd/gpu/point_set_query.h"

namespace manipcd::gpu::detail {

/// The (collision link, obstacle) queries of one configuration, in the CPU's order (slots, then
/// obstacles): the link box grown by the margin, the obstacle's reach (CandidateAccess::reach).
/// A pair whose box, grown by margin, reach and `pad`, misses the world bounds of the obstacle's
/// samples has no query (no sample can meet it; certified containment is decided by the CPU for
/// every pair).
struct ContactQueries {
  std::vector<BoxQuery> queries;
  std::vector<int> slot_query;  ///< [slot * num_obstacles + obstacle]: query index, or -1
  std::size_t num_obstacles = 0;

  /// boxes: CandidateAccess::rawBoxes; obstacle_aabb: 6 per obstacle (lo xyz, hi xyz).
  void build(const Checker& cpu, std::span<const raw::BoxW<double>> boxes,
             std::span<const double> obstacle_aabb, const Request& r, double pad) {
    num_obstacles = obstacle_aabb.size() / 6;
    queries.clear();
    slot_query.assign(boxes.size() * num_obstacles, -1);
    for (std::size_t li = 0; li < boxes.size(); ++li) {
      const raw::BoxW<double>& b = boxes[li];
      for (std::size_t o = 0; o < num_obstacles; ++o) {
        const double reach =
            manipcd::detail::CandidateAccess::reach(cpu, static_cast<int>(o), r.certified);
        bool apart = false;
        for (int j = 0; j < 3 && !apart; ++j) {
          double e = pad;
          for (int k = 0; k < 3; ++k) e += std::fabs(b.axis[k][j]) * (b.h[k] + r.margin + reach);
          apart =
              b.c[j] + e < obstacle_aabb[6 * o + j] || b.c[j] - e > obstacle_aabb[6 * o + 3 + j];
        }
        if (apart) continue;
        BoxQuery q;
        for (int k = 0; k < 3; ++k) {
          q.c[k] = b.c[k];
          q.h[k] = b.h[k] + r.margin;  // grown(): the CPU's box, bit for bit
          for (int j = 0; j < 3; ++j) q.axis[k][j] = b.axis[k][j];
        }
        q.reach = reach;
        q.set = static_cast<int>(o);
        slot_query[li * num_obstacles + o] = static_cast<int>(queries.size());
        queries.push_back(q);
      }
    }
  }
  int query(std::size_t slot, int obstacle) const {
    return slot_query[slot * num_obstacles + static_cast<std::size_t>(obstacle)];
  }
};

/// Per query, the sorted sample indices the CPU's completion is given: a subset of the
/// classification's records (so of every sample that may meet the pair's predicate) that yields
/// the same result as all of them, for the contact mode:
///  - kAll: every record (each contact is wanted, and computing its depth is deciding it);
///  - kNone: one sure record where there is one (it meets the predicate: the pair collides),
///    else every record;
///  - kPerPair: where there is a sure record, the records whose float slack is at least
///    M - 2 tol (M: the largest float slack of a sure record, tol: the query's slack_tol), else
///    every record.
/// Why kPerPair keeps the CPU's contact: the CPU keeps, of the samples meeting the predicate,
/// the first in point order of least depth. Let s be the sure record of float slack M; it meets
/// the predicate with double slack ds(s) > 0. A sample h that can be kept has depth(h) <=
/// depth(s), hence ds(h) >= ds(s) - δ: with δ = 0 where depth = -slack (plain points, certified
/// mode); for balls of radius r, depth = -slack - r inside the box and distance - r outside,
/// > -r, so ties come from rounding alone and δ <= 2^-50 (r + slack), far below tol. The float
/// slacks are within tol / 2 of the double ones, so slack(h) >= ds(h) - tol / 2 >=
/// ds(s) - δ - tol / 2 >= M - tol - δ > M - 2 tol: h is kept, and so is every sample tied with
/// it. A NaN slack is always kept.
class ContactCandidates {
 public:
  void select(const PointClassification& c, ContactMode mode) {
    const std::size_t n = c.numQueries();
    flat_.clear();
    begin_.assign(n + 1, 0);
    band_ = 0;
    for (std::size_t i = 0; i < n; ++i) {
      begin_[i] = flat_.size();
      const std::span<const PointRecord> rec = c.records(i);
      float best = -std::numeric_limits<float>::infinity();
      std::size_t first_sure = rec.size();
      for (std::size_t k = 0; k < rec.size(); ++k) {
        if (rec[k].band()) {
          ++band_;
          continue;
        }
        if (first_sure == rec.size()) first_sure = k;
        best = std::fmax(best, rec[k].slack);
      }
      const bool sure = first_sure < rec.size();
      if (mode == ContactMode::kNone && sure) {
        flat_.push_back(rec[first_sure].point());
      } else if (mode == ContactMode::kPerPair && sure) {
        const double keep_from = static_cast<double>(best) - 2.0 * c.slack_tol[i];
        for (const PointRecord& r : rec)
          if (!(static_cast<double>(r.slack) < keep_from)) flat_.push_back(r.point());
      } else {
        for (const PointRecord& r : rec) flat_.push_back(r.point());
      }
    }
    begin_[n] = flat_.size();
  }
  std::span<const std::int64_t> operator()(std::size_t query) const {
    return {flat_.data() + begin_[query], begin_[query + 1] - begin_[query]};
  }
  /// Candidates handed to the CPU in all, and band records seen, by the last select().
  std::size_t size() const { return flat_.size(); }
  std::size_t band() const { return band_; }

 private:
  std::vector<std::int64_t> flat_;
  std::vector<std::size_t> begin_;
  std::size_t band_ = 0;
};

}  // namespace manipcd::gpu::detail
