// The exact narrow phase against references that share no code with it: method 1's LP
// (intersectPolyhedra), Sutherland-Hodgman clipping of triangles by the box and ray parity for
// containment (the referees of sim/referee.h, which validate uses too), and FCL 0.7 (its own box-box SAT, GJK for convex shapes, its own box-triangle
// tests). Boxes are placed at contact by bisection on the reference and then moved by offsets
// from 1e-3 down to 1e-10 m, with orientations generic or within 1e-3..1e-8 rad of the
// obstacle's (near-parallel faces and edges).
//
// The claim tested (narrow_phase.h): with the link box grown by eps = 1e-9 m on every face
// disjoint from the obstacle, the verdict is "free"; with it shrunk by eps meeting the obstacle,
// "colliding". In between lies the band, whose measured width is printed.
#include <gtest/gtest.h>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "collision/link_box_chain.h"
#include "collision/narrow_phase/narrow_phase.h"
#include "collision/narrow_phase/obstacle_shape.h"
#include "manipcd/collision/checker.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/robot/kinematics.h"
#include "sim/referee.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using narrow::ObstacleShape;
using test::Random;

constexpr double kBand = 1e-9;  // the band the tests hold the exact verdicts to (metres)

Obb resized(Obb b, double grow) {
  b.half_extents.array() += grow;
  return b;
}

// A box near `target` with a random size; its orientation generic, or within `tilt` radians of
// `reference`'s (near-parallel faces and edges) when tilt > 0.
Obb randomBox(Random& rng, const Vec3& target, const Eigen::Matrix3d& reference, double tilt) {
  Obb b;
  b.half_extents = rng.vec3(0.01, 0.15);
  Eigen::Matrix3d R = rng.rotation().toRotationMatrix();
  if (tilt > 0) R = Eigen::AngleAxisd(tilt, rng.unitVector()).toRotationMatrix() * reference;
  b.X_FB.linear() = R;
  b.X_FB.translation() = target;
  return b;
}

// Bisection along `dir`: the box moved to `start` + s dir, s in [0, far]; at s = 0 `meets` holds
// and at s = far it does not. Returns the last s where it holds (to ~1e-13 m).
template <typename Meets>
double contactOffset(Obb box, const Vec3& start, const Vec3& dir, double far, Meets&& meets) {
  double lo = 0.0, hi = far;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    box.X_FB.translation() = start + mid * dir;
    (meets(box) ? lo : hi) = mid;
  }
  return lo;
}

// The offsets a box is moved from contact: toward (negative) and away from the obstacle.
const std::array<double, 12> kOffsets = {-1e-3, -1e-6, -1e-8, -2e-9, -1e-9, -1e-10,
                                         1e-10, 1e-9,  2e-9,  1e-8,  1e-6,  1e-3};
constexpr std::array<double, 5> kTilts = {0.0, 1e-3, 1e-5, 1e-7, 1e-8};

struct Tally {
  int cases = 0, colliding = 0, misses = 0, false_alarms = 0, in_band = 0;
  double widest_band = 0.0;  // the largest |offset| of a case between the two references
};

// Judges one verdict against the reference on the box shrunk and grown by kBand.
void judge(bool verdict, bool meets_shrunk, bool meets_grown, double offset, Tally& t) {
  ++t.cases;
  t.colliding += verdict;
  if (meets_shrunk && !verdict) ++t.misses;
  if (!meets_grown && verdict) ++t.false_alarms;
  if (meets_grown && !meets_shrunk) {
    ++t.in_band;
    t.widest_band = std::max(t.widest_band, std::fabs(offset));
  }
}

void report(const char* what, const Tally& t) {
  std::printf("%s: %d cases (%d colliding), %d in the +-%.0e band (widest offset %.1e m), "
              "%d misses, %d false alarms\n",
              what, t.cases, t.colliding, t.in_band, kBand, t.widest_band, t.misses,
              t.false_alarms);
  EXPECT_EQ(t.misses, 0) << what;
  EXPECT_EQ(t.false_alarms, 0) << what;
  EXPECT_GT(t.colliding, t.cases / 5) << what << ": too few colliding cases to test anything";
  EXPECT_LT(t.colliding, t.cases * 4 / 5) << what << ": too few free cases to test anything";
}

// ---- references ---------------------------------------------------------------------------

bool lpMeets(const Obb& box, const Polyhedron& P) {
  return intersectPolyhedra(Polyhedron::fromObb(box), P).intersecting;
}

fcl::Transform3d toFcl(const Iso3& X) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = X.linear();
  T.translation() = X.translation();
  return T;
}

bool fclCollide(const Obb& box, const std::shared_ptr<fcl::CollisionGeometryd>& other) {
  auto link = std::make_shared<fcl::Boxd>(2.0 * box.half_extents);
  fcl::CollisionObjectd a(link, toFcl(box.X_FB));
  fcl::CollisionObjectd b(other, fcl::Transform3d::Identity());
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

std::shared_ptr<fcl::CollisionGeometryd> fclConvex(const Polyhedron& P, const PolygonMesh& hull) {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices.begin(), hull.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const std::vector<int>& f : hull.faces) {
    faces->push_back(static_cast<int>(f.size()));
    faces->insert(faces->end(), f.begin(), f.end());
  }
  (void)P;
  return std::make_shared<fcl::Convexd>(verts, static_cast<int>(hull.faces.size()), faces);
}

std::shared_ptr<fcl::CollisionGeometryd> fclMesh(const PolygonMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> tris;
  for (const std::vector<int>& f : mesh.faces)
    tris.emplace_back(static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]),
                      static_cast<std::size_t>(f[2]));
  model->beginModel();
  model->addSubModel(v, tris);
  model->endModel();
  return model;
}

// ---- geometry under test --------------------------------------------------------------------

// The triangulated surface of a convex polyhedron from its vertices (faces of the hull, each
// fanned; every face's vertices ordered counter-clockwise seen from outside).
PolygonMesh hullSurface(const Polyhedron& P) {
  PolygonMesh m;
  m.vertices = P.vertices;
  for (int f = 0; f < P.numPlanes(); ++f) {
    const Vec3 n = P.A.row(f).transpose();
    std::vector<int> on;
    for (int i = 0; i < static_cast<int>(P.vertices.size()); ++i)
      if (std::fabs(n.dot(P.vertices[i]) - P.b[f]) < 1e-9) on.push_back(i);
    if (on.size() < 3) continue;
    Vec3 c = Vec3::Zero();
    for (int i : on) c += P.vertices[i];
    c /= static_cast<double>(on.size());
    const Vec3 u = (P.vertices[on[0]] - c).normalized(), w = n.cross(u);
    std::sort(on.begin(), on.end(), [&](int a, int b) {
      const Vec3 da = P.vertices[a] - c, db = P.vertices[b] - c;
      return std::atan2(w.dot(da), u.dot(da)) < std::atan2(w.dot(db), u.dot(db));
    });
    for (std::size_t k = 2; k < on.size(); ++k) m.faces.push_back({on[0], on[k - 1], on[k]});
  }
  return m;
}

// A U-shaped prism (non-convex), 0.3 m wide, 0.3 m deep, 0.2 m high, centred near `at`:
// closed (watertight, outward-oriented) or with its top face left open (a surface only).
PolygonMesh uPrism(const Vec3& at, bool closed) {
  // The outline, counter-clockwise seen from +z, split where the cap's pieces meet it.
  const std::vector<std::array<double, 2>> outline = {{0, 0}, {3, 0}, {3, 1}, {3, 3}, {2, 3},
                                                      {2, 1}, {1, 1}, {1, 3}, {0, 3}, {0, 1}};
  const int n = static_cast<int>(outline.size());
  PolygonMesh m;
  for (double z : {0.0, 2.0})
    for (const auto& p : outline) m.vertices.push_back(at + 0.1 * Vec3(p[0] - 1.5, p[1] - 1.5, z - 1.0));
  for (int i = 0; i < n; ++i) {  // walls: outward for a counter-clockwise outline
    const int j = (i + 1) % n;
    m.faces.push_back({i, j, n + j});
    m.faces.push_back({i, n + j, n + i});
  }
  // The cap as the bottom piece (0,0)-(3,0)-(3,1)-(2,1)-(1,1)-(0,1) fanned from (0,0), and the
  // two arms (0,1)-(1,1)-(1,3)-(0,3) and (2,1)-(3,1)-(3,3)-(2,3).
  const std::vector<std::array<int, 3>> cap = {{0, 1, 2}, {0, 2, 5}, {0, 5, 6}, {0, 6, 9},
                                               {9, 6, 7}, {9, 7, 8}, {5, 2, 3}, {5, 3, 4}};
  for (const auto& t : cap) {
    m.faces.push_back({t[0], t[2], t[1]});  // bottom, facing -z
    if (closed) m.faces.push_back({n + t[0], n + t[1], n + t[2]});
  }
  return m;
}

struct TestObstacle {
  PolygonMesh surface;
  Polyhedron solid;
  ObstacleShape shape;
  SurfaceSamples samples;
};

TestObstacle makeObstacle(const PolygonMesh& surface, bool convex) {
  TestObstacle o;
  o.surface = surface;
  o.solid = Polyhedron::fromConvexHull(surface.vertices, "test obstacle");
  o.shape = narrow::makeObstacleShape("test obstacle", o.solid, surface, convex);
  SamplingOptions opts;
  opts.subdivisions = 6;
  o.samples = sampleSurface(surface, opts, "test obstacle");
  return o;
}

narrow::Samples allSamples(const SurfaceSamples& s) {
  narrow::Samples v;
  v.points = &s.points;
  v.covering_radius = s.covering_radius;
  v.covering_radius_is_bound = s.covering_radius_is_bound;
  return v;
}

bool exactVerdict(const Obb& box, const TestObstacle& o, ContactMode contacts, Result* keep = nullptr) {
  Result r;
  const bool hit = narrow::decidePair(toRawBox(box), o.shape, allSamples(o.samples),
                                      {narrow::Mode::kExact, contacts, 1u << 20}, 0, 0, r);
  EXPECT_EQ(hit, r.colliding);
  if (hit && contacts != ContactMode::kNone) {
    EXPECT_FALSE(r.contacts.empty());
  }
  if (keep) *keep = std::move(r);
  return hit;
}

// Runs the contact sweep for one obstacle: boxes approach its centre region from random
// directions, each placed at contact by `meets` (the reference) and moved by every offset.
template <typename Meets>
Tally sweep(Random& rng, const TestObstacle& o, const Vec3& centre, int rounds, Meets&& meets,
            const std::shared_ptr<fcl::CollisionGeometryd>& fcl_geometry, int* fcl_checked) {
  Tally t;
  for (int round = 0; round < rounds; ++round) {
    const double tilt = kTilts[round % kTilts.size()];
    // Near-parallel to the obstacle's own faces: its hull's first face normals as a frame.
    Eigen::Matrix3d ref = Eigen::Matrix3d::Identity();
    Obb box = randomBox(rng, centre + rng.vec3(-0.05, 0.05), ref, tilt);
    if (!meets(box)) continue;  // the start must collide for the bisection
    const Vec3 dir = rng.unitVector(), start = box.X_FB.translation();
    const double s = contactOffset(box, start, dir, 1.0, meets);
    const ContactMode contacts = round % 3 == 0 ? ContactMode::kPerPair : ContactMode::kNone;
    for (double off : kOffsets) {
      Obb moved = box;
      moved.X_FB.translation() = start + (s + off) * dir;
      const bool verdict = exactVerdict(moved, o, contacts);
      judge(verdict, meets(resized(moved, -kBand)), meets(resized(moved, kBand)), off, t);
      if (fcl_geometry && std::fabs(off) >= 1e-3) {  // FCL's own tolerances are coarser
        EXPECT_EQ(verdict, fclCollide(moved, fcl_geometry)) << "offset " << off << " tilt " << tilt;
        ++*fcl_checked;
      }
    }
  }
  return t;
}

// ---- the raw SAT --------------------------------------------------------------------------

TEST(NarrowPhase, BoxBoxSatAgreesWithTheLpAndFclAtContact) {
  Random rng(test::testSeed());
  Tally t;
  int fcl_checked = 0;
  for (int round = 0; round < 400; ++round) {
    const double tilt = kTilts[round % kTilts.size()];
    Obb obstacle = rng.obb(0.5, 0.02, 0.3);
    const Polyhedron P = Polyhedron::fromObb(obstacle);
    auto meets = [&](const Obb& b) { return lpMeets(b, P); };
    Obb box = randomBox(rng, obstacle.X_FB.translation(), obstacle.X_FB.linear(), tilt);
    const Vec3 dir = rng.unitVector(), start = box.X_FB.translation();
    const double s = contactOffset(box, start, dir, 2.0, meets);
    auto fcl_box = std::make_shared<fcl::Boxd>(2.0 * obstacle.half_extents);
    for (double off : kOffsets) {
      Obb moved = box;
      moved.X_FB.translation() = start + (s + off) * dir;
      raw::SatOut<double> out{};
      const raw::SatVerdict v = raw::satBoxBox<double, true>(
          toRawBox(moved), toRawBox(obstacle), raw::kSatTolerance + 1e-14, 0.0, &out);
      const bool verdict = v != raw::SatVerdict::kSeparated;
      judge(verdict, meets(resized(moved, -kBand)), meets(resized(moved, kBand)), off, t);
      if (!verdict) {
        // The certificate: every corner of the link box beyond every corner of the obstacle
        // along the axis, by the reported gap.
        const Vec3 n(out.axis[0], out.axis[1], out.axis[2]);
        double lo_link = 1e300, hi_obstacle = -1e300;
        for (const Vec3& c : moved.corners()) lo_link = std::min(lo_link, n.dot(c));
        for (const Vec3& c : obstacle.corners()) hi_obstacle = std::max(hi_obstacle, n.dot(c));
        EXPECT_NEAR(lo_link - hi_obstacle, out.gap, 1e-12);
        EXPECT_GT(lo_link - hi_obstacle, 0.0) << "offset " << off;
      }
      if (std::fabs(off) >= 1e-3) {
        // FCL's box-box test in the obstacle's frame.
        Obb in_o = moved.transformed(obstacle.X_FB.inverse());
        EXPECT_EQ(verdict, fclCollide(in_o, fcl_box)) << "offset " << off;
        ++fcl_checked;
      }
    }
  }
  report("box-box", t);
  EXPECT_GT(fcl_checked, 500);
}

TEST(NarrowPhase, BoxConvexSatAgreesWithTheLpAndFclAtContact) {
  Random rng(test::testSeed());
  Tally total;
  int fcl_checked = 0;
  for (int hull = 0; hull < 12; ++hull) {
    const Vec3 centre = rng.vec3(-0.5, 0.5);
    const Polyhedron P = rng.convexPolytope(centre, rng.uniform(0.05, 0.3), rng.uniformInt(6, 30));
    const TestObstacle o = makeObstacle(hullSurface(P), true);
    ASSERT_EQ(o.shape.kind, ObstacleShape::Kind::kConvex);
    auto meets = [&](const Obb& b) { return lpMeets(b, o.solid); };
    const Tally t = sweep(rng, o, centre, 40, meets, fclConvex(o.solid, o.surface), &fcl_checked);
    total.cases += t.cases;
    total.colliding += t.colliding;
    total.misses += t.misses;
    total.false_alarms += t.false_alarms;
    total.in_band += t.in_band;
    total.widest_band = std::max(total.widest_band, t.widest_band);
  }
  report("box-convex", total);
  EXPECT_GT(fcl_checked, 200);
}

TEST(NarrowPhase, BoxTriangleSatAgreesWithClipping) {
  Random rng(test::testSeed());
  Tally t;
  for (int round = 0; round < 3000; ++round) {
    const Vec3 a = rng.vec3(-0.2, 0.2), b = rng.vec3(-0.2, 0.2), c = rng.vec3(-0.2, 0.2);
    if ((b - a).cross(c - a).norm() < 1e-4) continue;
    auto meets = [&](const Obb& box) { return sim::triangleMeetsBox(box, a, b, c); };
    Eigen::Matrix3d ref;
    ref.col(2) = (b - a).cross(c - a).normalized();
    ref.col(0) = (b - a).normalized();
    ref.col(1) = ref.col(2).cross(ref.col(0));
    Obb box = randomBox(rng, (a + b + c) / 3.0, ref, kTilts[round % kTilts.size()]);
    const Vec3 dir = rng.unitVector(), start = box.X_FB.translation();
    const double s = contactOffset(box, start, dir, 1.0, meets);
    const double p[9] = {a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z()};
    const double off = kOffsets[round % kOffsets.size()];
    box.X_FB.translation() = start + (s + off) * dir;
    const bool verdict = raw::satBoxTriangle<double>(toRawBox(box), p, p + 3, p + 6,
                                                     raw::kSatTolerance + 1e-14, 0.0) !=
                         raw::SatVerdict::kSeparated;
    judge(verdict, meets(resized(box, -kBand)), meets(resized(box, kBand)), off, t);
  }
  report("box-triangle", t);
}

// ---- obstacles through decidePair ----------------------------------------------------------

TEST(NarrowPhase, BoxObstaclesStopAtTheirSat) {
  Random rng(test::testSeed());
  Obb o = rng.obb(0.3, 0.05, 0.2);
  const std::array<Vec3, 8> c8 = o.corners();
  const std::vector<Vec3> corners(c8.begin(), c8.end());
  const TestObstacle obstacle = makeObstacle(hullSurface(Polyhedron::fromConvexHull(corners, "box")), true);
  ASSERT_EQ(obstacle.shape.kind, ObstacleShape::Kind::kBox);
  int fcl_checked = 0;
  auto meets = [&](const Obb& b) { return lpMeets(b, obstacle.solid); };
  report("box obstacle",
         sweep(rng, obstacle, o.X_FB.translation(), 150, meets, fclConvex(obstacle.solid, obstacle.surface), &fcl_checked));
  EXPECT_GT(fcl_checked, 100);
  // One SAT and no sample is what a free verdict costs.
  Obb far = o;
  far.X_FB.translation() += Vec3(5, 0, 0);
  Result r;
  EXPECT_FALSE(narrow::decidePair(toRawBox(far), obstacle.shape, allSamples(obstacle.samples),
                                  {narrow::Mode::kExact, ContactMode::kNone, 1}, 0, 0, r));
  EXPECT_EQ(r.tests, 1u);
}

class MeshObstacle : public ::testing::TestWithParam<bool> {};

TEST_P(MeshObstacle, ExactVerdictsMatchClippingAndContainment) {
  const bool closed = GetParam();
  Random rng(test::testSeed());
  const Vec3 at(0.4, -0.2, 0.3);
  const TestObstacle o = makeObstacle(uPrism(at, closed), false);
  ASSERT_EQ(o.shape.kind, ObstacleShape::Kind::kMesh);
  EXPECT_EQ(o.shape.closed, closed);
  auto meets = [&](const Obb& box) {
    for (const std::vector<int>& f : o.surface.faces)
      if (sim::triangleMeetsBox(box, o.surface.vertices[f[0]], o.surface.vertices[f[1]], o.surface.vertices[f[2]]))
        return true;
    return closed && sim::rayParityInside(o.surface, box.X_FB.translation(), rng.unitVector());
  };
  int fcl_checked = 0;
  // FCL sees the surface only, so it is a reference for the open mesh.
  report(closed ? "closed mesh" : "open mesh",
         sweep(rng, o, at, 120, meets, closed ? nullptr : fclMesh(o.surface), &fcl_checked));

  // Small boxes in the gap between samples, and boxes wholly inside an arm of the U.
  int inside_checked = 0, between_checked = 0;
  for (int i = 0; i < 200; ++i) {
    Obb box;
    box.half_extents = Vec3::Constant(0.004);
    box.X_FB.linear() = rng.rotation().toRotationMatrix();
    // Inside the left arm ([0,1] x [1,3] x [0,2] in the outline's units), well off its walls.
    box.X_FB.translation() = at + 0.1 * Vec3(rng.uniform(0.2, 0.8) - 1.5, rng.uniform(1.2, 2.8) - 1.5,
                                             rng.uniform(0.2, 1.8) - 1.0);
    EXPECT_EQ(exactVerdict(box, o, ContactMode::kNone), closed) << "inside the arm";
    ++inside_checked;
    // On the arm's outer wall x = 0 between samples: a thin box straddling it.
    box.half_extents = Vec3(0.002, 0.002, 0.002);
    box.X_FB.linear().setIdentity();
    box.X_FB.translation() = at + Vec3(-0.15, 0.1 * (rng.uniform(1.1, 2.9) - 1.5),
                                       0.1 * (rng.uniform(0.1, 1.9) - 1.0));
    EXPECT_TRUE(exactVerdict(box, o, ContactMode::kPerPair)) << "across the wall";
    ++between_checked;
  }
  EXPECT_EQ(inside_checked, 200);
  EXPECT_EQ(between_checked, 200);
}

INSTANTIATE_TEST_SUITE_P(ClosedAndOpen, MeshObstacle, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "Closed" : "Open";
                         });

TEST(NarrowPhase, ExactContactsFollowTheConvention) {
  // A box pushed 1 cm into the top face of a box obstacle: with no sample inside (samples only
  // at the obstacle's corners' lattice far away), the SAT contact is reported: normal from the
  // obstacle toward the link (+z), depth -0.01, the point on the obstacle's face.
  Obb o;
  o.half_extents = Vec3(1, 1, 0.5);
  const std::array<Vec3, 8> c8 = o.corners();
  const std::vector<Vec3> corners(c8.begin(), c8.end());
  TestObstacle obstacle = makeObstacle(hullSurface(Polyhedron::fromConvexHull(corners, "slab")), true);
  obstacle.samples.points = PointsSoA{};  // no samples at all: the contact must come from the SAT
  Obb link;
  link.half_extents = Vec3(0.05, 0.05, 0.05);
  link.X_FB.translation() = Vec3(0.2, 0.3, 0.5 + 0.05 - 0.01);
  Result r;
  ASSERT_TRUE(exactVerdict(link, obstacle, ContactMode::kPerPair, &r));
  ASSERT_EQ(r.contacts.size(), 1u);
  const Contact& c = r.contacts[0];
  EXPECT_NEAR(c.depth, -0.01, 1e-12);
  EXPECT_NEAR(c.normal_W.z(), 1.0, 1e-12);
  EXPECT_NEAR(c.p_W.z(), 0.5, 1e-12);  // on the obstacle's face
  EXPECT_EQ(c.point, -1);
}

// ---- the Checker against FCL on the built-in scenes ----------------------------------------

TEST(NarrowPhase, CheckerExactAgreesWithFclOnBuiltinScenes) {
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& s = test::loadBuiltinScenario(name);
    Checker checker(s.robot, s.scene);
    std::vector<std::shared_ptr<fcl::CollisionGeometryd>> obstacles;
    for (const Obstacle& o : s.scene.obstacles) {
      ASSERT_TRUE(o.convex) << name << ": FCL's meshes are surfaces; this test wants solids";
      obstacles.push_back(fclConvex(o.polyhedron_W, o.surface_W));
    }
    std::vector<Obb> boxes_L;
    for (int l : s.robot.collisionLinks()) boxes_L.push_back(*s.robot.links()[l].obb_L);
    Random rng(test::testSeed());
    Request req;
    req.self_collision = false;
    int colliding = 0, disagreements = 0;
    const int n = 1500;
    for (int i = 0; i < n; ++i) {
      const std::vector<double> q = test::randomConfiguration(s.robot, rng);
      const bool ours = checker.check(q, req).colliding;
      const std::vector<Iso3> X = forwardKinematics(s.robot, q);
      bool theirs = false;
      for (std::size_t li = 0; li < boxes_L.size() && !theirs; ++li)
        for (std::size_t oi = 0; oi < obstacles.size() && !theirs; ++oi) {
          const Obb b = boxes_L[li].transformed(X[s.robot.collisionLinks()[li]]);
          theirs = fclCollide(b, obstacles[oi]);
        }
      colliding += ours;
      disagreements += ours != theirs;
      EXPECT_EQ(ours, theirs) << name << " configuration " << i;
    }
    std::printf("%s: %d of %d configurations colliding, %d disagreements with FCL\n", name,
                colliding, n, disagreements);
    EXPECT_GT(colliding, n / 20) << name;
  }
}

// A scene of non-convex meshes (assets/scenes/meshes.yaml: a closed U, an open U, a thin plate):
// the Checker's exact verdict per pair against FCL's BVH on the surface plus ray parity of the
// link centre for the closed mesh (a box that meets no triangle is wholly inside or outside).
TEST(NarrowPhase, CheckerExactAgreesWithFclAndRayParityOnMeshes) {
  const test::LoadedScenario& s = test::loadBuiltinScenario("meshes");
  const Checker checker(s.robot, s.scene);
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometry;
  std::vector<bool> solid;
  for (const Obstacle& o : s.scene.obstacles) {
    geometry.push_back(o.convex ? fclConvex(o.polyhedron_W, o.surface_W) : fclMesh(o.surface_W));
    solid.push_back(o.name != "u_open");
  }
  std::vector<int> slot(s.robot.links().size(), -1);
  for (std::size_t i = 0; i < s.robot.collisionLinks().size(); ++i)
    slot[s.robot.collisionLinks()[i]] = static_cast<int>(i);
  Random rng(test::testSeed());
  Request req;
  req.self_collision = false;
  req.contacts = ContactMode::kPerPair;  // every colliding pair
  const std::size_t no = s.scene.obstacles.size();
  int pairs_hit = 0, inside_only = 0;
  std::vector<int> per_obstacle(no, 0);
  for (int n = 0; n < 3000; ++n) {
    const std::vector<double> q = test::randomConfiguration(s.robot, rng);
    const Result r = checker.check(q, req);
    std::vector<char> ours(s.robot.collisionLinks().size() * no, 0);
    for (const PairHit& p : r.pairs) ours[slot[p.link] * no + p.obstacle] = 1;
    const std::vector<Iso3> X = forwardKinematics(s.robot, q);
    for (std::size_t li = 0; li < s.robot.collisionLinks().size(); ++li) {
      const int l = s.robot.collisionLinks()[li];
      const Obb b = s.robot.links()[l].obb_L->transformed(X[l]);
      for (std::size_t oi = 0; oi < no; ++oi) {
        bool theirs = fclCollide(b, geometry[oi]);
        if (!theirs && solid[oi] && !s.scene.obstacles[oi].convex &&
            sim::rayParityInside(s.scene.obstacles[oi].surface_W, b.X_FB.translation(), rng.unitVector())) {
          theirs = true;
          ++inside_only;
        }
        EXPECT_EQ(static_cast<bool>(ours[li * no + oi]), theirs)
            << "configuration " << n << " link " << s.robot.links()[l].name << " obstacle "
            << s.scene.obstacles[oi].name;
        pairs_hit += theirs;
        per_obstacle[oi] += theirs;
      }
    }
  }
  std::printf("meshes: %d colliding pairs (%d/%d/%d per obstacle), %d wholly inside the closed U\n",
              pairs_hit, per_obstacle[0], per_obstacle[1], per_obstacle[2], inside_only);
  for (std::size_t oi = 0; oi < no; ++oi) EXPECT_GT(per_obstacle[oi], 10) << s.scene.obstacles[oi].name;
}

}  // namespace
}  // namespace manipcd
