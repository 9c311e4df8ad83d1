#include "collision/narrow_phase/narrow_phase.h"
#include "collision/narrow_phase/sat_lanes.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "collision/link_box_chain.h"
#include "collision/points_in_box_cpu.h"
#include "manipcd/core/error.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/geometry/obb.h"

namespace manipcd::narrow {

Mode modeOf(const Request& r) {
  if (r.method == Method::kExact) return Mode::kExact;
  return r.certified ? Mode::kCertified : Mode::kPoints;
}

namespace {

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

// A link wholly inside an obstacle (no sample or face reveals it) as a contact: the link centre,
// no direction.
Contact containmentContact(int link, int obstacle, const Vec3& centre_F, double depth) {
  Contact c;
  c.link = link;
  c.obstacle = obstacle;
  c.p_W = centre_F;
  c.depth = depth;
  return c;
}

// Runs of samples that may lie within `grow` of the box: visit(x, y, z, orig, n) with orig
// null when run position i is sample i itself (orig: the tree's int32 indices, or the
// candidates' int64 ones, so visit takes either). Stops when visit returns true.
template <typename Visit>
bool forSampleRuns(const Samples& s, const raw::BoxW<double>& b, double grow, Visit&& visit) {
  if (s.use_candidates) {
    // Gathered so that the run loops below read them as they read a leaf.
    thread_local PointsSoA gathered;
    gathered.x.clear();
    gathered.y.clear();
    gathered.z.clear();
    for (std::int64_t i : s.candidates) gathered.push_back((*s.points)[static_cast<std::size_t>(i)]);
    return visit(gathered.x.data(), gathered.y.data(), gathered.z.data(), s.candidates.data(),
                 s.candidates.size());
  }
  if (s.tree)
    return s.tree->forLeaves(b, grow, [&](std::size_t first, std::size_t n) {
      return visit(s.x + first, s.y + first, s.z + first, s.orig + first, n);
    });
  const PointsSoA& p = *s.points;
  return visit(p.x.data(), p.y.data(), p.z.data(), static_cast<const std::int32_t*>(nullptr),
               p.size());
}

template <typename Index>
std::int64_t originalOf(const Index* orig, std::size_t i) {
  return orig ? static_cast<std::int64_t>(orig[i]) : static_cast<std::int64_t>(i);
}

// Is some sample inside the box? (verdict only, stops at the first).
bool anySampleInside(const Samples& s, const raw::BoxW<double>& b, Result& out) {
  return forSampleRuns(s, b, 0.0, [&](const double* x, const double* y, const double* z,
                                      const auto*, std::size_t n) {
    const std::size_t k = raw::firstPointInBox(b, x, y, z, n);
    out.tests += (k < n) ? k + 1 : n;
    return k < n;
  });
}

// Samples meeting the predicate (inside the box, or within `reach` of it when reach > 0), as
// sorted original indices in `hits`.
void samplesMeeting(const Samples& s, const raw::BoxW<double>& b, double reach,
                    std::vector<std::int64_t>& hits, Result& out) {
  hits.clear();
  const double reach2 = reach * reach;
  forSampleRuns(s, b, reach, [&](const double* x, const double* y, const double* z,
                                 const auto* orig, std::size_t n) {
    out.tests += n;
    for (std::size_t i = 0; i < n; ++i) {
      const bool meets = reach > 0.0 ? distanceSqToBox(b, x[i], y[i], z[i]) <= reach2
                                     : raw::pointInBox(b, x[i], y[i], z[i]);
      if (meets) hits.push_back(originalOf(orig, i));
    }
    return false;
  });
  std::sort(hits.begin(), hits.end());
}

std::vector<std::int64_t>& scratchHits() {
  thread_local std::vector<std::int64_t> hits;
  return hits;
}

Vec3 centreOf(const raw::BoxW<double>& b) { return {b.c[0], b.c[1], b.c[2]}; }

// True when some sample lies within `reach` (Euclidean) of the closed box; counts each test.
bool anySampleWithin(const raw::BoxW<double>& b, const Samples& s, double reach, Result& out) {
  const double reach2 = reach * reach;
  return forSampleRuns(s, b, reach, [&](const double* x, const double* y, const double* z,
                                        const auto*, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      ++out.tests;
      if (distanceSqToBox(b, x[i], y[i], z[i]) <= reach2) return true;
    }
    return false;
  });
}

// Samples inside the box as contacts; true when there was one.
bool addSampleContacts(const raw::BoxW<double>& b, const Samples& s, int link, int obstacle,
                       PairContacts& pair, Result& out) {
  std::vector<std::int64_t>& hits = scratchHits();
  samplesMeeting(s, b, 0.0, hits, out);
  for (std::int64_t i : hits)
    pair.add(pointContact(b, *s.points, static_cast<std::size_t>(i), link, obstacle));
  return !hits.empty();
}

bool decidePoints(const raw::BoxW<double>& b, const Samples& s, const PairQuery& q, int link,
                  int obstacle, Result& out) {
  if (q.contacts == ContactMode::kNone) {
    if (!anySampleInside(s, b, out)) return false;
    out.colliding = true;
    out.pairs.push_back({link, obstacle, -1});
    return true;
  }
  PairContacts pair(q, out);
  addSampleContacts(b, s, link, obstacle, pair, out);
  return pair.finish(link, obstacle);
}

bool decideCertified(const raw::BoxW<double>& b, const ObstacleShape& shape, const Samples& s,
                     const PairQuery& q, int link, int obstacle, Result& out) {
  const double reach = s.covering_radius + kCertifiedSlack;
  const Vec3 centre = centreOf(b);
  // (b) first: one plane test, and it settles a link wholly inside the obstacle's solid (its
  // hull when not convex).
  const double centre_slack = shape.kind == ObstacleShape::Kind::kPoints
                                  ? std::numeric_limits<double>::infinity()
                                  : shape.solid.maxSlack(centre);
  const bool contained = centre_slack <= kCertifiedSlack;
  ++out.tests;
  if (q.contacts == ContactMode::kNone) {
    if (!contained && !anySampleWithin(b, s, reach, out)) return false;
    out.colliding = true;
    out.pairs.push_back({link, obstacle, -1});
    return true;
  }
  std::vector<std::int64_t>& hits = scratchHits();
  samplesMeeting(s, b, reach, hits, out);
  PairContacts pair(q, out);
  for (std::int64_t i : hits)
    pair.add(pointContact(b, *s.points, static_cast<std::size_t>(i), link, obstacle));
  if (!pair.hit() && contained) pair.add(containmentContact(link, obstacle, centre, centre_slack));
  return pair.finish(link, obstacle);
}

// A point cloud: the points (r = 0) or closed balls of radius r > 0 are the geometry, in every
// mode. A ball meets the closed box exactly when its centre is within r of it (Euclidean). The
// index's tree is queried with the box grown by r, which holds the box's r-neighbourhood.
bool decideCloud(const raw::BoxW<double>& b, double r, const Samples& s, const PairQuery& q,
                 int link, int obstacle, Result& out) {
  if (r == 0.0) return decidePoints(b, s, {Mode::kPoints, q.contacts, q.max_contacts}, link, obstacle, out);
  if (q.contacts == ContactMode::kNone) {
    if (!anySampleWithin(b, s, r, out)) return false;
    out.colliding = true;
    out.pairs.push_back({link, obstacle, -1});
    return true;
  }
  std::vector<std::int64_t>& hits = scratchHits();
  samplesMeeting(s, b, r, hits, out);
  PairContacts pair(q, out);
  for (std::int64_t i : hits) {
    const std::size_t k = static_cast<std::size_t>(i);
    const Vec3 p = (*s.points)[k];
    const double d2 = distanceSqToBox(b, p.x(), p.y(), p.z());
    Contact c;
    if (d2 == 0.0) {
      // Centre inside the box: the face of least slack, pushed out by the radius; the point on
      // the link (p_W + normal * depth) is the centre's projection on that face.
      c = pointContact(b, *s.points, k, link, obstacle);
      c.depth -= r;
      c.p_W = p + c.normal_W * r;
    } else {
      // Centre outside: the closest box point q; the ball's point toward it lies on the
      // obstacle, and p_W + normal * depth = q.
      double u[3];
      raw::toBoxFrame(b, p.x(), p.y(), p.z(), u);
      Vec3 qb(b.c[0], b.c[1], b.c[2]);
      for (int a = 0; a < 3; ++a)
        qb += std::clamp(u[a], -b.h[a], b.h[a]) * Vec3(b.axis[a][0], b.axis[a][1], b.axis[a][2]);
      const double d = std::sqrt(d2);
      c.link = link;
      c.obstacle = obstacle;
      c.point = i;
      c.normal_W = (qb - p) / d;
      c.p_W = p + c.normal_W * r;
      c.depth = d - r;
    }
    pair.add(c);
  }
  return pair.finish(link, obstacle);
}

// The exact test of a convex obstacle. With `sat` the least-overlap axis is tracked (contacts).
bool convexOverlaps(const raw::BoxW<double>& b, const ObstacleShape& shape,
                    raw::SatOut<double>* sat, Vec3* lp_witness, double* lp_depth, Result& out) {
  ++out.tests;
  const double tol = shape.tolerance();
  using raw::SatVerdict;
  if (shape.kind == ObstacleShape::Kind::kBox)
    // Verdict only: the predicate the batch path's lanes run (sat_lanes.h).
    return sat ? raw::satBoxBox<double, true>(b, shape.box, tol, 0.0, sat) != SatVerdict::kSeparated
               : !raw::satBoxBoxSeparated<double, double>(b, shape.box, tol, false);
  if (static_cast<int>(shape.vx.size()) <= ObstacleShape::kSatMaxVertices)
    return (sat ? raw::satBoxConvex<double, true>(b, shape.convexView(), tol, 0.0, sat)
                : raw::satBoxConvex<double, false>(b, shape.convexView(), tol, 0.0)) !=
           SatVerdict::kSeparated;
  const IntersectionResult r = intersectPolyhedra(Polyhedron::fromObb(toObb(b)), shape.solid);
  if (lp_witness) *lp_witness = r.witness;
  if (lp_depth) *lp_depth = r.depth;
  if (sat) sat->depth = -1.0;  // no axis: the caller uses the LP witness
  return r.intersecting;
}

bool decideExactConvex(const raw::BoxW<double>& b, const ObstacleShape& shape, const Samples& s,
                       const PairQuery& q, int link, int obstacle, Result& out) {
  if (q.contacts == ContactMode::kNone) {
    if (!convexOverlaps(b, shape, nullptr, nullptr, nullptr, out)) return false;
    out.colliding = true;
    out.pairs.push_back({link, obstacle, -1});
    return true;
  }
  raw::SatOut<double> sat{};
  Vec3 witness = Vec3::Zero();
  double lp_depth = 0.0;
  if (!convexOverlaps(b, shape, &sat, &witness, &lp_depth, out)) return false;
  PairContacts pair(q, out);
  if (!addSampleContacts(b, s, link, obstacle, pair, out)) {
    if (sat.depth >= -shape.tolerance()) pair.add(satContact(b, sat, link, obstacle));
    else pair.add(containmentContact(link, obstacle, witness, std::min(lp_depth, 0.0)));
  }
  return pair.finish(link, obstacle);
}

// The first triangle of the mesh that the box meets (tracking its least-overlap axis in *sat
// when given), or false.
bool anyTriangleMeets(const raw::BoxW<double>& b, const ObstacleShape& shape,
                      raw::SatOut<double>* sat, Result& out) {
  const double tol = shape.tolerance();
  const double* t = shape.triangles.data();
  return shape.tri_tree.forLeaves(b, 0.0, [&](std::size_t first, std::size_t n) {
    for (std::size_t i = first; i < first + n; ++i) {
      ++out.tests;
      const double* p = t + 9 * i;
      const raw::SatVerdict v =
          sat ? raw::satBoxTriangle<double, true>(b, p, p + 3, p + 6, tol, 0.0, sat)
              : raw::satBoxTriangle<double, false>(b, p, p + 3, p + 6, tol, 0.0);
      if (v != raw::SatVerdict::kSeparated) return true;
    }
    return false;
  });
}

bool decideExactMesh(const raw::BoxW<double>& b, const ObstacleShape& shape, const Samples& s,
                     const PairQuery& q, int link, int obstacle, Result& out) {
  const bool want_contacts = q.contacts != ContactMode::kNone;
  PairContacts pair(q, out);
  auto collide = [&]() {
    if (want_contacts) return pair.finish(link, obstacle);
    out.colliding = true;
    out.pairs.push_back({link, obstacle, -1});
    return true;
  };
  // (1) The samples: one inside decides; none within ρ (a bound) rules out every surface point.
  const double rho_reach = s.covering_radius + kCertifiedSlack;
  const bool bound = s.covering_radius_is_bound && std::isfinite(s.covering_radius) &&
                     (!s.use_candidates || s.candidates_reach >= rho_reach);
  const double reach = bound ? rho_reach : 0.0;
  bool inside = false, near = false;
  if (want_contacts) {
    inside = addSampleContacts(b, s, link, obstacle, pair, out);
    if (!inside && bound) {
      std::vector<std::int64_t>& hits = scratchHits();
      samplesMeeting(s, b, reach, hits, out);
      near = !hits.empty();
    }
  } else {
    const double reach2 = reach * reach;
    forSampleRuns(s, b, reach, [&](const double* x, const double* y, const double* z,
                                   const auto*, std::size_t n) {
      out.tests += n;
      for (std::size_t i = 0; i < n; ++i) {
        if (raw::pointInBox(b, x[i], y[i], z[i])) return inside = true;
        near |= bound && distanceSqToBox(b, x[i], y[i], z[i]) <= reach2;
      }
      return false;
    });
  }
  if (inside) return collide();
  const Vec3 centre = centreOf(b);
  // (2) No surface point in the box: it collides only when wholly inside a closed mesh.
  if (bound && !near) {
    ++out.tests;
    if (!shape.containsPoint(centre)) return false;
    if (want_contacts) pair.add(containmentContact(link, obstacle, centre, 0.0));
    return collide();
  }
  // (3) The triangles near the box, then containment.
  raw::SatOut<double> sat{};
  if (anyTriangleMeets(b, shape, want_contacts ? &sat : nullptr, out)) {
    if (want_contacts) pair.add(satContact(b, sat, link, obstacle));
    return collide();
  }
  ++out.tests;
  if (!shape.containsPoint(centre)) return false;
  if (want_contacts) pair.add(containmentContact(link, obstacle, centre, 0.0));
  return collide();
}

}  // namespace

void polyhedronSampleContacts(const Polyhedron& P, const PointsSoA& pts, int link, int obstacle,
                              std::vector<Contact>& contacts) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Eigen::Index face = 0;
    const double slack = (P.A * pts[i] - P.b).maxCoeff(&face);
    if (slack > 0) continue;
    Contact c;
    c.link = link;
    c.obstacle = obstacle;
    c.point = static_cast<std::int64_t>(i);
    c.p_W = pts[i];
    c.normal_W = -P.A.row(face).transpose();
    c.depth = slack;
    contacts.push_back(c);
  }
}

Contact satContact(const raw::BoxW<double>& b, const raw::SatOut<double>& sat, int link,
                   int obstacle) {
  const Vec3 n(sat.axis[0], sat.axis[1], sat.axis[2]);
  Vec3 support = centreOf(b);
  for (int k = 0; k < 3; ++k) {
    const Vec3 u(b.axis[k][0], b.axis[k][1], b.axis[k][2]);
    const double along = u.dot(n);
    support -= (along > 0 ? b.h[k] : along < 0 ? -b.h[k] : 0.0) * u;
  }
  const double overlap = std::max(sat.depth, 0.0);
  Contact c;
  c.link = link;
  c.obstacle = obstacle;
  c.p_W = support + n * overlap;
  c.normal_W = n;
  c.depth = -overlap;
  return c;
}

bool decidePair(const raw::BoxW<double>& b, const ObstacleShape& shape, const Samples& s,
                const PairQuery& q, int link, int obstacle, Result& out) {
  if (shape.kind == ObstacleShape::Kind::kPoints)
    return decideCloud(b, shape.point_radius, s, q, link, obstacle, out);
  switch (q.mode) {
    case Mode::kPoints: return decidePoints(b, s, q, link, obstacle, out);
    case Mode::kCertified: return decideCertified(b, shape, s, q, link, obstacle, out);
    case Mode::kExact:
      switch (shape.kind) {
        case ObstacleShape::Kind::kMesh: return decideExactMesh(b, shape, s, q, link, obstacle, out);
        default: return decideExactConvex(b, shape, s, q, link, obstacle, out);
      }
  }
  return false;
}

bool decideSelfPair(const raw::BoxW<double>& a, const raw::BoxW<double>& b, Mode mode, bool use_lp,
                    ContactMode contacts, int link_a, int link_b, Result& out) {
  ++out.tests;
  Contact c;
  if (mode == Mode::kExact) {
    double scale = 1.0;
    for (int k = 0; k < 3; ++k) scale = std::max({scale, std::fabs(a.c[k]), std::fabs(b.c[k])});
    const double tol = raw::kSatTolerance + 1e-14 * scale;
    raw::SatOut<double> sat{};
    const bool hit =
        contacts == ContactMode::kNone
            ? !raw::satBoxBoxSeparated<double, double>(a, b, tol, false)  // as the batch lanes
            : raw::satBoxBox<double, true>(a, b, tol, 0.0, &sat) != raw::SatVerdict::kSeparated;
    if (!hit) return false;
    // The contact of link a against link b, as against an obstacle: the point lies on b.
    c = satContact(a, sat, link_a, -1);
  } else {
    const Obb A = toObb(a), B = toObb(b);
    IntersectionResult r;
    bool hit = false;
    if (use_lp) {
      r = intersectPolyhedra(Polyhedron::fromObb(A), Polyhedron::fromObb(B));
      hit = r.intersecting;
    } else {
      hit = obbsOverlapSat(A, B);
    }
    if (!hit) return false;
    c.link = link_a;
    c.p_W = r.witness;
    c.depth = r.depth;
  }
  out.colliding = true;
  out.pairs.push_back({link_a, -1, link_b});
  if (contacts == ContactMode::kNone) return true;
  c.other_link = link_b;
  out.contacts.push_back(c);
  return true;
}

}  // namespace manipcd::narrow
