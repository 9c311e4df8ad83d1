#include "manipcd/collision/checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "collision/point_box_kernel.h"
#include "collision/points_in_box_cpu.h"
#include "manipcd/core/error.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/robot/kinematics.h"

namespace manipcd {

const char* methodName(Method m) {
  switch (m) {
    case Method::kLp: return "lp";
    case Method::kPoints: return "points";
    case Method::kLinkPoints: return "link-points";
  }
  return "?";
}

Method parseMethod(const std::string& name) {
  for (Method m : {Method::kLp, Method::kPoints, Method::kLinkPoints})
    if (name == methodName(m)) return m;
  fail("--method", "unknown method '" + name + "' (expected lp, points or link-points)");
}

namespace {

raw::BoxW<double> toRawBox(const Obb& box_W, double margin) {
  raw::BoxW<double> b{};
  const Vec3 c = box_W.X_FB.translation();
  const Mat3 R = box_W.X_FB.linear();
  for (int k = 0; k < 3; ++k) {
    b.c[k] = c[k];
    for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
    b.h[k] = box_W.half_extents[k] + margin;
  }
  return b;
}

Obb inflated(Obb box, double margin) {
  box.half_extents.array() += margin;
  return box;
}

Contact pointContact(const raw::BoxW<double>& b, const PointsSoA& pts, std::size_t i, int link,
                     int obstacle) {
  int face = 0;
  const double slack = raw::smallestSlack(b, pts.x[i], pts.y[i], pts.z[i], &face);
  const int k = face / 2;
  const double sign = (face % 2 == 0) ? 1.0 : -1.0;
  Contact c;
  c.link = link;
  c.obstacle = obstacle;
  c.point = static_cast<std::int64_t>(i);
  c.p_W = pts[i];
  c.normal_W = -sign * Vec3(b.axis[k][0], b.axis[k][1], b.axis[k][2]);
  c.depth = -slack;
  return c;
}

// Squared Euclidean distance from p to the box (0 inside).
double distanceSqToBox(const raw::BoxW<double>& b, double px, double py, double pz) {
  double u[3];
  raw::toBoxFrame(b, px, py, pz, u);
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::fabs(u[k]) - b.h[k];
    if (e > 0) d2 += e * e;
  }
  return d2;
}

// Round-off slack of the certified tests (metres).
constexpr double kCertifiedSlack = 1e-12;

}  // namespace

struct Checker::Impl {
  RobotModel robot;
  Scene scene;
  std::vector<int> links;            // collision links
  std::vector<Obb> obb_L;            // per collision link, in its link frame
  // Method IV-A: link surface points in link frames, built on first use.
  mutable std::once_flag link_points_once;
  mutable std::vector<PointsSoA> link_points_L;

  void buildLinkPoints() const;
  void checkPoints(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkCertified(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkLinkPoints(const std::vector<Iso3>& X_WL, const Request& req, Result& out) const;
  void checkLp(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkSelf(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
};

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

void Checker::Impl::checkPoints(const std::vector<Obb>& box_W, const Request& req,
                                Result& out) const {
  for (std::size_t li = 0; li < links.size(); ++li) {
    const raw::BoxW<double> b = toRawBox(box_W[li], req.margin);
    for (std::size_t oi = 0; oi < scene.obstacles.size(); ++oi) {
      const PointsSoA& pts = scene.obstacles[oi].samples.points;
      const std::size_t n = pts.size();
      const int link = links[li], obstacle = static_cast<int>(oi);
      if (req.contacts == ContactMode::kNone) {
        const std::size_t hit = raw::firstPointInBox(b, pts.x.data(), pts.y.data(), pts.z.data(), n);
        out.tests += (hit < n) ? hit + 1 : n;
        if (hit < n) {
          out.colliding = true;
          out.pairs.push_back({link, obstacle, -1});
          return;
        }
        continue;
      }
      out.tests += n;
      bool pair_hit = false;
      Contact deepest;
      for (std::size_t i = 0; i < n; ++i) {
        if (!raw::pointInBox(b, pts.x[i], pts.y[i], pts.z[i])) continue;
        const Contact c = pointContact(b, pts, i, link, obstacle);
        if (!pair_hit || c.depth < deepest.depth) deepest = c;
        pair_hit = true;
        if (req.contacts == ContactMode::kAll && out.contacts.size() < req.max_contacts)
          out.contacts.push_back(c);
      }
      if (pair_hit) {
        out.colliding = true;
        out.pairs.push_back({link, obstacle, -1});
        if (req.contacts == ContactMode::kPerPair) out.contacts.push_back(deepest);
      }
    }
  }
}

void Checker::Impl::checkCertified(const std::vector<Obb>& box_W, const Request& req,
                                   Result& out) const {
  for (std::size_t li = 0; li < links.size(); ++li) {
    const raw::BoxW<double> b = toRawBox(box_W[li], req.margin);
    const Vec3 centre_W = box_W[li].X_FB.translation();
    for (std::size_t oi = 0; oi < scene.obstacles.size(); ++oi) {
      const Obstacle& obs = scene.obstacles[oi];
      const PointsSoA& pts = obs.samples.points;
      const std::size_t n = pts.size();
      const int link = links[li], obstacle = static_cast<int>(oi);
      const double reach = obs.samples.covering_radius + kCertifiedSlack;
      const double reach2 = reach * reach;
      // (b) first: one plane test, and it settles a link wholly inside the obstacle.
      const double centre_slack = obs.polyhedron_W.maxSlack(centre_W);
      const bool contained = centre_slack <= kCertifiedSlack;
      ++out.tests;
      if (req.contacts == ContactMode::kNone) {
        bool hit = contained;
        for (std::size_t i = 0; i < n && !hit; ++i) {
          ++out.tests;
          hit = distanceSqToBox(b, pts.x[i], pts.y[i], pts.z[i]) <= reach2;
        }
        if (hit) {
          out.colliding = true;
          out.pairs.push_back({link, obstacle, -1});
          return;
        }
        continue;
      }
      out.tests += n;
      bool pair_hit = false;
      Contact deepest;
      for (std::size_t i = 0; i < n; ++i) {
        if (distanceSqToBox(b, pts.x[i], pts.y[i], pts.z[i]) > reach2) continue;
        const Contact c = pointContact(b, pts, i, link, obstacle);
        if (!pair_hit || c.depth < deepest.depth) deepest = c;
        pair_hit = true;
        if (req.contacts == ContactMode::kAll && out.contacts.size() < req.max_contacts)
          out.contacts.push_back(c);
      }
      if (!pair_hit && contained) {
        deepest.link = link;
        deepest.obstacle = obstacle;
        deepest.p_W = centre_W;
        deepest.depth = centre_slack;
        pair_hit = true;
        if (req.contacts == ContactMode::kAll && out.contacts.size() < req.max_contacts)
          out.contacts.push_back(deepest);
      }
      if (pair_hit) {
        out.colliding = true;
        out.pairs.push_back({link, obstacle, -1});
        if (req.contacts == ContactMode::kPerPair) out.contacts.push_back(deepest);
      }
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
      bool pair_hit = false;
      Contact deepest;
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
        if (!pair_hit || c.depth < deepest.depth) deepest = c;
        pair_hit = true;
        if (req.contacts == ContactMode::kAll && out.contacts.size() < req.max_contacts)
          out.contacts.push_back(c);
      }
      if (pair_hit) {
        out.colliding = true;
        out.pairs.push_back({links[li], static_cast<int>(oi), -1});
        if (req.contacts == ContactMode::kPerPair) out.contacts.push_back(deepest);
      }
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

void Checker::Impl::checkSelf(const std::vector<Obb>& box_W, const Request& req,
                              Result& out) const {
  // Position of each link among the collision links.
  auto slot = [this](int link) {
    return static_cast<std::size_t>(std::find(links.begin(), links.end(), link) - links.begin());
  };
  for (const auto& [a, b] : robot.selfCollisionPairs()) {
    const Obb A = inflated(box_W[slot(a)], req.margin), B = inflated(box_W[slot(b)], req.margin);
    ++out.tests;
    bool hit = false;
    IntersectionResult r;
    if (req.method == Method::kLp || req.contacts != ContactMode::kNone) {
      r = intersectPolyhedra(Polyhedron::fromObb(A), Polyhedron::fromObb(B));
      hit = r.intersecting;
    } else {
      hit = obbsOverlapSat(A, B);
    }
    if (!hit) continue;
    out.colliding = true;
    out.pairs.push_back({a, -1, b});
    if (req.contacts == ContactMode::kNone) return;
    Contact c;
    c.link = a;
    c.other_link = b;
    c.p_W = r.witness;
    c.depth = r.depth;
    out.contacts.push_back(c);
  }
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
}

Checker::~Checker() = default;
Checker::Checker(Checker&&) noexcept = default;
Checker& Checker::operator=(Checker&&) noexcept = default;

const RobotModel& Checker::robot() const { return impl_->robot; }
const Scene& Checker::scene() const { return impl_->scene; }

Result Checker::check(std::span<const double> q, const Request& request) const {
  const Impl& m = *impl_;
  if (static_cast<int>(q.size()) != m.robot.numDof())
    fail("Checker::check", "configuration has " + std::to_string(q.size()) + " values, robot has " +
                               std::to_string(m.robot.numDof()) + " joints");
  if (!(request.margin >= 0.0) || !std::isfinite(request.margin))
    fail("Checker::check", "margin must be a finite value >= 0");
  if (request.certified) {
    if (request.method != Method::kPoints)
      fail("Checker::check", std::string("certified mode needs method points, not ") +
                                 methodName(request.method));
    for (const Obstacle& o : m.scene.obstacles)
      if (!o.samples.covering_radius_is_bound || !std::isfinite(o.samples.covering_radius))
        fail("Checker::check", "certified mode: obstacle '" + o.name +
                                   "' has no covering-radius bound (sample it by subdivision)");
  }
  const std::vector<Iso3> X_WL = forwardKinematics(m.robot, q);
  std::vector<Obb> box_W(m.links.size());
  for (std::size_t i = 0; i < m.links.size(); ++i)
    box_W[i] = m.obb_L[i].transformed(X_WL[m.links[i]]);

  Result out;
  switch (request.method) {
    case Method::kPoints:
      if (request.certified) m.checkCertified(box_W, request, out);
      else m.checkPoints(box_W, request, out);
      break;
    case Method::kLinkPoints: m.checkLinkPoints(X_WL, request, out); break;
    case Method::kLp: m.checkLp(box_W, request, out); break;
  }
  const bool done = out.colliding && request.contacts == ContactMode::kNone;
  if (request.self_collision && !done) m.checkSelf(box_W, request, out);
  return out;
}

}  // namespace manipcd
