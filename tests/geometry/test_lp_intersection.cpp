#include "manipcd/geometry/lp_intersection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "manipcd/core/error.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

using test::Random;
using test::testSeed;

// Certificates are checked to this tolerance (metres for the witness, unitless for M^T w).
constexpr double kCertTol = 1e-9;
// Method 1 and the SAT may disagree only when |t*| is below this (the documented band).
constexpr double kBand = 1e-9;
// ... except where the SAT says overlapping and method 1 certifies separation (see below).
constexpr double kSatConservativeBand = 1e-6;

struct Stacked {
  MatX3 M;
  VecX h;
};

Stacked stack(const Polyhedron& P, const Polyhedron& Q) {
  Stacked s;
  s.M.resize(P.numPlanes() + Q.numPlanes(), 3);
  s.M << P.A, Q.A;
  s.h.resize(s.M.rows());
  s.h << P.b, Q.b;
  return s;
}

// Checks the returned certificate independently and, for a Farkas vector, that the plane it defines
// (n = A^T w_P = -C^T w_Q) separates the two vertex sets.
void expectCertified(const Polyhedron& P, const Polyhedron& Q, const IntersectionResult& r) {
  const Stacked s = stack(P, Q);
  EXPECT_LE(r.residual, kCertTol);
  if (r.intersecting) {
    // Above the touch tolerance only where separation could not be certified (the band).
    EXPECT_LE(r.depth, kBand);
    EXPECT_TRUE(verifyWitness(s.M, s.h, r.witness, kCertTol));
    EXPECT_LE(P.maxSlack(r.witness), std::max(r.depth, 0.0) + 1e-12);
    EXPECT_LE(Q.maxSlack(r.witness), std::max(r.depth, 0.0) + 1e-12);
    return;
  }
  EXPECT_GT(r.depth, 0.0);
  ASSERT_EQ(r.farkas.size(), s.M.rows());
  EXPECT_TRUE(verifyFarkas(s.M, s.h, r.farkas, kCertTol));
  EXPECT_NEAR(s.h.dot(r.farkas), -r.depth, 1e-9);
  const VecX w_P = r.farkas.head(P.numPlanes());
  const VecX w_Q = r.farkas.tail(Q.numPlanes());
  const Vec3 n = P.A.transpose() * w_P;
  const double upper_P = P.b.dot(w_P);
  const double lower_Q = -Q.b.dot(w_Q);
  EXPECT_LT(upper_P, lower_Q);
  for (const Vec3& v : P.vertices) EXPECT_LE(n.dot(v), upper_P + kCertTol);
  for (const Vec3& v : Q.vertices) EXPECT_GE(n.dot(v), lower_Q - kCertTol);
}

TEST(LpIntersection, IdenticalBoxesGiveInscribedRadius) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    const Obb box = rng.obb(5.0, 0.01, 1.0);
    const Polyhedron P = Polyhedron::fromObb(box);
    const IntersectionResult r = intersectPolyhedra(P, P);
    EXPECT_TRUE(r.intersecting);
    EXPECT_NEAR(r.depth, -box.half_extents.minCoeff(), 1e-12);
    expectCertified(P, P, r);
  }
}

TEST(LpIntersection, SeparatedAlignedBoxesHaveHalfGapDepth) {
  Random rng(testSeed());
  for (int trial = 0; trial < 100; ++trial) {
    const Obb a = rng.obb(2.0, 0.05, 0.5);
    Obb b = a;
    b.half_extents = rng.vec3(0.05, 0.5);
    const int k = rng.uniformInt(0, 2);
    const double gap = rng.uniform(1e-8, 0.1);
    b.X_FB.translation() += a.X_FB.linear().col(k) * (a.half_extents(k) + b.half_extents(k) + gap);
    const Polyhedron P = Polyhedron::fromObb(a);
    const Polyhedron Q = Polyhedron::fromObb(b);
    const IntersectionResult r = intersectPolyhedra(P, Q);
    EXPECT_FALSE(r.intersecting);
    // Both boxes must grow by gap/2 on every face to touch.
    EXPECT_NEAR(r.depth, 0.5 * gap, 1e-12);
    expectCertified(P, Q, r);
    // Exactly touching faces count as intersecting.
    b.X_FB.translation() -= a.X_FB.linear().col(k) * gap;
    const IntersectionResult touch = intersectPolyhedra(P, Polyhedron::fromObb(b), 1e-12);
    EXPECT_TRUE(touch.intersecting) << touch.depth;
    EXPECT_LT(std::abs(touch.depth), 1e-12);
  }
}

TEST(LpIntersection, SimplexInradiusViaStackedSystem) {
  MatX3 M(4, 3);
  M << -1, 0, 0, 0, -1, 0, 0, 0, -1, Vec3(1, 1, 1).normalized().transpose();
  VecX h(4);
  h << 0, 0, 0, 1.0 / std::sqrt(3.0);
  const IntersectionResult r = solveStackedSystem(M, h);
  EXPECT_TRUE(r.intersecting);
  const double inradius = 1.0 / (3.0 + std::sqrt(3.0));
  EXPECT_NEAR(r.depth, -inradius, 1e-14);
  EXPECT_LT((r.witness - Vec3::Constant(inradius)).norm(), 1e-12);
}

// Places b at a's centre + s u, with s at the SAT's touching threshold (found by bisection) plus an
// offset spread over many scales.
Obb nearTouching(Random& rng, const Obb& a, Obb b) {
  const Vec3 u = rng.unitVector();
  double lo = 0.0, hi = 4.0;
  auto at = [&](double s) {
    Obb c = b;
    c.X_FB.translation() = a.X_FB.translation() + s * u;
    return c;
  };
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (obbsOverlapSat(a, at(mid)) ? lo : hi) = mid;
  }
  const double offset = rng.uniformInt(0, 3) == 0 ? 0.0
                                                  : (rng.uniformInt(0, 1) ? 1.0 : -1.0) *
                                                        std::pow(10.0, rng.uniform(-15.0, -3.0));
  return at(lo + offset);
}

TEST(LpIntersection, RandomObbPairsAgreeWithSat) {
  Random rng(testSeed());
  constexpr int kPairs = 12000;
  int intersecting = 0, separated = 0, disagreements = 0, in_band = 0;
  double worst_disagreement = 0.0, worst_residual = 0.0;
  for (int trial = 0; trial < kPairs; ++trial) {
    SCOPED_TRACE(trial);
    const Obb a = rng.obb(1.0, 0.02, 0.5);
    Obb b = rng.obb(1.0, 0.02, 0.5);
    switch (trial % 4) {
      case 0:
        break;
      case 1:
        b = nearTouching(rng, a, b);
        break;
      case 2: {
        // Parallel faces and edges: the most degenerate LPs.
        b.X_FB.linear() = a.X_FB.linear();
        if (rng.uniformInt(0, 1)) {
          b.X_FB.linear() =
              a.X_FB.linear() * Eigen::AngleAxisd(M_PI / 2, Vec3::Unit(rng.uniformInt(0, 2)));
        }
        b = nearTouching(rng, a, b);
        break;
      }
      default:
        // Nearly parallel: a tiny rotation away from a's axes.
        b.X_FB.linear() =
            a.X_FB.linear() *
            Eigen::AngleAxisd(std::pow(10.0, rng.uniform(-12.0, -3.0)), rng.unitVector())
                .toRotationMatrix();
        b = nearTouching(rng, a, b);
    }
    const Polyhedron P = Polyhedron::fromObb(a);
    const Polyhedron Q = Polyhedron::fromObb(b);
    const IntersectionResult r = intersectPolyhedra(P, Q);
    expectCertified(P, Q, r);
    worst_residual = std::max(worst_residual, r.residual);
    (r.intersecting ? intersecting : separated)++;
    in_band += std::abs(r.depth) < kBand;
    if (r.intersecting != obbsOverlapSat(a, b)) {
      ++disagreements;
      worst_disagreement = std::max(worst_disagreement, std::abs(r.depth));
      // SAT overlapping where method 1 proves separation (its Farkas certificate was checked
      // above) is the SAT's conservative side: kParallelEps (1e-12) added to |R_ij| grows the
      // radii on an edge-edge axis by ~1e-12 (ea + eb) / |a_i x b_j|, nanometres and more for
      // edges within 1e-3 rad of parallel (case 3). That side gets kSatConservativeBand; the
      // other (SAT separated, method 1 intersecting) must stay inside kBand.
      const double band = r.intersecting ? kBand : kSatConservativeBand;
      EXPECT_LT(std::abs(r.depth), band) << "method 1 and SAT disagree outside the band (method 1: "
                                          << (r.intersecting ? "intersecting" : "separated") << ", case "
                                          << trial % 4 << ")";
    }
    if (::testing::Test::HasFailure()) break;
  }
  std::cout << "[ band     ] " << kPairs << " OBB pairs: " << intersecting << " intersecting, "
            << separated << " separated, " << in_band << " with |t*| < " << kBand << ", "
            << disagreements << " SAT disagreements (max |t*| " << worst_disagreement
            << "), max residual " << worst_residual << "\n";
  EXPECT_GT(intersecting, kPairs / 5);
  EXPECT_GT(separated, kPairs / 5);
}

TEST(LpIntersection, RandomPolytopesAreCertified) {
  Random rng(testSeed());
  int intersecting = 0, separated = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    SCOPED_TRACE(trial);
    const Polyhedron P =
        rng.convexPolytope(rng.vec3(-0.5, 0.5), rng.uniform(0.05, 0.5), rng.uniformInt(4, 30));
    const Polyhedron Q =
        rng.convexPolytope(rng.vec3(-0.5, 0.5), rng.uniform(0.05, 0.5), rng.uniformInt(4, 30));
    const IntersectionResult r = intersectPolyhedra(P, Q);
    expectCertified(P, Q, r);
    (r.intersecting ? intersecting : separated)++;
    // Sampled points of one solid found deep inside the other prove intersection.
    for (const Vec3& v : P.vertices) {
      if (Q.maxSlack(v) < -kCertTol) {
        EXPECT_TRUE(r.intersecting);
      }
    }
    for (int i = 0; i < 50; ++i) {
      const Vec3& v1 = P.vertices[rng.uniformInt(0, static_cast<int>(P.vertices.size()) - 1)];
      const Vec3& v2 = P.vertices[rng.uniformInt(0, static_cast<int>(P.vertices.size()) - 1)];
      const Vec3 p = v1 + rng.uniform(0.0, 1.0) * (v2 - v1);
      if (Q.maxSlack(p) < -kCertTol) {
        EXPECT_TRUE(r.intersecting);
      }
    }
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(intersecting, 100);
  EXPECT_GT(separated, 100);
}

TEST(LpIntersection, PolytopesAcrossContact) {
  Random rng(testSeed());
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE(trial);
    const Polyhedron P = rng.convexPolytope(Vec3::Zero(), rng.uniform(0.1, 0.5), 30);
    const Polyhedron Q0 = rng.convexPolytope(Vec3::Zero(), rng.uniform(0.1, 0.5), 30);
    const Vec3 u = rng.unitVector();
    auto shifted = [&](double s) {
      Iso3 X = Iso3::Identity();
      X.translation() = s * u;
      return Q0.transformed(X);
    };
    // {s : P meets Q0 + s u} is an interval containing 0, so bisection finds its end.
    double lo = 0.0, hi = 2.0;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (intersectPolyhedra(P, shifted(mid)).intersecting ? lo : hi) = mid;
    }
    for (const double delta : {1e-7, 1e-5, 1e-3}) {
      const Polyhedron Q_in = shifted(lo - delta);
      const Polyhedron Q_out = shifted(hi + delta);
      const IntersectionResult in = intersectPolyhedra(P, Q_in);
      const IntersectionResult out = intersectPolyhedra(P, Q_out);
      EXPECT_TRUE(in.intersecting);
      EXPECT_FALSE(out.intersecting);
      expectCertified(P, Q_in, in);
      expectCertified(P, Q_out, out);
    }
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(LpIntersection, ManyPlanesFarFromOrigin) {
  Random rng(testSeed());
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 far = rng.vec3(-100.0, 100.0);
    const Polyhedron P = rng.convexPolytope(far, 0.3, 60);
    const Polyhedron Q = rng.convexPolytope(far + rng.vec3(-0.6, 0.6), 0.3, 60);
    const IntersectionResult r = intersectPolyhedra(P, Q);
    expectCertified(P, Q, r);
  }
}

TEST(LpIntersection, UnboundedInputIsAnError) {
  Polyhedron cone;
  cone.A.resize(4, 3);
  cone.A << 1, 0, 0, 0, 1, 0, 0, 0, 1, Vec3(1, 1, 1).normalized().transpose();
  cone.b = VecX::Ones(4);
  try {
    intersectPolyhedra(cone, cone);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("intersectPolyhedra"), std::string::npos) << e.what();
  }
  Polyhedron three;
  three.A = cone.A.topRows(3);
  three.b = cone.b.head(3);
  EXPECT_THROW(solveStackedSystem(three.A, three.b), Error);
}

TEST(LpIntersection, VerifiersRejectBadCertificates) {
  const Polyhedron P = Polyhedron::fromObb(Obb{Iso3::Identity(), Vec3(1, 1, 1)});
  Obb far{Iso3::Identity(), Vec3(1, 1, 1)};
  far.X_FB.translation() = Vec3(3, 0, 0);
  const Polyhedron Q = Polyhedron::fromObb(far);
  const Stacked s = stack(P, Q);
  const IntersectionResult r = intersectPolyhedra(P, Q);
  ASSERT_FALSE(r.intersecting);
  EXPECT_NEAR(r.depth, 0.5, 1e-12);
  ASSERT_TRUE(verifyFarkas(s.M, s.h, r.farkas, 1e-12));
  VecX w = r.farkas;
  w(0) += 0.1;
  EXPECT_FALSE(verifyFarkas(s.M, s.h, w, 1e-9));
  EXPECT_FALSE(verifyFarkas(s.M, s.h, -r.farkas, 1e-9));
  EXPECT_FALSE(verifyFarkas(s.M, s.h, VecX::Zero(s.h.size()), 1e-9));
  EXPECT_FALSE(verifyWitness(s.M, s.h, Vec3(1.5, 0, 0), 1e-9));
  EXPECT_TRUE(verifyWitness(s.M, stack(P, P).h, Vec3(0.5, 0, 0), 0.0));
}

}  // namespace
}  // namespace manipcd
