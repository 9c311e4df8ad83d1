#include "manipcd/collision/checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <exception>
#include <mutex>
#include <thread>

#include "collision/candidate_check.h"
#include "collision/link_box_chain.h"
#include "collision/point_box_kernel.h"
#include "collision/point_index.h"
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

// One pair's contacts as the contact mode wants them: every one (kAll, capped) or only the
// deepest (kPerPair). finish() records the pair in the result when anything was added.
class PairContacts {
 public:
  PairContacts(const Request& req, Result& out) : req_(req), out_(out) {}
  bool hit() const { return hit_; }
  void add(const Contact& c) {
    if (!hit_ || c.depth < deepest_.depth) deepest_ = c;
    hit_ = true;
    if (req_.contacts == ContactMode::kAll && out_.contacts.size() < req_.max_contacts)
      out_.contacts.push_back(c);
  }
  void finish(int link, int obstacle) {
    if (!hit_) return;
    out_.colliding = true;
    out_.pairs.push_back({link, obstacle, -1});
    if (req_.contacts == ContactMode::kPerPair) out_.contacts.push_back(deepest_);
  }

 private:
  const Request& req_;
  Result& out_;
  bool hit_ = false;
  Contact deepest_;
};

// A link wholly inside an obstacle (certified mode's containment test) as a contact.
Contact containmentContact(int link, int obstacle, const Vec3& centre_W, double centre_slack) {
  Contact c;
  c.link = link;
  c.obstacle = obstacle;
  c.p_W = centre_W;
  c.depth = centre_slack;
  return c;
}

// One self pair, decided and recorded: the LP when its witness is wanted (contacts, or method
// 1), else separating axes. Returns true when the scan should stop (a hit with kNone).
bool recordSelfPair(const Obb& A, const Obb& B, int la, int lb, bool use_lp, const Request& req,
                    Result& out) {
  bool hit = false;
  IntersectionResult r;
  if (use_lp) {
    r = intersectPolyhedra(Polyhedron::fromObb(A), Polyhedron::fromObb(B));
    hit = r.intersecting;
  } else {
    hit = obbsOverlapSat(A, B);
  }
  if (!hit) return false;
  out.colliding = true;
  out.pairs.push_back({la, -1, lb});
  if (req.contacts == ContactMode::kNone) return true;
  Contact c;
  c.link = la;
  c.other_link = lb;
  c.p_W = r.witness;
  c.depth = r.depth;
  out.contacts.push_back(c);
  return false;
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

  void validate(std::span<const double> q, const Request& request) const;
  void buildLinkPoints() const;
  void checkPoints(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkCertified(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkLinkPoints(const std::vector<Iso3>& X_WL, const Request& req, Result& out) const;
  void checkLp(const std::vector<Obb>& box_W, const Request& req, Result& out) const;
  void checkSelf(const std::vector<Obb>& box_W, const Request& req, Result& out) const;

  // The fast path (Request::use_index): built once, answers with the same verdicts and contacts.
  LinkBoxChain chain;
  PointIndex index;
  std::vector<std::pair<std::size_t, std::size_t>> self_slots;  // I as collision-link slots
  std::vector<double> self_reach2;  // per pair at margin 0: (r_a + r_b + 1e-6)^2, r = |h|
  std::vector<double> obstacle_reach;  // per obstacle: covering radius + slack (certified mode)
  double max_reach = 0.0;
  std::string uncertifiable;     // first obstacle without a covering-radius bound, if any

  using RawBoxes = std::vector<raw::BoxW<double>>;
  void checkPointsIndexed(const RawBoxes& box_W, const Request& req, Result& out) const;
  void checkCertifiedIndexed(const RawBoxes& box_W, const Request& req, Result& out) const;
  void checkSelfIndexed(const RawBoxes& box_W, const Request& req, Result& out) const;
  // Contacts of one pair from the samples in `inside` (obstacle sample indices, sorted), as the
  // naive loops produce them.
  void pairContacts(const raw::BoxW<double>& b, int link, int obstacle,
                    const std::vector<std::int64_t>& inside, PairContacts& pair) const;
};

void Checker::Impl::pairContacts(const raw::BoxW<double>& b, int link, int obstacle,
                                 const std::vector<std::int64_t>& inside,
                                 PairContacts& pair) const {
  const PointsSoA& pts = scene.obstacles[obstacle].samples.points;
  for (std::int64_t i : inside)
    pair.add(pointContact(b, pts, static_cast<std::size_t>(i), link, obstacle));
}

namespace {

// Scratch storage per thread, so that the hot path does not allocate.
struct IndexScratch {
  std::vector<std::uint64_t> mask;
  std::vector<std::int64_t> inside;
};

IndexScratch& indexScratch(std::size_t words) {
  thread_local IndexScratch s;
  if (s.mask.size() < words) s.mask.resize(words);
  return s;
}


}  // namespace

void Checker::Impl::checkPointsIndexed(const RawBoxes& box_W, const Request& req,
                                       Result& out) const {
  const std::size_t words = index.numMaskWords();
  IndexScratch& scratch = indexScratch(words * links.size());
  const double* X = index.x();
  const double* Y = index.y();
  const double* Z = index.z();
  // Stages 1 and 2 for every link in one pass.
  index.candidatesAll(box_W.data(), links.size(), req.margin, 0.0, scratch.mask.data());
  for (std::size_t li = 0; li < links.size(); ++li) {
    const std::uint64_t* mask = scratch.mask.data() + li * words;
    bool any = false;
    for (std::size_t w = 0; w < words; ++w) any |= mask[w] != 0;
    if (!any) continue;
    const raw::BoxW<double> b = grown(box_W[li], req.margin);
    const int link = links[li];
    if (req.contacts == ContactMode::kNone) {
      const bool hit = index.forCandidates(mask, [&](int obstacle) {
        const bool pair_hit =
            index.forLeaves(obstacle, b, 0.0, [&](std::size_t first, std::size_t n) {
              const std::size_t k = raw::firstPointInBox(b, X + first, Y + first, Z + first, n);
              out.tests += (k < n) ? k + 1 : n;
              return k < n;
            });
        if (pair_hit) out.pairs.push_back({link, obstacle, -1});
        return pair_hit;
      });
      if (hit) {
        out.colliding = true;
        return;
      }
      continue;
    }
    for (std::size_t oi = 0, no = scene.obstacles.size(); oi < no; ++oi) {
      if (!(mask[oi / 64] >> (oi % 64) & 1)) continue;
      const int obstacle = static_cast<int>(oi);
      std::vector<std::int64_t>& inside = scratch.inside;
      inside.clear();
      index.forLeaves(obstacle, b, 0.0, [&](std::size_t first, std::size_t n) {
        out.tests += n;
        for (std::size_t i = first; i < first + n; ++i)
          if (raw::pointInBox(b, X[i], Y[i], Z[i])) inside.push_back(index.originalIndex(i));
        return false;
      });
      std::sort(inside.begin(), inside.end());
      PairContacts pair(req, out);
      pairContacts(b, link, obstacle, inside, pair);
      pair.finish(link, obstacle);
    }
  }
}

void Checker::Impl::checkCertifiedIndexed(const RawBoxes& box_W, const Request& req,
                                          Result& out) const {
  const std::size_t words = index.numMaskWords();
  IndexScratch& scratch = indexScratch(words * links.size());
  const double* X = index.x();
  const double* Y = index.y();
  const double* Z = index.z();
  // Every sample within reach of the box lies in the box grown by reach; the centre lies in
  // the box, so an obstacle bound apart from the grown box can satisfy neither (a) nor (b).
  index.candidatesAll(box_W.data(), links.size(), req.margin, max_reach, scratch.mask.data());
  for (std::size_t li = 0; li < links.size(); ++li) {
    const std::uint64_t* mask = scratch.mask.data() + li * words;
    const raw::BoxW<double> b = grown(box_W[li], req.margin);
    const Vec3 centre_W(box_W[li].c[0], box_W[li].c[1], box_W[li].c[2]);
    const int link = links[li];
    for (std::size_t oi = 0, no = scene.obstacles.size(); oi < no; ++oi) {
      if (!(mask[oi / 64] >> (oi % 64) & 1)) continue;
      const Obstacle& obs = scene.obstacles[oi];
      const int obstacle = static_cast<int>(oi);
      const double reach2 = obstacle_reach[oi] * obstacle_reach[oi];
      const double centre_slack = obs.polyhedron_W.maxSlack(centre_W);
      const bool contained = centre_slack <= kCertifiedSlack;
      ++out.tests;
      if (req.contacts == ContactMode::kNone) {
        const bool hit =
            contained ||
            index.forLeaves(obstacle, b, obstacle_reach[oi], [&](std::size_t first, std::size_t n) {
              out.tests += n;
              for (std::size_t i = first; i < first + n; ++i)
                if (distanceSqToBox(b, X[i], Y[i], Z[i]) <= reach2) return true;
              return false;
            });
        if (hit) {
          out.colliding = true;
          out.pairs.push_back({link, obstacle, -1});
          return;
        }
        continue;
      }
      std::vector<std::int64_t>& inside = scratch.inside;
      inside.clear();
      index.forLeaves(obstacle, b, obstacle_reach[oi], [&](std::size_t first, std::size_t n) {
        out.tests += n;
        for (std::size_t i = first; i < first + n; ++i)
          if (distanceSqToBox(b, X[i], Y[i], Z[i]) <= reach2)
            inside.push_back(index.originalIndex(i));
        return false;
      });
      std::sort(inside.begin(), inside.end());
      PairContacts pair(req, out);
      pairContacts(b, link, obstacle, inside, pair);
      if (!pair.hit() && contained)
        pair.add(containmentContact(link, obstacle, centre_W, centre_slack));
      pair.finish(link, obstacle);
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
      PairContacts pair(req, out);
      for (std::size_t i = 0; i < n; ++i)
        if (raw::pointInBox(b, pts.x[i], pts.y[i], pts.z[i]))
          pair.add(pointContact(b, pts, i, link, obstacle));
      pair.finish(link, obstacle);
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
      const double reach_O = obs.samples.covering_radius + kCertifiedSlack;
      const double reach2 = reach_O * reach_O;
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
      PairContacts pair(req, out);
      for (std::size_t i = 0; i < n; ++i)
        if (distanceSqToBox(b, pts.x[i], pts.y[i], pts.z[i]) <= reach2)
          pair.add(pointContact(b, pts, i, link, obstacle));
      if (!pair.hit() && contained)
        pair.add(containmentContact(link, obstacle, centre_W, centre_slack));
      pair.finish(link, obstacle);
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
      PairContacts pair(req, out);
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

void Checker::Impl::checkSelf(const std::vector<Obb>& box_W, const Request& req,
                              Result& out) const {
  // Position of each link among the collision links.
  auto slot = [this](int link) {
    return static_cast<std::size_t>(std::find(links.begin(), links.end(), link) - links.begin());
  };
  for (const auto& [a, b] : robot.selfCollisionPairs()) {
    const Obb A = inflated(box_W[slot(a)], req.margin), B = inflated(box_W[slot(b)], req.margin);
    ++out.tests;
    const bool use_lp = req.method == Method::kLp || req.contacts != ContactMode::kNone;
    if (recordSelfPair(A, B, a, b, use_lp, req, out)) return;
  }
}

void Checker::Impl::checkSelfIndexed(const RawBoxes& box_W, const Request& req,
                                     Result& out) const {
  for (std::size_t p = 0; p < self_slots.size(); ++p) {
    const auto [sa, sb] = self_slots[p];
    const raw::BoxW<double>& a0 = box_W[sa];
    const raw::BoxW<double>& b0 = box_W[sb];
    // Bounding spheres first: boxes whose spheres are 1e-6 m apart cannot meet (nor touch
    // within the SAT's or the LP's tolerance).
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) d2 += (a0.c[k] - b0.c[k]) * (a0.c[k] - b0.c[k]);
    double reach2 = self_reach2[p];
    if (req.margin != 0.0) {
      double ra2 = 0.0, rb2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        ra2 += (a0.h[k] + req.margin) * (a0.h[k] + req.margin);
        rb2 += (b0.h[k] + req.margin) * (b0.h[k] + req.margin);
      }
      const double reach_ab = std::sqrt(ra2) + std::sqrt(rb2) + 1e-6;
      reach2 = reach_ab * reach_ab;
    }
    ++out.tests;
    if (d2 > reach2) continue;
    // Then separating axes on the grown boxes with the same 1e-6 m of slack.
    if (!boxesMayOverlap(grown(a0, req.margin), grown(b0, req.margin), 1e-6)) continue;
    // The same boxes and the same test as the naive path from here on.
    const Obb A = inflated(toObb(a0), req.margin), B = inflated(toObb(b0), req.margin);
    if (recordSelfPair(A, B, links[sa], links[sb], req.contacts != ContactMode::kNone, req, out)) return;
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
  Impl& m = *impl_;
  m.chain = LinkBoxChain(m.robot, m.links, m.obb_L);
  m.index = PointIndex(m.scene);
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
    const double r = bound ? o.samples.covering_radius + kCertifiedSlack : 0.0;
    m.obstacle_reach.push_back(r);
    m.max_reach = std::max(m.max_reach, r);
  }
}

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
  if (request.method == Method::kPoints) {
    // The points method takes its link boxes from the flattened chain (both paths, so that the
    // naive and the indexed path see bit-identical boxes).
    Result out;
    if (request.use_index) {
      thread_local Impl::RawBoxes raw_W;
      raw_W.resize(m.links.size());
      m.chain.rawBoxes(q, raw_W);
      if (request.certified) m.checkCertifiedIndexed(raw_W, request, out);
      else m.checkPointsIndexed(raw_W, request, out);
      if (request.self_collision && !(out.colliding && request.contacts == ContactMode::kNone))
        m.checkSelfIndexed(raw_W, request, out);
      return out;
    }
    thread_local std::vector<Obb> box_W;
    box_W.resize(m.links.size());
    m.chain.boxes(q, box_W);
    if (request.certified) m.checkCertified(box_W, request, out);
    else m.checkPoints(box_W, request, out);
    if (request.self_collision && !(out.colliding && request.contacts == ContactMode::kNone))
      m.checkSelf(box_W, request, out);
    return out;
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

namespace manipcd {

std::vector<std::uint8_t> Checker::checkBatch(std::span<const double> q_rowmajor,
                                              const Request& request, int threads) const {
  const std::size_t dof = static_cast<std::size_t>(impl_->robot.numDof());
  if (dof == 0 || q_rowmajor.size() % dof != 0)
    fail("Checker::checkBatch", std::to_string(q_rowmajor.size()) +
                                    " values are not a whole number of configurations of " +
                                    std::to_string(dof) + " joints");
  const std::size_t rows = q_rowmajor.size() / dof;
  std::vector<std::uint8_t> verdicts(rows, 0);
  Request req = request;
  req.contacts = ContactMode::kNone;
  auto work = [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i)
      verdicts[i] = check(q_rowmajor.subspan(i * dof, dof), req).colliding ? 1 : 0;
  };
  std::size_t n_threads =
      threads > 0 ? static_cast<std::size_t>(threads) : std::thread::hardware_concurrency();
  n_threads = std::max<std::size_t>(1, std::min(n_threads, rows));
  if (n_threads <= 1) {
    work(0, rows);
    return verdicts;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(n_threads);
  for (std::size_t t = 0; t < n_threads; ++t) {
    const std::size_t lo = rows * t / n_threads, hi = rows * (t + 1) / n_threads;
    pool.emplace_back([&, t, lo, hi] {
      try {
        work(lo, hi);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (std::thread& th : pool) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return verdicts;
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
  return certified ? c.impl_->obstacle_reach.at(static_cast<std::size_t>(obstacle)) : 0.0;
}

bool CandidateAccess::anyCentreContained(const Checker& c, std::span<const double> q) {
  const Checker::Impl& m = *c.impl_;
  thread_local Checker::Impl::RawBoxes box_W;
  rawBoxes(c, q, box_W);
  for (const raw::BoxW<double>& b : box_W) {
    const Vec3 centre_W(b.c[0], b.c[1], b.c[2]);
    for (const Obstacle& o : m.scene.obstacles)
      if (o.polyhedron_W.maxSlack(centre_W) <= kCertifiedSlack) return true;
  }
  return false;
}

// The loops of checkPointsIndexed / checkCertifiedIndexed with the index's leaves replaced by
// the candidate lists; the predicates, the order and the contact assembly are the same.
Result CandidateAccess::completePoints(const Checker& c, std::span<const double> q,
                                       const Request& req, const Candidates& candidates) {
  const Checker::Impl& m = *c.impl_;
  m.validate(q, req);
  if (req.method != Method::kPoints)
    fail("CandidateAccess::completePoints", std::string("method ") + methodName(req.method) + " has no sample candidates");
  thread_local Checker::Impl::RawBoxes box_W;
  rawBoxes(c, q, box_W);
  Result out;
  std::vector<std::int64_t> inside;
  for (std::size_t li = 0; li < m.links.size(); ++li) {
    const raw::BoxW<double> b = grown(box_W[li], req.margin);
    const Vec3 centre_W(box_W[li].c[0], box_W[li].c[1], box_W[li].c[2]);
    const int link = m.links[li];
    for (std::size_t oi = 0, no = m.scene.obstacles.size(); oi < no; ++oi) {
      const int obstacle = static_cast<int>(oi);
      const std::span<const std::int64_t> cand = candidates(li, obstacle);
      const PointsSoA& pts = m.scene.obstacles[oi].samples.points;
      const double reach2 = m.obstacle_reach[oi] * m.obstacle_reach[oi];
      bool contained = false;
      double centre_slack = 0.0;
      if (req.certified) {
        centre_slack = m.scene.obstacles[oi].polyhedron_W.maxSlack(centre_W);
        contained = centre_slack <= kCertifiedSlack;
        ++out.tests;
      }
      auto meets = [&](std::int64_t i) {
        const std::size_t k = static_cast<std::size_t>(i);
        return req.certified ? distanceSqToBox(b, pts.x[k], pts.y[k], pts.z[k]) <= reach2
                             : raw::pointInBox(b, pts.x[k], pts.y[k], pts.z[k]);
      };
      if (req.contacts == ContactMode::kNone) {
        bool hit = contained;
        for (std::size_t j = 0; j < cand.size() && !hit; ++j) {
          ++out.tests;
          hit = meets(cand[j]);
        }
        if (hit) {
          out.colliding = true;
          out.pairs.push_back({link, obstacle, -1});
          return out;
        }
        continue;
      }
      inside.clear();
      out.tests += cand.size();
      for (std::int64_t i : cand)
        if (meets(i)) inside.push_back(i);
      PairContacts pair(req, out);
      m.pairContacts(b, link, obstacle, inside, pair);
      if (req.certified && !pair.hit() && contained)
        pair.add(containmentContact(link, obstacle, centre_W, centre_slack));
      pair.finish(link, obstacle);
    }
  }
  if (req.self_collision) m.checkSelfIndexed(box_W, req, out);
  return out;
}

}  // namespace manipcd::detail
