#include "manipcd/collision/checker.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <exception>
#include <mutex>
#include <optional>

#include "collision/batch_lanes.h"
#include "collision/candidate_check.h"
#include "collision/link_box_chain.h"
#include "collision/narrow_phase/narrow_phase.h"
#include "collision/point_box_kernel.h"
#include "collision/point_index.h"
#include "manipcd/core/error.h"
#include "manipcd/core/parallel.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/robot/kinematics.h"
#include "scene/point_cloud.h"

namespace manipcd {

const char* methodName(Method m) {
  switch (m) {
    case Method::kExact: return "exact";
    case Method::kLp: return "lp";
    case Method::kPoints: return "points";
    case Method::kLinkPoints: return "link-points";
  }
  return "?";
}

Method parseMethod(const std::string& name) {
  for (Method m : {Method::kExact, Method::kLp, Method::kPoints, Method::kLinkPoints})
    if (name == methodName(m)) return m;
  fail("--method",
       "unknown method '" + name + "' (expected exact, lp, points or link-points)");
}

namespace {

Obb inflated(Obb box, double margin) {
  box.half_extents.array() += margin;
  return box;
}

// Obstacle masks per thread, so that the hot path does not allocate.
std::vector<std::uint64_t>& maskScratch(std::size_t words) {
  thread_local std::vector<std::uint64_t> mask;
  if (mask.size() < words) mask.resize(words);
  return mask;
}

}  // namespace

struct Checker::Impl {
  RobotModel robot;
  Scene scene;
  std::vector<int> links;            // collision links
  std::vector<Obb> obb_L;            // per collision link, in its link frame
  // Method IV-A: link surface points in link frames, built on first use.
  mutable std::once_flag link_points_once;
  mutable std::vector<PointsSoA> link_points_L;

  LinkBoxChain chain;
  PointIndex index;                         // broadphase and the samples' trees
  std::vector<narrow::ObstacleShape> shapes;  // per obstacle, in W
  std::vector<std::pair<std::size_t, std::size_t>> self_slots;  // I as collision-link slots
  std::vector<double> self_reach2;  // per pair at margin 0: (r_a + r_b + 1e-6)^2, r = |h|
  std::vector<double> obstacle_reach;  // per obstacle: covering radius + slack (certified mode)
  double max_reach = 0.0;
  std::string uncertifiable;     // first obstacle without a covering-radius bound, if any
  std::string first_cloud;       // first point-cloud obstacle, if any (no solid for kLp etc.)

  // The batch path's view of the obstacles (lanes::Plan): boxes decided in lanes.
  std::vector<std::uint8_t> lane_box;
  std::vector<raw::BoxW<double>> lane_obstacle_box;
  std::vector<double> lane_tol;
  std::vector<std::uint32_t> lane_self_slots;
  std::vector<std::uint32_t> lane_group_first, lane_group_members;  // lanes::Plan's groups

  using RawBoxes = std::vector<raw::BoxW<double>>;
  using Candidates = detail::CandidateAccess::Candidates;

  void validate(std::span<const double> q, const Request& request) const;
  void buildLinkPoints() const;
  /// Every (link, obstacle) pair through the narrow phase (methods kExact and kPoints, certified
  /// or not): culled by the index when use_index, sample scans restricted to a device filter's
  /// candidates when given, else every pair and every sample.
  void checkObstacles(const RawBoxes& box_W, const Request& req, bool use_index,
                      const Candidates* candidates, Result& out) const;
  void checkSelf(const RawBoxes& box_W, const Request& req, bool use_lp, Result& out) const;
  void checkSelfIndexed(const RawBoxes& box_W, const Request& req, Result& out) const;
  /// Self pair p's bounding-sphere reach squared at `margin` (the spheres' test of
  /// checkSelfIndexed, for the given half extents).
  double selfReach2(std::size_t p, const double* ha, const double* hb, double margin) const;
  /// Splits the obstacles into groups of neighbours for the batch path's cull (lane_group_*).
  void groupObstacles();
  /// Per-call storage of a plan: the self pairs' reach and the groups' AABBs.
  struct LaneScratch {
    std::vector<double> reach2, group_aabb;
    std::vector<float> aabb_f, group_aabb_f;
  };
  /// The batch kernel's plan for `req` (scratch filled for req.margin and the index's current
  /// bounds), or false when the lanes cannot serve it (method, mode, sizes).
  bool lanePlan(const Request& req, lanes::Plan& plan, LaneScratch& scratch) const;
  /// checkBatch with `kernel` (width 1: check() per row).
  std::vector<std::uint8_t> batch(const Checker& self, std::span<const double> q_rowmajor,
                                  const Request& request, int threads,
                                  const lanes::KernelInfo& kernel, std::size_t* in_lanes,
                                  std::span<PairHit> first) const;
  /// Verdicts of rows [lo, hi) into v: lanes of `kernel` where it runs, check() for the rest.
  /// Returns how many rows the lanes decided.
  std::size_t batchRange(std::span<const double> q, std::size_t lo, std::size_t hi, const Request& req,
                  const lanes::KernelInfo& kernel, const lanes::Plan* plan,
                  std::vector<std::uint8_t>& v, std::span<PairHit> first,
                  const Checker& self) const;
  void checkLinkPoints(const std::vector<Iso3>& X_WL, const Request& req, Result& out) const;
  void checkLp(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  /// updatePointCloud's two steps: the checks and the copy (nothing changes when they throw),
  /// then the cloud's part of the index and its AABB.
  /// replaceCloudPoints leaves the cloud's bounds in cloud_pending until rebuildCloud (or
  /// rebuildPendingClouds, for GpuChecker, which defers the rebuild) consumes them.
  CloudBounds replaceCloudPoints(int obstacle, const PointsSoA& points_W);
  void rebuildCloud(int obstacle, const CloudBounds& bounds);
  void rebuildPendingClouds();
  /// Per obstacle, the bounds of a cloud replaced but not yet rebuilt: its index still holds an
  /// older frame (so a bad frame must not be copied over it before it is checked).
  std::vector<std::optional<CloudBounds>> cloud_pending;
};

void Checker::Impl::checkObstacles(const RawBoxes& box_W, const Request& req, bool use_index,
                                   const Candidates* candidates, Result& out) const {
  const narrow::PairQuery query{narrow::modeOf(req), req.contacts, req.max_contacts};
  const std::size_t no = scene.obstacles.size();
  const std::size_t words = index.numMaskWords();
  std::uint64_t* masks = nullptr;
  if (use_index) {
    masks = maskScratch(words * links.size()).data();
    // Every sample within reach of the box lies in the box grown by reach (certified mode).
    const double grow = query.mode == narrow::Mode::kCertified ? max_reach : 0.0;
    index.candidatesAll(box_W.data(), links.size(), req.margin, grow, masks);
  }
  for (std::size_t li = 0; li < links.size(); ++li) {
    const raw::BoxW<double> b = grown(box_W[li], req.margin);
    const int link = links[li];
    for (std::size_t oi = 0; oi < no; ++oi) {
      if (masks && !(masks[li * words + oi / 64] >> (oi % 64) & 1)) continue;
      const int obstacle = static_cast<int>(oi);
      narrow::Samples samples;
      if (use_index) {
        samples = index.samples(scene, obstacle);
      } else {
        const SurfaceSamples& ss = scene.obstacles[oi].samples;
        samples.points = &ss.points;
        samples.covering_radius = ss.covering_radius;
        samples.covering_radius_is_bound = ss.covering_radius_is_bound;
        if (candidates) {
          samples.candidates = (*candidates)(li, obstacle);
          samples.use_candidates = true;
        }
      }
      if (narrow::decidePair(b, shapes[oi], samples, query, link, obstacle, out) &&
          req.contacts == ContactMode::kNone)
        return;
    }
  }
}

void Checker::Impl::buildLinkPoints() const {
  link_points_L.assign(links.size(), {});
  // Meshes exported from CAD have long thin triangles, so subdividing every triangle n times
  // gives very uneven points; seeded area sampling at about one point per square centimetre is
  // even and deterministic.
  constexpr double kLinkPointSpacing = 0.01;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Link& link = robot.links()[links[i]];
    for (const LinkMesh& vis : link.visuals) {
      const PolygonMesh mesh = loadMeshFile(vis.file, vis.scale).transformed(vis.X_LM);
      SamplingOptions opts;
      opts.method = SamplingOptions::Method::kUniformArea;
      opts.count = static_cast<std::size_t>(
          std::ceil(mesh.area() / (kLinkPointSpacing * kLinkPointSpacing)));
      opts.seed = 1 + i;
      const SurfaceSamples s = sampleSurface(mesh, opts, vis.file.string());
      for (std::size_t k = 0; k < s.points.size(); ++k) link_points_L[i].push_back(s.points[k]);
    }
    // A link without a mesh is represented by its box surface, so IV-A still sees it.
    if (link.visuals.empty()) {
      const std::array<Vec3, 8> c = obb_L[i].corners();
      for (const Vec3& p : c) link_points_L[i].push_back(p);
    }
  }
}

void Checker::Impl::checkLinkPoints(const std::vector<Iso3>& X_WL, const Request& req,
                                    Result& out) const {
  std::call_once(link_points_once, [this] { buildLinkPoints(); });
  std::vector<Vec3> p_W;
  for (std::size_t li = 0; li < links.size(); ++li) {
    // Paper eq. 7: move the link's points once per link, then test them against every obstacle.
    const Iso3& X = X_WL[links[li]];
    const PointsSoA& pts_L = link_points_L[li];
    p_W.resize(pts_L.size());
    for (std::size_t i = 0; i < pts_L.size(); ++i) p_W[i] = X * pts_L[i];
    for (std::size_t oi = 0; oi < scene.obstacles.size(); ++oi) {
      const Polyhedron& P = scene.obstacles[oi].polyhedron_W;
      const Eigen::Index planes = P.A.rows();
      narrow::PairContacts pair({narrow::Mode::kPoints, req.contacts, req.max_contacts}, out);
      for (std::size_t i = 0; i < p_W.size(); ++i) {
        ++out.tests;
        // The margin grows the link, which is the same as growing the obstacle for its points.
        double slack = -std::numeric_limits<double>::infinity();
        Eigen::Index face = 0;
        for (Eigen::Index k = 0; k < planes && slack <= req.margin; ++k) {
          const double s = P.A.row(k).dot(p_W[i]) - P.b[k];
          if (s > slack) {
            slack = s;
            face = k;
          }
        }
        slack -= req.margin;
        if (slack > 0) continue;
        if (req.contacts == ContactMode::kNone) {
          out.colliding = true;
          out.pairs.push_back({links[li], static_cast<int>(oi), -1});
          return;
        }
        Contact c;
        c.link = links[li];
        c.obstacle = static_cast<int>(oi);
        c.point = static_cast<std::int64_t>(i);
        c.normal_W = P.A.row(face).transpose();
        c.depth = slack;
        c.p_W = p_W[i] - c.normal_W * slack;
        pair.add(c);
      }
      pair.finish(links[li], static_cast<int>(oi));
    }
  }
}

void Checker::Impl::checkLp(const std::vector<Obb>& box_W, const Request& req,
                            Result& out) const {
  for (std::size_t li = 0; li < links.size(); ++li) {
    const Polyhedron P = Polyhedron::fromObb(inflated(box_W[li], req.margin));
    for (std::size_t oi = 0; oi < scene.obstacles.size(); ++oi) {
      ++out.tests;
      const IntersectionResult r = intersectPolyhedra(P, scene.obstacles[oi].polyhedron_W);
      if (!r.intersecting) continue;
      out.colliding = true;
      out.pairs.push_back({links[li], static_cast<int>(oi), -1});
      if (req.contacts == ContactMode::kNone) return;
      Contact c;
      c.link = links[li];
      c.obstacle = static_cast<int>(oi);
      c.p_W = r.witness;
      c.depth = r.depth;
      out.contacts.push_back(c);
    }
  }
}


void Checker::Impl::checkSelf(const RawBoxes& box_W, const Request& req, bool use_lp,
                              Result& out) const {
  const narrow::Mode mode = narrow::modeOf(req);  // decideSelfPair: exact, or the paper's tests
  for (const auto& [sa, sb] : self_slots)
    if (narrow::decideSelfPair(grown(box_W[sa], req.margin), grown(box_W[sb], req.margin), mode,
                               use_lp, req.contacts, links[sa], links[sb], out) &&
        req.contacts == ContactMode::kNone)
      return;
}

void Checker::Impl::checkSelfIndexed(const RawBoxes& box_W, const Request& req,
                                     Result& out) const {
  const narrow::Mode mode = narrow::modeOf(req);  // decideSelfPair: exact, or the paper's tests
  for (std::size_t p = 0; p < self_slots.size(); ++p) {
    const auto [sa, sb] = self_slots[p];
    const raw::BoxW<double>& a0 = box_W[sa];
    const raw::BoxW<double>& b0 = box_W[sb];
    // Bounding spheres first: boxes whose spheres are 1e-6 m apart cannot meet (nor touch
    // within the SAT's or the LP's tolerance).
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) d2 += (a0.c[k] - b0.c[k]) * (a0.c[k] - b0.c[k]);
    const double reach2 = selfReach2(p, a0.h, b0.h, req.margin);
    ++out.tests;
    if (d2 > reach2) continue;
    const raw::BoxW<double> a = grown(a0, req.margin), b = grown(b0, req.margin);
    // Then separating axes on the grown boxes with the same 1e-6 m of slack.
    if (!boxesMayOverlap(a, b, 1e-6)) continue;
    if (narrow::decideSelfPair(a, b, mode, req.contacts != ContactMode::kNone, req.contacts,
                               links[sa], links[sb], out) &&
        req.contacts == ContactMode::kNone)
      return;
  }
}

double Checker::Impl::selfReach2(std::size_t p, const double* ha, const double* hb,
                                 double margin) const {
  if (margin == 0.0) return self_reach2[p];
  double ra2 = 0.0, rb2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    ra2 += (ha[k] + margin) * (ha[k] + margin);
    rb2 += (hb[k] + margin) * (hb[k] + margin);
  }
  const double reach_ab = std::sqrt(ra2) + std::sqrt(rb2) + 1e-6;
  return reach_ab * reach_ab;
}

Checker::Checker(const RobotModel& robot, const Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->robot = robot;
  impl_->scene = scene;
  if (robot.collisionLinks().empty())
    fail(robot.urdfPath().string(), "robot has no link with collision geometry");
  for (int l : robot.collisionLinks()) {
    impl_->links.push_back(l);
    impl_->obb_L.push_back(*robot.links()[l].obb_L);
  }
  Impl& m = *impl_;
  m.chain = LinkBoxChain(m.robot, m.links, m.obb_L);
  m.index = PointIndex(m.scene);
  for (const Obstacle& o : m.scene.obstacles) m.shapes.push_back(narrow::makeObstacleShape(o));
  for (const auto& [a, b] : m.robot.selfCollisionPairs()) {
    const auto slot = [&m](int link) {
      return static_cast<std::size_t>(std::find(m.links.begin(), m.links.end(), link) -
                                      m.links.begin());
    };
    m.self_slots.emplace_back(slot(a), slot(b));
    const double reach_ab =
        m.obb_L[slot(a)].half_extents.norm() + m.obb_L[slot(b)].half_extents.norm() + 1e-6;
    m.self_reach2.push_back(reach_ab * reach_ab);
  }
  for (const Obstacle& o : m.scene.obstacles) {
    const bool bound =
        o.samples.covering_radius_is_bound && std::isfinite(o.samples.covering_radius);
    if (!bound && m.uncertifiable.empty()) m.uncertifiable = o.name;
    const double r = bound ? o.samples.covering_radius + narrow::kCertifiedSlack : 0.0;
    m.obstacle_reach.push_back(r);
    m.max_reach = std::max(m.max_reach, r);
    if (o.cloud_radius && m.first_cloud.empty()) m.first_cloud = o.name;
  }
  for (const narrow::ObstacleShape& sh : m.shapes) {
    m.lane_box.push_back(sh.kind == narrow::ObstacleShape::Kind::kBox ? 1 : 0);
    m.lane_obstacle_box.push_back(sh.box);
    m.lane_tol.push_back(sh.tolerance());
  }
  m.groupObstacles();
  for (const auto& [a, b] : m.self_slots) {
    m.lane_self_slots.push_back(static_cast<std::uint32_t>(a));
    m.lane_self_slots.push_back(static_cast<std::uint32_t>(b));
  }
}

namespace {
const char* const kUpdateWhat = "Checker::updatePointCloud";

// The checks of updatePointCloud that read no coordinate, before anything changes: the obstacle,
// the frame's shape and the scene's total.
Obstacle& cloudToReplace(Scene& scene, int obstacle, const PointsSoA& points_W) {
  const std::string what = kUpdateWhat;
  if (obstacle < 0 || static_cast<std::size_t>(obstacle) >= scene.obstacles.size())
    fail(what, "no obstacle " + std::to_string(obstacle) + " (the scene has " +
                   std::to_string(scene.obstacles.size()) + ")");
  Obstacle& o = scene.obstacles[static_cast<std::size_t>(obstacle)];
  if (!o.cloud_radius) fail(what, "obstacle '" + o.name + "' is not a point cloud");
  checkPointCloudShape(points_W, what + ": obstacle '" + o.name + "'");
  const std::size_t others = scene.numPoints() - o.samples.points.size();
  if (others + points_W.size() > kMaxScenePoints)
    fail(what, "obstacle '" + o.name + "' would bring the scene to " +
                   std::to_string(others + points_W.size()) + " points, above the limit of " +
                   std::to_string(kMaxScenePoints));
  return o;
}

std::string cloudWhat(const Obstacle& o) {
  return std::string(kUpdateWhat) + ": obstacle '" + o.name + "'";
}
}  // namespace

// Into the buffers of the previous frame (no allocation: a fresh 7 MB costs page faults), checked
// in the same pass as the copy. A bad frame is found only once part of it is in: the old cloud is
// put back from the index's copy, which the rebuild has not touched yet, then the error thrown.
CloudBounds Checker::Impl::replaceCloudPoints(int obstacle, const PointsSoA& points_W) {
  Obstacle& o = cloudToReplace(scene, obstacle, points_W);
  PointsSoA& p = o.samples.points;
  if (&p == &points_W)  // scene()'s own cloud passed back: nothing to copy (and no self-assign)
    return checkPointCloud(points_W, cloudWhat(o));
  cloud_pending.resize(scene.obstacles.size());
  std::optional<CloudBounds>& pending = cloud_pending[static_cast<std::size_t>(obstacle)];
  CloudBounds bounds;
  if (pending) {  // the index cannot give the current cloud back: check, then copy
    bounds = checkPointCloud(points_W, cloudWhat(o));
    p.x.assign(points_W.x.begin(), points_W.x.end());
    p.y.assign(points_W.y.begin(), points_W.y.end());
    p.z.assign(points_W.z.begin(), points_W.z.end());
  } else if (!copyPointCloud(points_W, p, cloudWhat(o), bounds)) {
    index.originalPoints(obstacle, p);
    checkPointCloud(points_W, cloudWhat(o));
  }
  pending = bounds;
  return bounds;
}

void Checker::updatePointCloud(int obstacle, const PointsSoA& points_W) {
  impl_->rebuildCloud(obstacle, impl_->replaceCloudPoints(obstacle, points_W));
}

void Checker::updatePointCloud(int obstacle, PointsSoA&& points_W) {
  Obstacle& o = cloudToReplace(impl_->scene, obstacle, points_W);
  const CloudBounds bounds = checkPointCloud(points_W, cloudWhat(o));
  // The previous frame's buffers go back to the caller, emptied: freeing 7 MB here cost about a
  // quarter of the update (the munmaps), and a caller filling the same PointsSoA again reuses them.
  PointsSoA& p = o.samples.points;
  std::swap(p, points_W);
  points_W.x.clear();
  points_W.y.clear();
  points_W.z.clear();
  impl_->rebuildCloud(obstacle, bounds);
}

void Checker::Impl::rebuildPendingClouds() {
  for (std::size_t o = 0; o < cloud_pending.size(); ++o)
    if (cloud_pending[o]) {
      const CloudBounds bounds = *cloud_pending[o];  // rebuildCloud clears the slot
      rebuildCloud(static_cast<int>(o), bounds);
    }
}

void Checker::Impl::rebuildCloud(int obstacle, const CloudBounds& bounds) {
  Obstacle& o = scene.obstacles[static_cast<std::size_t>(obstacle)];
  const PointsSoA& p = o.samples.points;
  index.updateCloud(obstacle, p, *o.cloud_radius, bounds);
  if (static_cast<std::size_t>(obstacle) < cloud_pending.size())
    cloud_pending[static_cast<std::size_t>(obstacle)].reset();
  // Obstacle's AABB is public: keep it true (the index's bound is the balls' AABB).
  if (p.empty()) {
    o.aabb_min_W = o.aabb_max_W = Vec3::Zero();
  } else {
    const raw::BoxW<double>& b = index.bound(obstacle);
    for (int k = 0; k < 3; ++k) {
      o.aabb_min_W[k] = b.c[k] - b.h[k];
      o.aabb_max_W[k] = b.c[k] + b.h[k];
    }
  }
}

bool Checker::hasPointCloud() const { return !impl_->first_cloud.empty(); }

Checker::~Checker() = default;
Checker::Checker(Checker&&) noexcept = default;
Checker& Checker::operator=(Checker&&) noexcept = default;

const RobotModel& Checker::robot() const { return impl_->robot; }
const Scene& Checker::scene() const { return impl_->scene; }

void Checker::Impl::validate(std::span<const double> q, const Request& request) const {
  if (static_cast<int>(q.size()) != robot.numDof())
    fail("Checker::check", "configuration has " + std::to_string(q.size()) + " values, robot has " +
                               std::to_string(robot.numDof()) + " joints");
  if (!(request.margin >= 0.0) || !std::isfinite(request.margin))
    fail("Checker::check", "margin must be a finite value >= 0");
  if ((request.method == Method::kLp || request.method == Method::kLinkPoints) &&
      !first_cloud.empty())
    fail("Checker::check", std::string("method ") + methodName(request.method) +
                               " needs solid obstacles; obstacle '" + first_cloud +
                               "' is a point cloud (use exact or points)");
  if (request.certified) {
    if (request.method != Method::kPoints)
      fail("Checker::check", std::string("certified mode needs method points, not ") +
                                 methodName(request.method));
    if (!uncertifiable.empty())
      fail("Checker::check", "certified mode: obstacle '" + uncertifiable +
                                 "' has no covering-radius bound (sample it by subdivision)");
  }
}

Result Checker::check(std::span<const double> q, const Request& request) const {
  const Impl& m = *impl_;
  m.validate(q, request);
  Result out;
  if (request.method == Method::kExact || request.method == Method::kPoints) {
    // Link boxes from the flattened chain for both paths, so that the naive and the indexed
    // path see bit-identical boxes.
    thread_local Impl::RawBoxes raw_W;
    raw_W.resize(m.links.size());
    m.chain.rawBoxes(q, raw_W);
    m.checkObstacles(raw_W, request, request.use_index, nullptr, out);
    if (request.self_collision && !(out.colliding && request.contacts == ContactMode::kNone)) {
      if (request.use_index) m.checkSelfIndexed(raw_W, request, out);
      else m.checkSelf(raw_W, request, request.contacts != ContactMode::kNone, out);
    }
    return out;
  }
  const std::vector<Iso3> X_WL = forwardKinematics(m.robot, q);
  std::vector<Obb> box_W(m.links.size());
  for (std::size_t i = 0; i < m.links.size(); ++i)
    box_W[i] = m.obb_L[i].transformed(X_WL[m.links[i]]);
  if (request.method == Method::kLinkPoints) m.checkLinkPoints(X_WL, request, out);
  else m.checkLp(box_W, request, out);
  if (request.self_collision && !(out.colliding && request.contacts == ContactMode::kNone)) {
    Impl::RawBoxes raw_W;
    for (const Obb& b : box_W) raw_W.push_back(toRawBox(b));
    m.checkSelf(raw_W, request, request.method == Method::kLp || request.contacts != ContactMode::kNone, out);
  }
  return out;
}

}  // namespace manipcd

namespace manipcd {


BatchLanes batchLanes() {
  BatchLanes out;
  out.widths.push_back(1);
  for (int w : {2, 4, 8})
    if (lanes::kernelFor(w).run) out.widths.push_back(w);
  const lanes::KernelInfo best = lanes::bestKernel();
  out.best = best.width;
  out.description = best.isa;
  return out;
}

namespace {
// Test hook (CandidateAccess::shrinkFloatBounds): the plan's float cull bounds moved this many
// floats inward, so that a test can show that too narrow a band is caught. 0 outside tests.
std::atomic<int> g_float_shrink{0};

lanes::KernelInfo kernelNamed(int lanes) {
  if (lanes == 0) return lanes::bestKernel();
  if (lanes == 1) return {};
  const lanes::KernelInfo k = lanes::kernelFor(lanes);
  if (!k.run)
    fail("Checker::checkBatch", "no " + std::to_string(lanes) +
                                    "-lane kernel on this CPU (batchLanes() lists the widths)");
  return k;
}
}  // namespace

std::vector<std::uint8_t> Checker::checkBatch(std::span<const double> q_rowmajor,
                                              const Request& request, int threads,
                                              int lanes) const {
  return impl_->batch(*this, q_rowmajor, request, threads, kernelNamed(lanes), nullptr, {});
}

std::vector<std::uint8_t> Checker::checkBatch(std::span<const double> q_rowmajor,
                                              std::span<PairHit> first, const Request& request,
                                              int threads, int lanes) const {
  const std::size_t dof = static_cast<std::size_t>(impl_->robot.numDof());
  if (dof == 0 || first.size() * dof != q_rowmajor.size())
    fail("Checker::checkBatch", std::to_string(first.size()) + " first pairs for " +
                                    std::to_string(q_rowmajor.size()) + " joint values of " +
                                    std::to_string(dof) + " joints");
  return impl_->batch(*this, q_rowmajor, request, threads, kernelNamed(lanes), nullptr, first);
}

std::vector<std::uint8_t> Checker::Impl::batch(const Checker& self,
                                               std::span<const double> q_rowmajor,
                                               const Request& request, int threads,
                                               const lanes::KernelInfo& kernel,
                                               std::size_t* in_lanes,
                                               std::span<PairHit> first) const {
  const Impl& m = *this;
  const std::size_t dof = static_cast<std::size_t>(m.robot.numDof());
  if (dof == 0 || q_rowmajor.size() % dof != 0)
    fail("Checker::checkBatch", std::to_string(q_rowmajor.size()) +
                                    " values are not a whole number of configurations of " +
                                    std::to_string(dof) + " joints");
  const std::size_t rows = q_rowmajor.size() / dof;
  std::vector<std::uint8_t> verdicts(rows, 0);
  Request req = request;
  req.contacts = ContactMode::kNone;
  if (rows == 0) return verdicts;
  m.validate(q_rowmajor.subspan(0, dof), req);  // the request's checks, once
  lanes::Plan plan;
  Impl::LaneScratch scratch;
  const bool use_lanes = kernel.run && m.lanePlan(req, plan, scratch);
  std::atomic<std::size_t> decided{0};
  auto work = [&](std::size_t lo, std::size_t hi) {
    decided += m.batchRange(q_rowmajor, lo, hi, req, kernel, use_lanes ? &plan : nullptr,
                            verdicts, first, self);
  };

  // Chunks of whole lane groups, so that no group straddles two threads, and of at least
  // kMinRowsPerThread rows: waking a pool thread cost 40-60 us on the GPU machine's 16-core host
  // (a batch of 64 took 65 us on 16 threads, 16 rows 6 us on one), more than a few hundred rows
  // take on one core.
  constexpr std::size_t kMinRowsPerThread = 256;
  const std::size_t w = static_cast<std::size_t>(std::max(1, kernel.width));
  const std::size_t groups = (rows + w - 1) / w;
  const std::size_t most = std::max<std::size_t>(1, rows / kMinRowsPerThread);
  const int parts = static_cast<int>(
      std::min<std::size_t>(most, threads > 0 ? static_cast<std::size_t>(threads) : hardwareThreads()));
  parallelChunks(groups, parts, [&](std::size_t lo, std::size_t hi) {
    work(lo * w, std::min(rows, hi * w));
  });
  if (in_lanes) *in_lanes = decided;
  return verdicts;
}

void Checker::Impl::groupObstacles() {
  // Median splits of the obstacles' AABB centres along the longest axis, down to groups of at
  // most kGroup: a few group tests then spare most obstacle tests. Only a heuristic (any
  // grouping gives the same verdicts); a cloud is placed by its first frame.
  constexpr std::size_t kGroup = 4;
  std::vector<std::uint32_t> order(scene.obstacles.size());
  std::vector<Vec3> centre(order.size());
  for (std::size_t o = 0; o < order.size(); ++o) {
    order[o] = static_cast<std::uint32_t>(o);
    const Obstacle& ob = scene.obstacles[o];
    centre[o] = 0.5 * (ob.aabb_min_W + ob.aabb_max_W);
    if (!centre[o].allFinite()) centre[o] = Vec3::Zero();
  }
  lane_group_first.assign(1, 0);
  lane_group_members.clear();
  auto split = [&](auto&& self, std::size_t lo, std::size_t hi) -> void {
    if (hi - lo <= kGroup) {
      lane_group_members.insert(lane_group_members.end(), order.begin() + lo, order.begin() + hi);
      lane_group_first.push_back(static_cast<std::uint32_t>(lane_group_members.size()));
      return;
    }
    Vec3 mn = Vec3::Constant(std::numeric_limits<double>::infinity()), mx = -mn;
    for (std::size_t i = lo; i < hi; ++i) {
      mn = mn.cwiseMin(centre[order[i]]);
      mx = mx.cwiseMax(centre[order[i]]);
    }
    int axis = 0;
    (mx - mn).maxCoeff(&axis);
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi,
                     [&](std::uint32_t a, std::uint32_t b) { return centre[a][axis] < centre[b][axis]; });
    self(self, lo, mid);
    self(self, mid, hi);
  };
  if (!order.empty()) split(split, 0, order.size());
}

bool Checker::Impl::lanePlan(const Request& req, lanes::Plan& plan, LaneScratch& scratch) const {
  if (req.method != Method::kExact || req.certified) return false;
  const ChainView view = chain.view();
  if (!lanes::fits(robot.numDof(), view.num_steps, view.num_boxes)) return false;
  plan.chain = view;
  plan.dof = robot.numDof();
  plan.num_obstacles = scene.obstacles.size();
  index.aabbArrays(plan.aabb);
  // The groups' AABBs from the index's now (a cloud's moves with updatePointCloud).
  plan.num_groups = lane_group_first.size() - 1;
  plan.group_first = lane_group_first.data();
  plan.group_members = lane_group_members.data();
  scratch.group_aabb.assign(6 * plan.num_groups, 0.0);
  for (std::size_t g = 0; g < plan.num_groups; ++g) {
    double* a = scratch.group_aabb.data() + 6 * g;
    for (int k = 0; k < 3; ++k) {
      a[k] = std::numeric_limits<double>::infinity();
      a[3 + k] = -std::numeric_limits<double>::infinity();
    }
    for (std::uint32_t i = lane_group_first[g]; i < lane_group_first[g + 1]; ++i)
      for (int k = 0; k < 3; ++k) {
        a[k] = std::min(a[k], plan.aabb[k][lane_group_members[i]]);
        a[3 + k] = std::max(a[3 + k], plan.aabb[3 + k][lane_group_members[i]]);
      }
  }
  plan.group_aabb = scratch.group_aabb.data();
  // Outward, so that a float test that rejects a pair rejects what the double one would.
  const int shrink = g_float_shrink.load(std::memory_order_relaxed);
  auto toFloat = [shrink](const double* mn, const double* mx, float* out) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int k = 0; k < 3; ++k) {
      out[k] = lanes::floatDown(mn[k]);
      out[3 + k] = lanes::floatUp(mx[k]);
      for (int i = 0; i < shrink; ++i) {
        out[k] = std::nextafter(out[k], kInf);
        out[3 + k] = std::nextafter(out[3 + k], -kInf);
      }
    }
  };
  scratch.group_aabb_f.resize(6 * plan.num_groups);
  for (std::size_t g = 0; g < plan.num_groups; ++g)
    toFloat(scratch.group_aabb.data() + 6 * g, scratch.group_aabb.data() + 6 * g + 3,
            scratch.group_aabb_f.data() + 6 * g);
  scratch.aabb_f.resize(6 * plan.num_obstacles);
  for (std::size_t o = 0; o < plan.num_obstacles; ++o) {
    const double mn[3] = {plan.aabb[0][o], plan.aabb[1][o], plan.aabb[2][o]};
    const double mx[3] = {plan.aabb[3][o], plan.aabb[4][o], plan.aabb[5][o]};
    toFloat(mn, mx, scratch.aabb_f.data() + 6 * o);
  }
  plan.aabb_f = scratch.aabb_f.data();
  plan.group_aabb_f = scratch.group_aabb_f.data();
  plan.box_obstacle = lane_box.data();
  plan.obstacle_box = lane_obstacle_box.data();
  plan.obstacle_tol = lane_tol.data();
  plan.margin = req.margin;
  plan.self_collision = req.self_collision;
  plan.num_self = self_slots.size();
  plan.self_slots = lane_self_slots.data();
  std::vector<double>& reach2 = scratch.reach2;
  reach2.resize(self_slots.size());
  for (std::size_t p = 0; p < self_slots.size(); ++p)
    reach2[p] = selfReach2(p, view.half + 3 * self_slots[p].first,
                           view.half + 3 * self_slots[p].second, req.margin);
  plan.self_reach2 = reach2.data();
  return true;
}

std::size_t Checker::Impl::batchRange(std::span<const double> q, std::size_t lo, std::size_t hi,
                                      const Request& req, const lanes::KernelInfo& kernel,
                                      const lanes::Plan* plan, std::vector<std::uint8_t>& v,
                                      std::span<PairHit> first, const Checker& self) const {
  const std::size_t dof = static_cast<std::size_t>(robot.numDof());
  const bool want_first = !first.empty();
  auto scalar = [&](std::size_t i) {
    const Result r = self.check(q.subspan(i * dof, dof), req);
    v[i] = r.colliding ? 1 : 0;
    if (want_first) first[i] = r.pairs.empty() ? PairHit{} : r.pairs.front();
  };
  if (!plan) {
    for (std::size_t i = lo; i < hi; ++i) scalar(i);
    return 0;
  }
  const std::size_t no = scene.obstacles.size(), nb = links.size();
  std::int32_t codes[lanes::kMaxRows];
  std::size_t undecided = 0;
  for (std::size_t i = lo; i < hi; i += lanes::kMaxRows) {
    const std::size_t count = std::min(lanes::kMaxRows, hi - i);
    kernel.run(*plan, q.data() + i * dof, count, v.data() + i, want_first ? codes : nullptr);
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t row = i + k;
      if (v[row] == lanes::kUndecided) {
        scalar(row);
        ++undecided;
      } else if (want_first) {
        // The kernel's pair code (batch_lanes.h) as check() names the pair.
        PairHit h;
        if (codes[k] >= 0) {
          const std::size_t c = static_cast<std::size_t>(codes[k]);
          if (c < nb * no) {
            h = {links[c / no], static_cast<int>(c % no), -1};
          } else {
            const auto [sa, sb] = self_slots[c - nb * no];
            h = {links[sa], -1, links[sb]};
          }
        }
        first[row] = h;
      }
    }
  }
  return hi - lo - undecided;
}

}  // namespace manipcd

namespace manipcd::detail {

void CandidateAccess::rawBoxes(const Checker& c, std::span<const double> q,
                               std::vector<raw::BoxW<double>>& out) {
  out.resize(c.impl_->links.size());
  c.impl_->chain.rawBoxes(q, out);
}

void CandidateAccess::validate(const Checker& c, std::span<const double> q, const Request& request) {
  c.impl_->validate(q, request);
}

double CandidateAccess::reach(const Checker& c, int obstacle, bool certified) {
  const std::size_t o = static_cast<std::size_t>(obstacle);
  const double radius = c.impl_->scene.obstacles.at(o).cloud_radius.value_or(0.0);
  return (certified ? c.impl_->obstacle_reach.at(o) : 0.0) + radius;
}

std::vector<std::uint8_t> CandidateAccess::checkBatchLanes(const Checker& c,
                                                           std::span<const double> q,
                                                           const Request& request, int lanes,
                                                           int threads, std::size_t* in_lanes,
                                                           std::span<PairHit> first) {
  const lanes::KernelInfo k = kernelNamed(lanes);
  return c.impl_->batch(c, q, request, threads, k, in_lanes, first);
}

void CandidateAccess::shrinkFloatBounds(int floats) { g_float_shrink = floats; }

bool CandidateAccess::anyCentreContained(const Checker& c, std::span<const double> q) {
  const Checker::Impl& m = *c.impl_;
  thread_local Checker::Impl::RawBoxes box_W;
  rawBoxes(c, q, box_W);
  for (const raw::BoxW<double>& b : box_W) {
    const Vec3 centre_W(b.c[0], b.c[1], b.c[2]);
    for (const Obstacle& o : m.scene.obstacles)
      if (!o.cloud_radius && o.polyhedron_W.maxSlack(centre_W) <= narrow::kCertifiedSlack)
        return true;  // a cloud has no inside: its balls are found by their reach
  }
  return false;
}

CloudBounds CandidateAccess::replaceCloudPoints(Checker& c, int obstacle, const PointsSoA& points_W) {
  return c.impl_->replaceCloudPoints(obstacle, points_W);
}

void CandidateAccess::rebuildPendingClouds(Checker& c) { c.impl_->rebuildPendingClouds(); }

Result CandidateAccess::completePoints(const Checker& c, std::span<const double> q,
                                       const Request& req, const Candidates& candidates) {
  const Checker::Impl& m = *c.impl_;
  m.validate(q, req);
  if (req.method != Method::kPoints)
    fail("CandidateAccess::completePoints",
         std::string("method ") + methodName(req.method) + " has no sample candidates");
  thread_local Checker::Impl::RawBoxes box_W;
  rawBoxes(c, q, box_W);
  Result out;
  m.checkObstacles(box_W, req, false, &candidates, out);
  if (req.self_collision && !(out.colliding && req.contacts == ContactMode::kNone))
    m.checkSelfIndexed(box_W, req, out);
  return out;
}

}  // namespace manipcd::detail
