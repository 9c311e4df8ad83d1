// Swept check by bounded subdivision; the argument is in include/manipcd/collision/swept.h.
#include "manipcd/collision/swept.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "manipcd/core/error.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/robot/kinematics.h"

namespace manipcd {

namespace {

constexpr double kMinDelta = 1e-4;
constexpr double kDefaultMaxDelta = 0.01;

void checkInputs(const RobotModel& robot, std::span<const double> q_a,
                 std::span<const double> q_b, const char* what) {
  const std::size_t dof = static_cast<std::size_t>(robot.numDof());
  if (q_a.size() != dof || q_b.size() != dof)
    fail(what, "configurations have " + std::to_string(q_a.size()) + " and " +
                   std::to_string(q_b.size()) + " values, robot has " + std::to_string(dof) +
                   " joints");
  for (std::size_t i = 0; i < dof; ++i)
    if (!std::isfinite(q_a[i]) || !std::isfinite(q_b[i]))
      fail(what, "configuration value " + std::to_string(i) + " is not finite");
}

double chooseDelta(const Checker& checker, const SweptOptions& options) {
  if (!(options.delta > 0.0)) return defaultSweptDelta(checker.scene());
  if (!std::isfinite(options.delta)) fail("SweptOptions::delta", "must be finite");
  return options.delta;
}

// max_L B_L, rounded up so that round-off in the sum cannot make it a hair too small; 0 only
// for a motion that moves no link at all.
double motionBound(const RobotModel& robot, std::span<const double> q_a,
                   std::span<const double> q_b, double margin) {
  double b = 0.0;
  for (double b_L : sweptDisplacementBounds(robot, q_a, q_b, margin)) b = std::max(b, b_L);
  return b > 0.0 ? b * (1.0 + 1e-9) + 1e-12 : 0.0;
}

std::size_t piecesFor(double bound, double delta, std::size_t max_configurations,
                      const char* what) {
  if (bound == 0.0) return 0;
  const double n = std::ceil(bound / (2.0 * delta));
  if (!(n + 1.0 <= static_cast<double>(max_configurations)))
    fail(what, "motion needs " + std::to_string(n + 1.0) + " configurations (bound " +
                   std::to_string(bound) + " m, delta " + std::to_string(delta) +
                   " m), more than max_configurations");
  return static_cast<std::size_t>(n);
}

// Configuration k of n along the motion, the end exactly q_b. Same formula as OMPL's
// RealVectorStateSpace::interpolate.
void interpolate(std::span<const double> q_a, std::span<const double> q_b, std::size_t k,
                 std::size_t n, double* out) {
  if (n == 0) {
    std::copy(q_a.begin(), q_a.end(), out);
    return;
  }
  if (k == n) {
    std::copy(q_b.begin(), q_b.end(), out);
    return;
  }
  const double t = static_cast<double>(k) / static_cast<double>(n);
  for (std::size_t i = 0; i < q_a.size(); ++i) out[i] = q_a[i] + (q_b[i] - q_a[i]) * t;
}

void recordHit(SweptResult& r, std::size_t k, std::size_t n) {
  r.colliding = true;
  r.first_colliding_t = n == 0 ? 0.0 : static_cast<double>(k) / static_cast<double>(n);
  r.last_free_t = k == 0 ? 0.0 : static_cast<double>(k - 1) / static_cast<double>(n);
}

// B_L restricted to the joints below link `above` (-1: every joint): the bound on how far a
// point of L's grown box moves in the frame of `above` (step 1 of the argument in swept.h).
double linkBound(const RobotModel& robot, int l, int above, std::span<const double> q_a,
                 std::span<const double> q_b, double margin) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  const Obb& box_L = *links[l].obb_L;
  // Farthest corner of the grown box from L's origin.
  double lever = 0.0;
  for (int s = 0; s < 8; ++s) {
    const Vec3 u((s & 1 ? 1.0 : -1.0) * (box_L.half_extents.x() + margin),
                 (s & 2 ? 1.0 : -1.0) * (box_L.half_extents.y() + margin),
                 (s & 4 ? 1.0 : -1.0) * (box_L.half_extents.z() + margin));
    lever = std::max(lever, (box_L.X_FB * u).norm());
  }
  // Up the chain: each joint's lever is what lies below it; then its own offset (and travel)
  // joins the lever of the joints above.
  double bound = 0.0;
  for (int link = l; link != above && links[link].parent_joint >= 0;) {
    const Joint& j = joints[links[link].parent_joint];
    double travel = 0.0;
    if (j.dof >= 0) {
      const double dq = std::fabs(q_b[j.dof] - q_a[j.dof]);
      if (j.type == JointType::kRevolute) bound += dq * lever;
      if (j.type == JointType::kPrismatic) {
        bound += dq;
        travel = std::max(std::fabs(q_a[j.dof]), std::fabs(q_b[j.dof]));
      }
    }
    lever += j.X_PJ.translation().norm() + travel;
    link = j.parent_link;
  }
  return bound;
}

double roundUp(double b) { return b > 0.0 ? b * (1.0 + 1e-9) + 1e-12 : 0.0; }

// Links from l up to the root, l first.
std::vector<int> ancestry(const RobotModel& robot, int l) {
  std::vector<int> up{l};
  while (robot.links()[up.back()].parent_joint >= 0)
    up.push_back(robot.joints()[robot.links()[up.back()].parent_joint].parent_link);
  return up;
}

// One pair of I for one motion: the bounds of each link's motion relative to their lowest
// common ancestor c (step 4 of the argument), which only the joints between them move.
struct SelfPair {
  int a = -1, b = -1;
  double bound_a = 0.0, bound_b = 0.0;
};

std::vector<SelfPair> selfPairs(const RobotModel& robot, std::span<const double> q_a,
                                std::span<const double> q_b, double margin) {
  std::vector<SelfPair> out;
  for (const auto& [a, b] : robot.selfCollisionPairs()) {
    const std::vector<int> up_a = ancestry(robot, a), up_b = ancestry(robot, b);
    int c = -1;
    for (int x : up_a)
      if (std::find(up_b.begin(), up_b.end(), x) != up_b.end()) {
        c = x;
        break;
      }
    out.push_back({a, b, roundUp(linkBound(robot, a, c, q_a, q_b, margin)),
                   roundUp(linkBound(robot, b, c, q_a, q_b, margin))});
  }
  return out;
}

// Self-collision at one checked configuration of a motion cut into n pieces: each link of a
// pair grown by margin + its relative bound / (2n), then the Checker's own box test (SAT).
bool selfHit(const RobotModel& robot, std::span<const double> q, const std::vector<SelfPair>& pairs,
             std::size_t n, double margin) {
  if (pairs.empty()) return false;
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  const double scale = n == 0 ? 0.0 : 0.5 / static_cast<double>(n);
  for (const SelfPair& p : pairs) {
    Obb A = robot.links()[p.a].obb_L->transformed(X_WL[p.a]);
    Obb B = robot.links()[p.b].obb_L->transformed(X_WL[p.b]);
    A.half_extents.array() += margin + p.bound_a * scale;
    B.half_extents.array() += margin + p.bound_b * scale;
    if (obbsOverlapSat(A, B)) return true;
  }
  return false;
}

std::vector<SweptResult> sweepMany(const RobotModel& robot, double delta, double slack,
                                   std::span<const double> q_from, std::span<const double> q_to,
                                   const Request& request, const SweptOptions& options,
                                   const SweptBatchCheck& batch) {
  const char* what = "checkMotions";
  const std::size_t dof = static_cast<std::size_t>(robot.numDof());
  if (q_from.size() != q_to.size() || dof == 0 || q_from.size() % dof != 0)
    fail(what, "edge arrays of " + std::to_string(q_from.size()) + " and " +
                   std::to_string(q_to.size()) + " values are not E configurations of " +
                   std::to_string(dof) + " joints each");
  if (!(request.margin >= 0.0) || !std::isfinite(request.margin))
    fail(what, "margin must be a finite value >= 0");
  const std::size_t edges = q_from.size() / dof;
  std::vector<SweptResult> out(edges);
  std::vector<std::size_t> first(edges + 1, 0);
  for (std::size_t e = 0; e < edges; ++e) {
    const auto a = q_from.subspan(e * dof, dof), b = q_to.subspan(e * dof, dof);
    checkInputs(robot, a, b, what);
    SweptResult& r = out[e];
    r.displacement_bound = motionBound(robot, a, b, request.margin);
    r.delta = delta;
    r.checked_margin = request.margin + delta + slack;
    r.pieces = piecesFor(r.displacement_bound, delta, options.max_configurations, what);
    r.configurations_checked = r.pieces + 1;
    first[e + 1] = first[e] + r.configurations_checked;
    if (first[e + 1] > options.max_configurations)
      fail(what, std::to_string(first[e + 1]) + " configurations in all, more than "
                                                "max_configurations");
  }
  std::vector<double> q(first[edges] * dof);
  for (std::size_t e = 0; e < edges; ++e)
    for (std::size_t k = 0; k <= out[e].pieces; ++k)
      interpolate(q_from.subspan(e * dof, dof), q_to.subspan(e * dof, dof), k, out[e].pieces,
                  q.data() + (first[e] + k) * dof);
  // Obstacles through the batch, self pairs here with their own (relative) growth.
  Request req = request;
  req.contacts = ContactMode::kNone;
  req.margin = request.margin + delta + slack;
  req.self_collision = false;
  std::vector<std::uint8_t> verdict(first[edges], 0);
  batch(q, verdict, req);
  for (std::size_t e = 0; e < edges; ++e) {
    const auto a = q_from.subspan(e * dof, dof), b = q_to.subspan(e * dof, dof);
    const std::vector<SelfPair> pairs =
        request.self_collision ? selfPairs(robot, a, b, request.margin) : std::vector<SelfPair>{};
    for (std::size_t k = 0; k <= out[e].pieces; ++k) {
      const std::span<const double> qk(q.data() + (first[e] + k) * dof, dof);
      if (verdict[first[e] + k] || selfHit(robot, qk, pairs, out[e].pieces, request.margin)) {
        recordHit(out[e], k, out[e].pieces);
        break;
      }
    }
  }
  return out;
}

}  // namespace

double defaultSweptDelta(const Scene& scene) {
  double delta = kDefaultMaxDelta;
  for (const Obstacle& o : scene.obstacles)
    if (std::isfinite(o.samples.covering_radius) && o.samples.covering_radius > 0.0)
      delta = std::min(delta, o.samples.covering_radius);
  return std::max(delta, kMinDelta);
}

std::vector<double> sweptDisplacementBounds(const RobotModel& robot, std::span<const double> q_a,
                                            std::span<const double> q_b, double margin) {
  checkInputs(robot, q_a, q_b, "sweptDisplacementBounds");
  if (!(margin >= 0.0) || !std::isfinite(margin))
    fail("sweptDisplacementBounds", "margin must be a finite value >= 0");
  std::vector<double> bounds;
  bounds.reserve(robot.collisionLinks().size());
  for (int l : robot.collisionLinks()) bounds.push_back(linkBound(robot, l, -1, q_a, q_b, margin));
  return bounds;
}

SweptResult checkMotion(const Checker& checker, std::span<const double> q_a,
                        std::span<const double> q_b, const Request& request,
                        const SweptOptions& options) {
  const char* what = "checkMotion";
  const RobotModel& robot = checker.robot();
  checkInputs(robot, q_a, q_b, what);
  if (!(request.margin >= 0.0) || !std::isfinite(request.margin))
    fail(what, "margin must be a finite value >= 0");
  SweptResult r;
  r.delta = chooseDelta(checker, options);
  r.displacement_bound = motionBound(robot, q_a, q_b, request.margin);
  r.pieces = piecesFor(r.displacement_bound, r.delta, options.max_configurations, what);
  r.checked_margin = request.margin + r.delta;
  Request req = request;
  req.contacts = ContactMode::kNone;
  req.margin = r.checked_margin;
  req.self_collision = false;
  const std::vector<SelfPair> pairs =
      request.self_collision ? selfPairs(robot, q_a, q_b, request.margin) : std::vector<SelfPair>{};

  const std::size_t dof = q_a.size();
  const std::size_t total = r.pieces + 1;
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  thread_local std::vector<double> q;
  for (std::size_t k0 = 0; k0 < total; k0 += chunk) {
    const std::size_t m = std::min(chunk, total - k0);
    q.resize(m * dof);
    for (std::size_t i = 0; i < m; ++i) interpolate(q_a, q_b, k0 + i, r.pieces, q.data() + i * dof);
    const std::vector<std::uint8_t> verdict =
        checker.checkBatch(std::span<const double>(q.data(), m * dof), req, options.threads);
    r.configurations_checked += m;
    for (std::size_t i = 0; i < m; ++i)
      if (verdict[i] || selfHit(robot, std::span<const double>(q.data() + i * dof, dof), pairs,
                                r.pieces, request.margin)) {
        recordHit(r, k0 + i, r.pieces);
        return r;
      }
  }
  return r;
}

std::vector<SweptResult> checkMotions(const Checker& checker, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request,
                                      const SweptOptions& options) {
  return sweepMany(checker.robot(), chooseDelta(checker, options), 0.0, q_from, q_to, request,
                   options,
                   [&](std::span<const double> q, std::span<std::uint8_t> v, const Request& req) {
                     const std::vector<std::uint8_t> r = checker.checkBatch(q, req, options.threads);
                     std::copy(r.begin(), r.end(), v.begin());
                   });
}

std::vector<SweptResult> checkMotions(const Checker& checker, const SweptBatchCheck& batch,
                                      double extra_margin, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request,
                                      const SweptOptions& options) {
  if (!(extra_margin >= 0.0) || !std::isfinite(extra_margin))
    fail("checkMotions", "extra margin must be a finite value >= 0");
  return sweepMany(checker.robot(), chooseDelta(checker, options), extra_margin, q_from, q_to,
                   request, options, batch);
}

}  // namespace manipcd
