// Swept check: is the straight joint-space motion from q_a to q_b free at EVERY configuration
// on it, not only at the ones looked at? Built on the Checker (and, for many edges at once, on
// any batch check, the GpuChecker's in manipcd/gpu/gpu_swept.h) by subdividing the motion and
// growing the links by a bounded amount.
//
// The argument. The motion is q(t) = q_a + t (q_b - q_a), t in [0, 1]. Take any point p fixed in
// link L (p_L in L's frame, inside L's box grown by `margin`) and write p(t) = X_WL(q(t)) p_L.
//  1. Speed bound. dp/dt = sum over the movable joints j on L's chain of dq_j times
//     (for a revolute j) w_j x (p - o_j), with w_j the unit axis and o_j any point of the axis,
//     or (for a prismatic j) the unit axis. Taking o_j = the origin of joint j's frame,
//     |w_j x (p - o_j)| <= |p - o_j| <= R_jL, where R_jL = sum of |t_PJ| (the translation of each
//     joint origin) of the joints after j down to L + sum of max(|q_a,k|, |q_b,k|) over the
//     prismatic joints k after j (their travel adds to the lever and stays between the two end
//     values on a straight motion) + max over the grown box's corners of |p_L| (|p_L| is convex,
//     so a corner is farthest). R_jL holds for every configuration of the motion.
//     Hence |p(t) - p(s)| <= |t - s| B_L with B_L = sum_j |dq_j| R_jL (prismatic: R = 1).
//  2. Covering. With n pieces, every t lies within 1/(2n) of a checked parameter t_k = k/n,
//     so |p(t) - p(t_k)| <= B_L / (2n) <= delta once n >= max_L B_L / (2 delta).
//  3. Obstacles. Suppose a sample s lies in L's box grown by `margin` at some q(t): s = p(t) for
//     such a p_L. Then s is within delta of p(t_k), which lies in L's box grown by `margin` at
//     q(t_k); so s lies in that box grown by a ball of radius delta, which the box with every
//     half-space pushed out by margin + delta contains (the Checker grows each half extent by
//     the margin, i.e. pushes every face out, a superset of the Minkowski sum with a ball).
//     Checking every t_k with margin + delta therefore finds s. The same holds for the exact
//     obstacle solid in place of s under Request::certified, whose own argument (covering radius,
//     containment) then makes the guarantee hold against the exact geometry.
//  4. Self pairs in I. Only the joints between links a and b move them relative to each other:
//     in the frame of their lowest common ancestor c, a point of a moves at most B_a|c |t - s|
//     with B_a|c the sum of step 1 over the joints below c only (0 when a is c), and likewise
//     for b. A point x common to both grown boxes at q(t) is a body point of each; at the
//     nearest t_k (in c's frame, then carried to the world by the rigid X_Wc(q(t_k))) it lies in
//     a's box grown by margin + B_a|c / (2n) and in b's grown by margin + B_b|c / (2n), so the
//     box test (the Checker's separating axes, obbsOverlapSat) on those boxes sees the pair.
//     Growing each pair by its relative bound, not by delta, matters: neighbouring links such as
//     a forearm and a flange sit permanently closer than 2 delta to each other.
// So a motion reported free is free at every t (with the request's margin, against the sampled
// model, or the exact geometry in certified mode). The converse does not hold: the check is
// conservative by delta. A motion reported colliding has a checked configuration that collides
// with the enlarged margin, which need not be a real collision.
//
// Round-off: the bound is computed in double precision and used as an upper bound with a
// relative 1e-9 and 1e-12 m added; the GPU path (float) adds kGpuSlack to the margin.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/robot/robot_model.h"

namespace manipcd {

/// Options of the swept check.
struct SweptOptions {
  /// delta (metres): the most any link point of the motion may be from the same body point at a
  /// checked configuration, and so the extra margin the checked configurations are tested with.
  /// Smaller delta: fewer false "colliding" answers next to obstacles, more configurations.
  /// <= 0 picks defaultSweptDelta(scene).
  double delta = 0.0;
  /// Threads for Checker::checkBatch (<= 0: hardware concurrency). 1 suits a planner that calls
  /// the check thousands of times (no thread start per call).
  int threads = 1;
  /// Single-edge check: configurations per checkBatch call, in order of t; the check stops after
  /// the first chunk that holds a collision.
  std::size_t chunk = 32;
  /// Refuse (Error) a motion that would need more configurations than this.
  std::size_t max_configurations = std::size_t{1} << 22;
};

/// What the swept check found for one motion q_a -> q_b.
struct SweptResult {
  bool colliding = false;
  /// Parameter t in [0, 1] of the first checked configuration that collides (with margin +
  /// delta); -1 when free.
  double first_colliding_t = -1.0;
  /// The motion is free on [0, last_free_t] by the argument above (checked configurations
  /// 0..k-1 cover it); 1 when free, 0 when q_a itself fails.
  double last_free_t = 1.0;
  std::size_t configurations_checked = 0;
  std::size_t pieces = 0;  ///< n; the checked parameters are k / n, k = 0..n (only 0 when n = 0)
  /// max over links of B_L: a bound (metres) on the path length of any point of any link box
  /// grown by the request's margin over the whole motion.
  double displacement_bound = 0.0;
  double delta = 0.0;         ///< the delta used
  /// Margin of the obstacle tests: request.margin + delta (+ kGpuSlack on the GPU). Self pairs
  /// get request.margin + their relative bounds / (2n) (step 4), at most delta more.
  double checked_margin = 0.0;
};

/// Added to the margin when the GpuChecker answers on the device: its float arithmetic may flip
/// a verdict for a sample within about 1e-5 m of a box face (include/manipcd/gpu/gpu_checker.h).
inline constexpr double kGpuSlack = 2e-5;

/// min(smallest covering radius over the scene's obstacles, 0.01 m), at least 1e-4 m: delta at
/// the size of the sampling's own resolution, so the swept check costs about what the sampling
/// already lets through.
double defaultSweptDelta(const Scene& scene);

/// B_L for every collision link (RobotModel::collisionLinks() order): a bound on the path length
/// of every point of L's box grown by `margin` along the straight motion q_a -> q_b (radians /
/// metres, sizes numDof(), finite; not limit-checked). See step 1 of the argument.
std::vector<double> sweptDisplacementBounds(const RobotModel& robot, std::span<const double> q_a,
                                            std::span<const double> q_b, double margin);

/// Swept check of one motion with the CPU Checker. request.contacts is ignored (verdicts only);
/// q_a and q_b must be valid configurations (as for Checker::check). Throws Error on a size
/// mismatch, non-finite values, a bad margin, or more than options.max_configurations.
SweptResult checkMotion(const Checker& checker, std::span<const double> q_a,
                        std::span<const double> q_b, const Request& request = {},
                        const SweptOptions& options = {});

/// E motions at once, row-major (q_from.size() == q_to.size() == E * numDof()): all their
/// configurations go to one Checker::checkBatch call (no early exit), so that throughput, not
/// latency, counts. Every edge uses the same delta; result[e] is what checkMotion gives edge e
/// with that delta (first_colliding_t, last_free_t as there, configurations_checked = n_e + 1).
std::vector<SweptResult> checkMotions(const Checker& checker, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request = {},
                                      const SweptOptions& options = {});

/// The batch check under checkMotions: writes verdicts[i] (nonzero: colliding with an obstacle)
/// for the i-th configuration of q (row-major, numDof() values each) under `request` (margin
/// already grown, self_collision off, contacts off). The hook through which a backend above the
/// collision stage runs the swept check: the GPU's is checkMotions(const gpu::GpuChecker&, ...)
/// in include/manipcd/gpu/gpu_swept.h.
using SweptBatchCheck = std::function<void(std::span<const double> q,
                                           std::span<std::uint8_t> verdicts,
                                           const Request& request)>;

/// checkMotions with the obstacle verdicts from `batch` instead of checker.checkBatch: `checker`
/// gives the robot, the scene's default delta and the self pairs (tested here, in double);
/// `extra_margin` (>= 0, e.g. kGpuSlack for a float backend) is added to the obstacle margin.
std::vector<SweptResult> checkMotions(const Checker& checker, const SweptBatchCheck& batch,
                                      double extra_margin, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request = {},
                                      const SweptOptions& options = {});

}  // namespace manipcd
