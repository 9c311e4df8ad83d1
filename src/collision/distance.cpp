#include "manipcd/collision/distance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "collision/link_box_chain.h"
#include "collision/point_box_kernel.h"
#include "collision/point_index.h"
#include "manipcd/core/error.h"

namespace manipcd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


Vec3 axisOf(const raw::BoxW<double>& b, int k) { return {b.axis[k][0], b.axis[k][1], b.axis[k][2]}; }
Vec3 centreOf(const raw::BoxW<double>& b) { return {b.c[0], b.c[1], b.c[2]}; }

// The closed form of distance.h. Inside means |u_k| <= h_k on every axis, the predicate of
// raw::pointInBox, and then the value is bit for bit -raw::smallestSlack, so that a distance <= 0
// is exactly a sample the points checker reports.
inline double signedDistance(const raw::BoxW<double>& b, double px, double py, double pz) {
  double u[3];
  raw::toBoxFrame(b, px, py, pz, u);
  const double e0 = std::fabs(u[0]) - b.h[0], e1 = std::fabs(u[1]) - b.h[1],
               e2 = std::fabs(u[2]) - b.h[2];
  if (e0 <= 0 && e1 <= 0 && e2 <= 0) return std::max(e0, std::max(e1, e2));
  const double x0 = std::max(e0, 0.0), x1 = std::max(e1, 0.0), x2 = std::max(e2, 0.0);
  return std::sqrt(x0 * x0 + x1 * x1 + x2 * x2);
}

// Distance plus witnesses, in the box frame first so that the normal of a point just outside a
// face is exact rather than a difference of nearly equal world coordinates.
double signedDistanceWitness(const raw::BoxW<double>& b, const Vec3& p_W, Vec3* p_box_W,
                             Vec3* normal_W) {
  double u[3];
  raw::toBoxFrame(b, p_W.x(), p_W.y(), p_W.z(), u);
  double e[3], q[3], n[3] = {0, 0, 0};
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    e[k] = std::fabs(u[k]) - b.h[k];
    inside &= e[k] <= 0;
    q[k] = u[k];
  }
  double d = 0.0;
  if (inside) {
    int face = 0;
    const double slack = raw::smallestSlack(b, p_W.x(), p_W.y(), p_W.z(), &face);
    const int k = face / 2;
    const double s = face % 2 == 0 ? 1.0 : -1.0;
    q[k] = s * b.h[k];
    n[k] = -s;
    d = -slack;
  } else {
    double x2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = std::max(e[k], 0.0);
      x2 += x * x;
      if (x > 0) q[k] = std::copysign(b.h[k], u[k]);
    }
    d = std::sqrt(x2);
    for (int k = 0; k < 3; ++k) {
      const double x = std::max(e[k], 0.0);
      n[k] = -std::copysign(x, u[k]) / d;
    }
  }
  Vec3 pb = centreOf(b), nw = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    pb += q[k] * axisOf(b, k);
    nw += n[k] * axisOf(b, k);
  }
  if (p_box_W) *p_box_W = pb;
  if (normal_W) *normal_W = nw;
  return d;
}

// Closest points of segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection
// 5.1.9); returns the squared distance.
double segmentSegment(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2, Vec3& c1,
                      Vec3& c2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 0 && e <= 0) {
    s = t = 0.0;
  } else if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double bb = d1.dot(d2), denom = a * e - bb * bb;
      s = denom > 0 ? std::clamp((bb * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (bb * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((bb - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
  return (c1 - c2).squaredNorm();
}

std::array<Vec3, 8> cornersOf(const raw::BoxW<double>& b) {
  std::array<Vec3, 8> v;
  for (int i = 0; i < 8; ++i) {
    Vec3 p = centreOf(b);
    for (int k = 0; k < 3; ++k) p += ((i >> k) & 1 ? 1.0 : -1.0) * b.h[k] * axisOf(b, k);
    v[i] = p;
  }
  return v;
}

// The 12 edges as corner index pairs (corners differ in exactly one bit).
constexpr std::array<std::array<int, 2>, 12> kEdges = {{{0, 1}, {2, 3}, {4, 5}, {6, 7},
                                                        {0, 2}, {1, 3}, {4, 6}, {5, 7},
                                                        {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// The 15 separating axes of two boxes: gap(n) = |n.t| - r_A(n) - r_B(n). The largest gap (> 0:
// apart) and the least overlap, each with its axis oriented from B toward A.
struct SeparatingAxes {
  double best_gap = -kInf, least_overlap = kInf;
  Vec3 gap_axis = Vec3::UnitX(), overlap_axis = Vec3::UnitX();
};

SeparatingAxes separatingAxes(const raw::BoxW<double>& A, const raw::BoxW<double>& B) {
  SeparatingAxes s;
  const Vec3 t = centreOf(B) - centreOf(A);
  auto test = [&](Vec3 n) {
    const double len = n.norm();
    if (!(len > 1e-12)) return;  // parallel edges: their plane is a face axis already
    n /= len;
    double r = 0.0;
    for (int k = 0; k < 3; ++k)
      r += A.h[k] * std::fabs(axisOf(A, k).dot(n)) + B.h[k] * std::fabs(axisOf(B, k).dot(n));
    const double tn = n.dot(t);
    const double gap = std::fabs(tn) - r;
    const Vec3 n_BA = tn > 0 ? Vec3(-n) : n;
    if (gap > s.best_gap) {
      s.best_gap = gap;
      s.gap_axis = n_BA;
    }
    if (-gap < s.least_overlap) {
      s.least_overlap = -gap;
      s.overlap_axis = n_BA;
    }
  };
  for (int k = 0; k < 3; ++k) test(axisOf(A, k));
  for (int k = 0; k < 3; ++k) test(axisOf(B, k));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) test(axisOf(A, i).cross(axisOf(B, j)));
  return s;
}

// Overlapping boxes: A translated by `overlap` along n (from B toward A) separates them; the
// point on B is the centroid of B's corners that reach furthest along n.
LinkPairDistance overlapDistance(const raw::BoxW<double>& B, const Vec3& n, double overlap) {
  const std::array<Vec3, 8> vB = cornersOf(B);
  double top = -kInf;
  for (const Vec3& v : vB) top = std::max(top, n.dot(v));
  const double tol = 1e-9 * (1.0 + Vec3(B.h[0], B.h[1], B.h[2]).norm());
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (const Vec3& v : vB)
    if (n.dot(v) >= top - tol) {
      sum += v;
      ++count;
    }
  LinkPairDistance out;
  out.distance = -overlap;
  out.normal_W = n;
  out.p_W = sum / count;
  out.p_link_W = out.p_W + n * out.distance;
  return out;
}

// Separated boxes: the closest pair of points (pa on A, pb on B) is a corner of one against the
// other box, or a point on an edge of each.
void closestPoints(const raw::BoxW<double>& A, const raw::BoxW<double>& B, Vec3& pa, Vec3& pb) {
  const std::array<Vec3, 8> vA = cornersOf(A), vB = cornersOf(B);
  double best = kInf;
  pa = pb = Vec3::Zero();
  auto corners = [&](const auto& verts, const raw::BoxW<double>& other, bool on_a) {
    for (const Vec3& v : verts) {
      Vec3 c;
      const double d = signedDistanceWitness(other, v, &c, nullptr);
      if (d < best) {
        best = d;
        pa = on_a ? v : c;
        pb = on_a ? c : v;
      }
    }
  };
  corners(vA, B, true);
  corners(vB, A, false);
  double best2 = best * best;
  for (const auto& ea : kEdges)
    for (const auto& eb : kEdges) {
      Vec3 c1, c2;
      const double d2 = segmentSegment(vA[ea[0]], vA[ea[1]], vB[eb[0]], vB[eb[1]], c1, c2);
      if (d2 < best2) {
        best2 = d2;
        pa = c1;
        pb = c2;
      }
    }
}

LinkPairDistance boxBox(const raw::BoxW<double>& A, const raw::BoxW<double>& B) {
  const SeparatingAxes axes = separatingAxes(A, B);
  if (axes.best_gap <= 0) return overlapDistance(B, axes.overlap_axis, axes.least_overlap);
  Vec3 pa, pb;
  closestPoints(A, B, pa, pb);
  LinkPairDistance out;
  out.distance = (pa - pb).norm();
  out.p_W = pb;
  out.p_link_W = pa;
  // Touching within round-off: the difference has no direction left; the best separating axis
  // does.
  out.normal_W = out.distance > 1e-12 ? Vec3((pa - pb) / out.distance) : axes.gap_axis;
  return out;
}

// Lexicographic (distance, sample index) minimum: ties go to the smallest index, whichever order
// the samples are visited in.
struct Best {
  double d = kInf;
  std::int64_t i = -1;
  void offer(double dd, std::int64_t ii) {
    if (dd < d || (dd == d && ii < i)) {
      d = dd;
      i = ii;
    }
  }
};

Best bruteForce(const raw::BoxW<double>& b, const PointsSoA& pts) {
  Best best;
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i)
    best.offer(signedDistance(b, pts.x[i], pts.y[i], pts.z[i]), static_cast<std::int64_t>(i));
  return best;
}

// Lower bound on the distance of any sample: the gap between the box's world AABB and the
// obstacle's AABB.
double aabbGap(const raw::BoxW<double>& b, const Obstacle& o) {
  double g2 = 0.0;
  for (int j = 0; j < 3; ++j) {
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e += std::fabs(b.axis[k][j]) * b.h[k];
    const double lo = b.c[j] - e, hi = b.c[j] + e;
    const double gap = std::max(o.aabb_min_W[j] - hi, lo - o.aabb_max_W[j]);
    if (gap > 0) g2 += gap * gap;
  }
  return std::sqrt(g2);
}

}  // namespace

double pointBoxSignedDistance(const Obb& box_W, const Vec3& p_W, Vec3* p_box_W, Vec3* normal_W) {
  return signedDistanceWitness(toRawBox(box_W), p_W, p_box_W, normal_W);
}

LinkPairDistance boxBoxSignedDistance(const Obb& a_W, const Obb& b_W) {
  return boxBox(toRawBox(a_W), toRawBox(b_W));
}

SampleDistance DistanceResult::minObstacle() const {
  SampleDistance best;
  for (const SampleDistance& d : per_link)
    if (d.distance < best.distance) best = d;
  return best;
}

LinkPairDistance DistanceResult::minSelf() const {
  LinkPairDistance best;
  for (const LinkPairDistance& d : self)
    if (d.distance < best.distance) best = d;
  return best;
}

struct DistanceQuery::Impl {
  RobotModel robot;
  Scene scene;
  std::vector<int> links;
  std::vector<Obb> obb_L;
  LinkBoxChain chain;
  PointIndex index;
  std::vector<std::pair<std::size_t, std::size_t>> self_slots;

  Best indexed(const raw::BoxW<double>& b, int obstacle) const;
  SampleDistance witness(const raw::BoxW<double>& b, int link, int obstacle, const Best& best) const;
};

// Bounded searches: every sample within g of the box lies in the box grown by g, and forLeaves
// visits every leaf that may meet that grown box, so once the best distance found is <= g no
// unvisited sample can beat it (nor tie: unvisited ones are farther than g). The first radius is
// the AABB gap (a lower bound) plus a step that grows fourfold; a hit at distance d > g gives the
// exact final radius d. After a few empty rounds the plain loop is cheaper.
Best DistanceQuery::Impl::indexed(const raw::BoxW<double>& b, int obstacle) const {
  const Obstacle& o = scene.obstacles[obstacle];
  if (o.samples.points.empty()) return {};
  const double* X = index.x(obstacle);
  const double* Y = index.y(obstacle);
  const double* Z = index.z(obstacle);
  const double lower = aabbGap(b, o);
  double step = std::max(0.02, 2.0 * o.samples.covering_radius);
  double g = lower + step;
  for (int round = 0; round < 8; ++round) {
    Best best;
    index.forLeaves(obstacle, b, g, [&](std::size_t first, std::size_t n) {
      for (std::size_t i = first; i < first + n; ++i)
        best.offer(signedDistance(b, X[i], Y[i], Z[i]), index.originalIndex(obstacle, i));
      return false;
    });
    if (best.i >= 0 && best.d <= g) return best;
    if (best.i >= 0) {
      g = best.d;
      continue;
    }
    if (round >= 3) break;
    step *= 4.0;
    g = lower + step;
  }
  return bruteForce(b, o.samples.points);
}

SampleDistance DistanceQuery::Impl::witness(const raw::BoxW<double>& b, int link, int obstacle,
                                            const Best& best) const {
  SampleDistance s;
  s.link = link;
  if (best.i < 0) return s;
  s.obstacle = obstacle;
  s.point = best.i;
  s.p_W = scene.obstacles[obstacle].samples.points[static_cast<std::size_t>(best.i)];
  s.distance = signedDistanceWitness(b, s.p_W, &s.p_link_W, &s.normal_W);
  // A cloud of balls: every ball's distance is its centre's minus the radius, so the nearest
  // centre is the nearest ball, and the witness moves to the ball's surface toward the box.
  if (const auto r = scene.obstacles[obstacle].cloud_radius; r && *r > 0.0) {
    s.distance -= *r;
    s.p_W += s.normal_W * *r;
  }
  return s;
}

DistanceQuery::DistanceQuery(const RobotModel& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.robot = robot;
  m.scene = scene;
  if (robot.collisionLinks().empty())
    fail(robot.urdfPath().string(), "robot has no link with collision geometry");
  for (int l : robot.collisionLinks()) {
    m.links.push_back(l);
    m.obb_L.push_back(*robot.links()[l].obb_L);
  }
  m.chain = LinkBoxChain(m.robot, m.links, m.obb_L);
  m.index = PointIndex(m.scene);
  auto slot = [&m](int link) {
    return static_cast<std::size_t>(std::find(m.links.begin(), m.links.end(), link) -
                                    m.links.begin());
  };
  for (const auto& [a, b] : m.robot.selfCollisionPairs()) m.self_slots.emplace_back(slot(a), slot(b));
}

DistanceQuery::~DistanceQuery() = default;
DistanceQuery::DistanceQuery(DistanceQuery&&) noexcept = default;
DistanceQuery& DistanceQuery::operator=(DistanceQuery&&) noexcept = default;

const RobotModel& DistanceQuery::robot() const { return impl_->robot; }
const Scene& DistanceQuery::scene() const { return impl_->scene; }

std::vector<Obb> DistanceQuery::linkBoxes(std::span<const double> q, double margin) const {
  const Impl& m = *impl_;
  if (static_cast<int>(q.size()) != m.robot.numDof())
    fail("DistanceQuery", "configuration has " + std::to_string(q.size()) + " values, robot has " +
                              std::to_string(m.robot.numDof()) + " joints");
  std::vector<raw::BoxW<double>> raw_W(m.links.size());
  m.chain.rawBoxes(q, raw_W);
  std::vector<Obb> out;
  for (const raw::BoxW<double>& b : raw_W) out.push_back(toObb(grown(b, margin)));
  return out;
}

DistanceResult DistanceQuery::compute(std::span<const double> q,
                                      const DistanceRequest& request) const {
  const Impl& m = *impl_;
  if (static_cast<int>(q.size()) != m.robot.numDof())
    fail("DistanceQuery::compute", "configuration has " + std::to_string(q.size()) +
                                       " values, robot has " + std::to_string(m.robot.numDof()) +
                                       " joints");
  if (!(request.margin >= 0.0) || !std::isfinite(request.margin))
    fail("DistanceQuery::compute", "margin must be a finite value >= 0");
  thread_local std::vector<raw::BoxW<double>> raw_W;
  raw_W.resize(m.links.size());
  m.chain.rawBoxes(q, raw_W);
  for (raw::BoxW<double>& b : raw_W) b = grown(b, request.margin);

  DistanceResult out;
  const std::size_t no = m.scene.obstacles.size();
  if (request.obstacles) {
    out.link_obstacle.reserve(m.links.size() * no);
    for (std::size_t li = 0; li < m.links.size(); ++li) {
      SampleDistance row;
      row.link = m.links[li];
      for (std::size_t oi = 0; oi < no; ++oi) {
        const int obstacle = static_cast<int>(oi);
        const Best best = request.use_index
                              ? m.indexed(raw_W[li], obstacle)
                              : bruteForce(raw_W[li], m.scene.obstacles[oi].samples.points);
        out.link_obstacle.push_back(m.witness(raw_W[li], m.links[li], obstacle, best));
        if (out.link_obstacle.back().distance < row.distance) row = out.link_obstacle.back();
      }
      out.per_link.push_back(row);
    }
  }
  if (request.self_collision) {
    for (const auto& [sa, sb] : m.self_slots) {
      LinkPairDistance d = boxBox(raw_W[sa], raw_W[sb]);
      d.link = m.links[sa];
      d.other_link = m.links[sb];
      out.self.push_back(d);
    }
  }
  return out;
}

}  // namespace manipcd
