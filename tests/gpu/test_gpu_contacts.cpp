// The GPU's contact and certified paths: the device filters samples conservatively, the CPU's own
// code decides. So, unlike the float verdict kernel, these must equal the CPU checker exactly
// (pairs, every contact field), and the tests compare with ==, no band. These paths serve method
// kPoints (certified or not); every request names it, since kExact is Request's default.
// The device's classification (contact_classify.h) and the host side of the contact path
// (contact_select.h) also run here on the CPU: against the double predicate, and, with the
// device emulated, against Checker itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>

#include "contact_classify.h"
#include "contact_select.h"
#include "gpu_skip.h"
#include "collision/candidate_check.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/gpu/point_set_query.h"
#include "util/random_geometry.h"
#include "util/results.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using test::describe;
using test::expectSameResult;

std::vector<Request> contactRequests() {
  std::vector<Request> out;
  for (bool certified : {false, true})
    for (ContactMode mode : {ContactMode::kNone, ContactMode::kPerPair, ContactMode::kAll})
      for (double margin : {0.0, 0.02}) {
        Request r;
        r.method = Method::kPoints;
        r.certified = certified;
        r.contacts = mode;
        r.margin = margin;
        out.push_back(r);
      }
  return out;
}

std::string requestText(const Request& r) {
  const char* modes[] = {"none", "per-pair", "all"};
  return std::string(r.method == Method::kExact ? "exact" : r.certified ? "certified" : "plain") + " contacts=" + modes[static_cast<int>(r.contacts)] +
         " margin=" + std::to_string(r.margin);
}

/// Configurations that graze obstacles: a random configuration pulled toward a colliding one
/// until the verdict changes, so that many samples sit near link faces.
std::vector<double> nearContact(const RobotModel& robot, const Checker& cpu, test::Random& rng) {
  std::vector<double> a = test::randomConfiguration(robot, rng), b = test::randomConfiguration(robot, rng);
  if (cpu.check(a).colliding == cpu.check(b).colliding) return a;
  if (cpu.check(a).colliding) std::swap(a, b);
  for (int it = 0; it < 30; ++it) {
    std::vector<double> m(a.size());
    for (std::size_t j = 0; j < a.size(); ++j) m[j] = 0.5 * (a[j] + b[j]);
    (cpu.check(m).colliding ? b : a) = m;
  }
  return rng.uniform(0.0, 1.0) < 0.5 ? a : b;
}

// ---------------------------------------------------------------------------------------------
// On the CPU: the completion from candidates is the checker itself.

TEST(CandidateCompletion, AnySupersetGivesTheCheckersResult) {
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const Checker cpu(w.robot, w.scene);
    test::Random rng(test::testSeed());
    const std::size_t O = w.scene.obstacles.size();
    for (int n = 0; n < 40; ++n) {
      const std::vector<double> q = n % 2 ? nearContact(w.robot, cpu, rng) : test::randomConfiguration(w.robot, rng);
      for (const Request& req : contactRequests()) {
        // Candidates: the samples meeting the predicate (from a brute-force scan) plus random
        // others, sorted.
        std::vector<raw::BoxW<double>> boxes;
        detail::CandidateAccess::rawBoxes(cpu, q, boxes);
        std::vector<std::vector<std::int64_t>> lists(boxes.size() * O);
        for (std::size_t li = 0; li < boxes.size(); ++li) {
          raw::BoxW<double> b = boxes[li];
          for (double& h : b.h) h += req.margin;
          for (std::size_t o = 0; o < O; ++o) {
            const PointsSoA& p = w.scene.obstacles[o].samples.points;
            const double reach = detail::CandidateAccess::reach(cpu, static_cast<int>(o), req.certified);
            for (std::size_t i = 0; i < p.size(); ++i) {
              double u[3], d2 = 0.0;
              raw::toBoxFrame(b, p.x[i], p.y[i], p.z[i], u);
              for (int k = 0; k < 3; ++k) d2 += std::pow(std::max(0.0, std::fabs(u[k]) - b.h[k]), 2);
              if (d2 <= reach * reach || rng.uniform(0.0, 1.0) < 0.01)
                lists[li * O + o].push_back(static_cast<std::int64_t>(i));
            }
          }
        }
        const Result got = detail::CandidateAccess::completePoints(
            cpu, q, req, [&](std::size_t slot, int o) -> std::span<const std::int64_t> {
              return lists[slot * O + static_cast<std::size_t>(o)];
            });
        expectSameResult(got, cpu.check(q, req), std::string(name) + " " + requestText(req));
        if (HasFatalFailure()) return;
      }
    }
  }
}

TEST(CandidateCompletion, MissingCandidatesChangeTheAnswer) {
  // The completion really tests only what it is given: with no candidates a colliding
  // configuration (found by search) reads free, so the equality above is not vacuous.
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker cpu(w.robot, w.scene);
  test::Random rng(test::testSeed());
  Request req;
  req.method = Method::kPoints;
  req.self_collision = false;
  for (int n = 0; n < 1000; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    const Result full = cpu.check(q, req);
    if (!full.colliding) continue;
    const Result none = detail::CandidateAccess::completePoints(
        cpu, q, req, [](std::size_t, int) { return std::span<const std::int64_t>{}; });
    EXPECT_FALSE(none.colliding);
    return;
  }
  FAIL() << "no colliding configuration in 1000 random ones";
}

// ---------------------------------------------------------------------------------------------
// PointSetQuery: a superset of the exact answer, and not much more.

TEST(PointSetQuery, CandidatesContainEveryPointWithinReach) {
  gpu::PointSetQuery query;
  std::cout << "[ sets     ] " << (query.usesGpu() ? "GPU: " : "CPU: ") << query.status() << "\n";
  test::Random rng(test::testSeed());
  std::vector<PointsSoA> sets;
  for (int s = 0; s < 5; ++s) {
    PointsSoA p;
    const int n = s == 0 ? 0 : rng.uniformInt(1, 40000);
    for (int i = 0; i < n; ++i) p.push_back(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.2, 1.5)));
    sets.push_back(p);
    EXPECT_EQ(query.addPointSet(p), s);
  }
  std::size_t exact_total = 0, extra_total = 0;
  for (int round = 0; round < 20; ++round) {
    std::vector<gpu::BoxQuery> queries;
    for (int k = 0; k < 40; ++k) {
      gpu::BoxQuery q;
      const Mat3 R = rng.rotation().toRotationMatrix();
      for (int a = 0; a < 3; ++a) {
        q.c[a] = rng.uniform(-1, 1);
        q.h[a] = rng.uniform(0.005, 0.3);
        for (int j = 0; j < 3; ++j) q.axis[a][j] = R(j, a);
      }
      q.reach = k % 3 == 0 ? rng.uniform(0.0, 0.03) : 0.0;
      q.set = rng.uniformInt(0, 4);
      queries.push_back(q);
    }
    std::vector<std::vector<std::int64_t>> got;
    query.candidates(queries, got);
    ASSERT_EQ(got.size(), queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) {
      const gpu::BoxQuery& q = queries[k];
      const PointsSoA& p = sets[q.set];
      ASSERT_TRUE(std::is_sorted(got[k].begin(), got[k].end()));
      std::vector<char> in(p.size(), 0);
      for (std::int64_t i : got[k]) {
        ASSERT_GE(i, 0);
        ASSERT_LT(i, static_cast<std::int64_t>(p.size()));
        in[static_cast<std::size_t>(i)] = 1;
      }
      for (std::size_t i = 0; i < p.size(); ++i) {
        raw::BoxW<double> b{};
        for (int a = 0; a < 3; ++a) {
          b.c[a] = q.c[a];
          b.h[a] = q.h[a];
          for (int j = 0; j < 3; ++j) b.axis[a][j] = q.axis[a][j];
        }
        double u[3], d2 = 0.0;
        raw::toBoxFrame(b, p.x[i], p.y[i], p.z[i], u);
        for (int a = 0; a < 3; ++a) d2 += std::pow(std::max(0.0, std::fabs(u[a]) - b.h[a]), 2);
        const double d = std::sqrt(d2);
        if (d <= q.reach) {
          ++exact_total;
          ASSERT_TRUE(in[i]) << "query " << k << " missed point " << i << " at distance " << d << " (reach "
                             << q.reach << ")";
        } else if (in[i] && query.usesGpu()) {
          ++extra_total;
          // Extras come only from the grown faces: within the pad (and the relative slack).
          double slack_max = 0.0;
          for (int a = 0; a < 3; ++a) slack_max = std::max(slack_max, 1e-4 * (q.h[a] + q.reach + gpu::PointSetQuery::kPad));
          EXPECT_LE(d, std::sqrt(3.0) * (q.reach + gpu::PointSetQuery::kPad + slack_max) + 1e-6)
              << "query " << k << " point " << i;
        }
      }
    }
  }
  std::cout << "[ sets     ] " << exact_total << " points within reach, " << extra_total << " extra candidates\n";
  EXPECT_GT(exact_total, 0u);
  std::vector<std::vector<std::int64_t>> out;
  gpu::BoxQuery bad;
  bad.set = 99;
  EXPECT_THROW(query.candidates(std::span<const gpu::BoxQuery>(&bad, 1), out), Error);
  bad.set = 1;
  bad.reach = -1;
  EXPECT_THROW(query.candidates(std::span<const gpu::BoxQuery>(&bad, 1), out), Error);
}

// ---------------------------------------------------------------------------------------------
// The classification on the CPU: the device's float decisions (contact_classify.h, the functions
// the kernels run, bit for bit) against the CPU's double predicate, and the whole contact path
// with the device emulated on the host (ContactQueries, the classification, ContactCandidates,
// the CPU's completion) against Checker::check.

namespace dev = ::manipcd::gpu::detail;

// The CPU's predicate as narrow_phase.cpp computes it: in the closed box, or within reach of it.
bool meetsInDouble(const raw::BoxW<double>& b, double reach, double px, double py, double pz) {
  if (reach == 0.0) return raw::pointInBox(b, px, py, pz);
  double u[3], d2 = 0.0;
  raw::toBoxFrame(b, px, py, pz, u);
  for (int k = 0; k < 3; ++k) {
    const double e = std::fabs(u[k]) - b.h[k];
    if (e > 0) d2 += e * e;
  }
  return d2 <= reach * reach;
}

raw::BoxW<double> rawOf(const gpu::BoxQuery& q) {
  raw::BoxW<double> b{};
  for (int k = 0; k < 3; ++k) {
    b.c[k] = q.c[k];
    b.h[k] = q.h[k];
    for (int j = 0; j < 3; ++j) b.axis[k][j] = q.axis[k][j];
  }
  return b;
}

/// The device's classification on the host: each set in its frame (frameOf, toFrame, as
/// PointSetQuery uploads it), each query's points through classifyPoint in point order, as the
/// write kernel orders its records.
class HostClassifier {
 public:
  explicit HostClassifier(const std::vector<const PointsSoA*>& sets) {
    for (const PointsSoA* p : sets) {
      frames_.push_back(dev::frameOf(p->x.data(), p->y.data(), p->z.data(), p->size()));
      std::vector<float> q[3];
      for (std::size_t i = 0; i < p->size(); ++i) {
        q[0].push_back(dev::toFrame(p->x[i], frames_.back().origin[0]));
        q[1].push_back(dev::toFrame(p->y[i], frames_.back().origin[1]));
        q[2].push_back(dev::toFrame(p->z[i], frames_.back().origin[2]));
      }
      for (int j = 0; j < 3; ++j) q_[j].push_back(std::move(q[j]));
    }
  }
  void classify(std::span<const gpu::BoxQuery> queries, gpu::PointClassification& out) {
    records_.clear();
    out.begin.assign(queries.size() + 1, 0);
    out.slack_tol.assign(queries.size(), 0.0);
    for (std::size_t i = 0; i < queries.size(); ++i) {
      const gpu::BoxQuery& q = queries[i];
      const std::size_t s = static_cast<std::size_t>(q.set);
      out.begin[i] = records_.size();
      const dev::ClassifyBox box = dev::packClassifyBox(q.c, q.axis, q.h, q.reach, frames_[s], &out.slack_tol[i]);
      for (std::size_t p = 0; p < q_[0][s].size(); ++p) {
        float slack = 0.0f;
        const int c = dev::classifyPoint(box, q_[0][s][p], q_[1][s][p], q_[2][s][p], &slack);
        if (c == dev::kOutside) continue;
        gpu::PointRecord r;
        r.bits = static_cast<std::uint32_t>(p) | (c == dev::kBand ? dev::kBandBit : 0u);
        r.slack = slack;
        records_.push_back(r);
      }
    }
    out.begin[queries.size()] = records_.size();
    out.all = records_;
  }

 private:
  std::vector<dev::SetFrame> frames_;
  std::vector<std::vector<float>> q_[3];
  std::vector<gpu::PointRecord> records_;
};

/// A random box (rotation, half extents h_lo..h_hi) centred `spread` or less from `centre`.
gpu::BoxQuery randomBox(test::Random& rng, const Vec3& centre, double spread, double h_lo, double h_hi) {
  gpu::BoxQuery q;
  const Mat3 R = rng.rotation().toRotationMatrix();
  const Vec3 c = centre + rng.vec3(-spread, spread);
  for (int a = 0; a < 3; ++a) {
    q.c[a] = c[a];
    q.h[a] = rng.uniform(h_lo, h_hi);
    for (int j = 0; j < 3; ++j) q.axis[a][j] = R(j, a);
  }
  return q;
}

/// A point near the surface of the predicate (the box, or the points within reach of it): a
/// box point on a face, an edge or a corner, moved outward along a direction of that feature's
/// normal cone by reach + δ on each of its axes, δ = +-10^U(-12, -4) m (so inside or outside;
/// the world coordinates then round it).
Vec3 nearSurface(test::Random& rng, const gpu::BoxQuery& q) {
  double u[3], m[3] = {0, 0, 0}, sign[3] = {1, 1, 1}, norm2 = 0.0;
  int order[3] = {0, 1, 2};
  std::shuffle(order, order + 3, rng.engine());
  const int fixed = rng.uniformInt(1, 3);  // 1: a face, 2: an edge, 3: a corner
  for (int k = 0; k < 3; ++k) u[k] = rng.uniform(-q.h[k], q.h[k]);
  for (int f = 0; f < fixed; ++f) {
    const int k = order[f];
    sign[k] = rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0;
    u[k] = sign[k] * q.h[k];
    m[k] = rng.uniform(0.05, 1.0);
    norm2 += m[k] * m[k];
  }
  for (int f = 0; f < fixed; ++f) {
    const int k = order[f];
    const double delta = std::pow(10.0, rng.uniform(-12.0, -4.0)) * (rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0);
    u[k] += sign[k] * (q.reach == 0.0 ? delta : (q.reach + delta) * m[k] / std::sqrt(norm2));
  }
  Vec3 p(q.c[0], q.c[1], q.c[2]);
  for (int k = 0; k < 3; ++k) p += u[k] * Vec3(q.axis[k][0], q.axis[k][1], q.axis[k][2]);
  return p;
}

TEST(ContactClassification, FloatClassesAgreeWithTheDoubleTestNearFaces) {
  // Many seeds, boxes from millimetres to half a metre, scenes from the origin to 1e5 m away,
  // sets from 5 cm to 5 m: every point that meets the CPU's predicate is sure or band, every
  // point that does not is outside or band, and the float slack is within slack_tol.
  const std::uint64_t seed0 = test::testSeed();
  std::size_t meets = 0, misses = 0, band = 0;
  double tightest_tol = INFINITY, widest_tol = 0.0, widest_band = 0.0;
  for (int s = 0; s < 300; ++s) {
    test::Random rng(seed0 + static_cast<std::uint64_t>(s));
    const double offsets[] = {0.0, 1.0, 30.0, 1e3, 1e5};
    const double extents[] = {0.05, 1.0, 5.0};
    const Vec3 origin = rng.unitVector() * offsets[s % 5];
    const double extent = extents[(s / 5) % 3];
    gpu::BoxQuery q = randomBox(rng, origin, 0.5 * extent, std::min(1e-3, 0.1 * extent), std::min(0.5, extent));
    q.reach = s % 3 == 0 ? rng.uniform(0.0, 0.05) : s % 3 == 1 ? 0.0 : 0.02;
    PointsSoA pts;
    for (int i = 0; i < 1500; ++i) pts.push_back(nearSurface(rng, q));
    for (int i = 0; i < 100; ++i) pts.push_back(origin + rng.vec3(-extent, extent));  // the set's spread
    const dev::SetFrame f = dev::frameOf(pts.x.data(), pts.y.data(), pts.z.data(), pts.size());
    double tol = 0.0;
    const dev::ClassifyBox box = dev::packClassifyBox(q.c, q.axis, q.h, q.reach, f, &tol);
    tightest_tol = std::min(tightest_tol, tol);
    widest_tol = std::max(widest_tol, tol);
    const raw::BoxW<double> b = rawOf(q);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      float slack = NAN;
      const int c = dev::classifyPoint(box, dev::toFrame(pts.x[i], f.origin[0]), dev::toFrame(pts.y[i], f.origin[1]),
                                       dev::toFrame(pts.z[i], f.origin[2]), &slack);
      const bool in = meetsInDouble(b, q.reach, pts.x[i], pts.y[i], pts.z[i]);
      (in ? meets : misses) += 1;
      band += c == dev::kBand;
      ASSERT_TRUE(in ? c != dev::kOutside : c != dev::kSure)
          << "seed " << seed0 << " + " << s << ", point " << i << ": double " << (in ? "meets" : "misses")
          << " the predicate, float says " << (c == dev::kSure ? "sure" : "outside") << " (reach " << q.reach
          << ", offset " << offsets[s % 5] << ")";
      if (c != dev::kOutside) {
        int face = 0;
        const double ds = raw::smallestSlack(b, pts.x[i], pts.y[i], pts.z[i], &face);
        ASSERT_LE(std::fabs(static_cast<double>(slack) - ds), tol)
            << "seed " << seed0 << " + " << s << ", point " << i << ": float slack " << slack << ", double " << ds;
        // The band is thin: without reach, a band point is within about the error bound of a face.
        if (c == dev::kBand && q.reach == 0.0) {
          widest_band = std::max(widest_band, std::fabs(ds));
          ASSERT_LE(std::fabs(ds), 2.0 * tol) << "seed " << seed0 << " + " << s << ", point " << i;
        }
      }
    }
  }
  std::cout << "[ classify ] " << meets << " points meeting the predicate, " << misses << " not; " << band
            << " band (points within 1e-12 .. 1e-4 m of a face); slack_tol " << tightest_tol << " .. " << widest_tol
            << " m; band points of reach-0 boxes at most " << widest_band << " m from a face\n";
  EXPECT_GT(meets, 100000u);
  EXPECT_GT(misses, 100000u);
  EXPECT_LT(band, meets + misses);
}

TEST(ContactClassification, NonFiniteBoxesAreNeverMisclassified) {
  // A NaN centre, half extent or axis entry, or an infinite one: the classes still follow the
  // double test's answer (NaN rows give band; a finite axis may still prove a point outside, as
  // it does in double), and no slack is trusted.
  test::Random rng(test::testSeed());
  dev::SetFrame f;
  f.extent = 1.0;
  for (int bad = 0; bad < 6; ++bad) {
    gpu::BoxQuery q = randomBox(rng, Vec3::Zero(), 0.2, 0.05, 0.3);
    const double v = bad % 2 ? NAN : INFINITY;
    if (bad / 2 == 0) q.c[1] = v;
    if (bad / 2 == 1) q.h[2] = v;
    if (bad / 2 == 2) q.axis[0][2] = v;
    double tol = 0;
    const dev::ClassifyBox b = dev::packClassifyBox(q.c, q.axis, q.h, q.reach, f, &tol);
    EXPECT_TRUE(std::isinf(tol)) << "case " << bad;
    for (int i = 0; i < 200; ++i) {
      const Vec3 p = rng.vec3(-0.6, 0.6);
      float slack = 0;
      const int c = dev::classifyPoint(b, dev::toFrame(p.x(), 0), dev::toFrame(p.y(), 0), dev::toFrame(p.z(), 0), &slack);
      const bool in = meetsInDouble(rawOf(q), q.reach, p.x(), p.y(), p.z());
      EXPECT_TRUE(in ? c != dev::kOutside : c != dev::kSure) << "case " << bad << " point " << i;
    }
  }
}

// A slab of n points in the arm's reach, as the bench's scale study builds it (manipcd bench
// --scale): a cluttered scan.
Scene withDenseCloud(const Scene& base, std::size_t n, double radius, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointsSoA pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) pts.push_back(Vec3(0.2 + 0.5 * u(rng), -0.4 + 0.8 * u(rng), 0.3 * u(rng) * u(rng)));
  Scene s = base;
  s.obstacles.clear();
  s.obstacles.push_back(makePointCloudObstacle("scan", std::move(pts), radius));
  return s;
}

/// Up to `count` random configurations whose links meet the scene's obstacles (self pairs
/// aside), from at most `tries` draws.
std::vector<std::vector<double>> meetingConfigurations(const RobotModel& robot, const Checker& cpu,
                                                       test::Random& rng, int count, int tries) {
  Request probe;
  probe.method = Method::kPoints;
  probe.self_collision = false;
  std::vector<std::vector<double>> out;
  for (int t = 0; t < tries && static_cast<int>(out.size()) < count; ++t) {
    std::vector<double> q = test::randomConfiguration(robot, rng);
    if (cpu.check(q, probe).colliding) out.push_back(std::move(q));
  }
  return out;
}

std::vector<double> obstacleBounds(const Scene& scene) {
  std::vector<double> aabb;
  for (const Obstacle& o : scene.obstacles) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    const PointsSoA& p = o.samples.points;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v[3] = {p.x[i], p.y[i], p.z[i]};
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
    }
    aabb.insert(aabb.end(), lo, lo + 3);
    aabb.insert(aabb.end(), hi, hi + 3);
  }
  return aabb;
}

/// GpuChecker's contact path (checkCandidates) with the device emulated on the host.
struct HostContactPath {
  const Checker& cpu;
  HostClassifier classifier;
  std::vector<double> aabb;
  gpu::detail::ContactQueries queries;
  gpu::PointClassification classes;
  gpu::detail::ContactCandidates picked;

  explicit HostContactPath(const Checker& c) : cpu(c), classifier(setsOf(c.scene())), aabb(obstacleBounds(c.scene())) {}
  static std::vector<const PointsSoA*> setsOf(const Scene& s) {
    std::vector<const PointsSoA*> out;
    for (const Obstacle& o : s.obstacles) out.push_back(&o.samples.points);
    return out;
  }
  Result check(std::span<const double> q, const Request& r) {
    std::vector<raw::BoxW<double>> boxes;
    detail::CandidateAccess::rawBoxes(cpu, q, boxes);
    queries.build(cpu, boxes, aabb, r, gpu::PointSetQuery::kPad);
    classifier.classify(queries.queries, classes);
    picked.select(classes, r.contacts);
    return detail::CandidateAccess::completePoints(cpu, q, r, [&](std::size_t slot, int o) -> std::span<const std::int64_t> {
      const int k = queries.query(slot, o);
      return k < 0 ? std::span<const std::int64_t>{} : picked(static_cast<std::size_t>(k));
    });
  }
};

TEST(ContactSelection, HostEmulatedPathEqualsTheCheckerOnScenes) {
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const Checker cpu(w.robot, w.scene);
    HostContactPath path(cpu);
    test::Random rng(test::testSeed());
    std::size_t records = 0, handed = 0, contacts = 0;
    int colliding = 0;
    for (int n = 0; n < 60; ++n) {
      const std::vector<double> q = n % 2 ? nearContact(w.robot, cpu, rng) : test::randomConfiguration(w.robot, rng);
      for (Request req : contactRequests()) {
        req.self_collision = n % 4 != 0;
        const Result want = cpu.check(q, req);
        expectSameResult(path.check(q, req), want, std::string(name) + " config " + std::to_string(n) + " " + requestText(req));
        if (HasFatalFailure()) return;
        records += path.classes.all.size();
        handed += path.picked.size();
        contacts += want.contacts.size();
        colliding += want.colliding;
      }
    }
    std::cout << "[ select   ] " << name << ": " << colliding << " colliding checks, " << contacts << " contacts; "
              << handed << " of " << records << " records handed to the CPU\n";
  }
}

TEST(ContactSelection, HostEmulatedPathEqualsTheCheckerOnDenseClouds) {
  // 1e5 points, bare and as balls: the workload of the contact path's speed goal. Colliding
  // configurations only, every mode (kNone too: balls take this path for verdicts).
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const std::uint64_t seed = test::testSeed();
  for (double radius : {0.0, 0.01}) {
    const Scene scene = withDenseCloud(w.scene, 100000, radius, seed);
    const Checker cpu(w.robot, scene);
    HostContactPath path(cpu);
    test::Random rng(seed + 1);
    const std::vector<std::vector<double>> qs = meetingConfigurations(w.robot, cpu, rng, 6, 400);
    ASSERT_EQ(qs.size(), 6u) << "too few colliding configurations";
    int found = 0;
    std::size_t per_pair_handed = 0, all_handed = 0, contacts = 0;
    for (const std::vector<double>& q : qs) {
      ++found;
      for (Request req : contactRequests()) {
        req.self_collision = found % 2 == 0;
        const Result a = path.check(q, req), b = cpu.check(q, req);
        expectSameResult(a, b, "cloud r=" + std::to_string(radius) + " config " + std::to_string(found) + " " + requestText(req));
        if (HasFatalFailure()) return;
        if (req.contacts == ContactMode::kPerPair) per_pair_handed += path.picked.size();
        if (req.contacts == ContactMode::kAll) {
          all_handed += path.picked.size();
          contacts += b.contacts.size();
        }
      }
    }
    std::cout << "[ select   ] cloud r=" << radius << ": per pair " << per_pair_handed << " candidates to the CPU, all "
              << all_handed << " (for " << contacts << " contacts)\n";
    EXPECT_LT(per_pair_handed, all_handed / 4) << "the deepest contact should need few double tests";
  }
}

// ---------------------------------------------------------------------------------------------
// The classification on the device: the host emulation above, bit for bit.

class ClassifyVariants : public ::testing::TestWithParam<const char*> {};

TEST_P(ClassifyVariants, ClassifyOnTheDeviceEqualsTheHostEmulation) {
  // Both variants of the compaction (contact_launch.h): the one-pass kernel (the default) and
  // the three steps, chosen by MANIPCD_GPU_CLASSIFY when the PointSetQuery is made.
  SKIP_WITHOUT_GPU();
  ASSERT_EQ(setenv("MANIPCD_GPU_CLASSIFY", GetParam(), 1), 0);
  gpu::PointSetQuery query;
  unsetenv("MANIPCD_GPU_CLASSIFY");
  ASSERT_TRUE(query.usesGpu()) << query.status();
  test::Random rng(test::testSeed());
  std::vector<PointsSoA> sets;
  // Sizes around the tile (1024) and the warp (32), and large ones; one set far from the origin.
  for (int n : {0, 1, 31, 32, 33, 1023, 1024, 1025, 40000, 300000}) {
    PointsSoA p;
    const Vec3 at = sets.size() == 7 ? Vec3(2e3, -1e3, 50) : Vec3(0, 0, 0.5);
    for (int i = 0; i < n; ++i) p.push_back(at + rng.vec3(-1, 1));
    sets.push_back(p);
    query.addPointSet(p);
  }
  auto compare = [&](const std::string& what) {
    std::vector<const PointsSoA*> ptrs;
    for (const PointsSoA& p : sets) ptrs.push_back(&p);
    HostClassifier host(ptrs);
    for (int round = 0; round < 12; ++round) {
      std::vector<gpu::BoxQuery> queries;
      const int nq = round == 0 ? 1 : rng.uniformInt(1, 120);
      for (int k = 0; k < nq; ++k) {
        const int s = rng.uniformInt(0, static_cast<int>(sets.size()) - 1);
        const Vec3 at = s == 7 ? Vec3(2e3, -1e3, 50) : Vec3(0, 0, 0.5);
        // Some boxes hold most of a set: more records than the first buffer (the regrowth).
        gpu::BoxQuery q = k % 17 == 3 ? randomBox(rng, at, 0.1, 0.8, 1.5) : randomBox(rng, at, 1.0, 0.005, 0.4);
        q.reach = k % 3 == 0 ? rng.uniform(0.0, 0.03) : 0.0;
        q.set = s;
        queries.push_back(q);
      }
      gpu::PointClassification got, want;
      query.classify(queries, got);
      host.classify(queries, want);
      ASSERT_EQ(got.begin, want.begin) << what << " round " << round;
      ASSERT_EQ(got.slack_tol, want.slack_tol) << what << " round " << round;
      ASSERT_EQ(got.all.size(), want.all.size());
      for (std::size_t i = 0; i < got.all.size(); ++i)
        ASSERT_TRUE(got.all[i].bits == want.all[i].bits && std::memcmp(&got.all[i].slack, &want.all[i].slack, 4) == 0)
            << what << " round " << round << " record " << i << ": point " << got.all[i].point() << "/" << want.all[i].point()
            << " band " << got.all[i].band() << "/" << want.all[i].band() << " slack " << got.all[i].slack << "/"
            << want.all[i].slack;
      if (round == 0) std::cout << "[ classify ] " << what << ": " << got.all.size() << " records\n";
    }
  };
  compare("added sets");
  PointsSoA moved;
  for (int i = 0; i < 70000; ++i) moved.push_back(Vec3(0, 0, 0.5) + rng.vec3(-0.5, 0.5));
  query.replacePointSet(8, moved);
  sets[8] = moved;
  compare("after replacePointSet");
  ASSERT_TRUE(query.usesGpu()) << "the device fell back during the test: " << query.status();
}

INSTANTIATE_TEST_SUITE_P(PointSetQuery, ClassifyVariants, ::testing::Values("one-pass", "three-step"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           return std::string(i.param[0] == 'o' ? "OnePass" : "ThreeStep");
                         });

TEST(PointSetQuery, WithoutADeviceEveryPointIsBand) {
  // The CPU answer: still a superset, the whole set, nothing trusted.
  gpu::PointSetQuery query;
  if (query.usesGpu()) {
    std::cout << "[ classify ] a device is in use: its answers are checked by ClassifyOnTheDeviceEqualsTheHostEmulation\n";
    return;
  }
  PointsSoA p;
  for (int i = 0; i < 50; ++i) p.push_back(Vec3(i * 0.01, 0, 0));
  query.addPointSet(p);
  gpu::BoxQuery q;
  q.set = 0;
  q.h[0] = q.h[1] = q.h[2] = 0.1;
  gpu::PointClassification c;
  query.classify(std::span<const gpu::BoxQuery>(&q, 1), c);
  ASSERT_EQ(c.records(0).size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(c.records(0)[i].point(), static_cast<std::int64_t>(i));
    EXPECT_TRUE(c.records(0)[i].band());
  }
  EXPECT_TRUE(std::isinf(c.slack_tol[0]));
}

// ---------------------------------------------------------------------------------------------
// GpuChecker: contacts and certified mode, one configuration and batches.

class GpuContacts : public ::testing::TestWithParam<const char*> {};

TEST_P(GpuContacts, CheckEqualsCpuInEveryModeAndMargin) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker cpu(w.robot, w.scene);
  const gpu::GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  int colliding = 0, total = 0;
  for (int n = 0; n < 60; ++n) {
    const std::vector<double> q = n % 2 ? nearContact(w.robot, cpu, rng) : test::randomConfiguration(w.robot, rng);
    std::vector<Request> reqs = contactRequests();
    // Exact mode too: plain verdicts from the exact kernel (equal, no band), contacts from the CPU.
    for (ContactMode mode : {ContactMode::kNone, ContactMode::kPerPair, ContactMode::kAll})
      for (double margin : {0.0, 0.02}) {
        Request r;
        r.contacts = mode;
        r.margin = margin;
        reqs.push_back(r);
      }
    for (Request req : reqs) {
      // Plain kPoints verdicts (no contacts, not certified) take the float kernel, whose 1e-5 m
      // band test_gpu measures; every other request must equal the CPU exactly.
      if (req.method == Method::kPoints && !req.certified && req.contacts == ContactMode::kNone) continue;
      req.self_collision = n % 4 != 0;
      const Result a = g.check(q, req), b = cpu.check(q, req);
      expectSameResult(a, b, std::string(GetParam()) + " config " + std::to_string(n) + " " + requestText(req));
      if (HasFatalFailure()) return;
      colliding += b.colliding;
      ++total;
    }
  }
  ASSERT_TRUE(g.usesGpu()) << "the GPU path fell back during the test: " << g.status();
  std::cout << "[ contacts ] " << GetParam() << ": " << colliding << " of " << total << " checks colliding\n";
}

TEST_P(GpuContacts, CertifiedBatchEqualsCpu) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker cpu(w.robot, w.scene);
  const gpu::GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  for (std::size_t B : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{32}, std::size_t{33}, std::size_t{5000}}) {
    std::vector<double> q;
    for (std::size_t i = 0; i < B; ++i) {
      const std::vector<double> r = i % 2 ? nearContact(w.robot, cpu, rng) : test::randomConfiguration(w.robot, rng);
      q.insert(q.end(), r.begin(), r.end());
    }
    // 2 cm of margin makes every RV-2F-Q configuration self-collide (forearm and flange are
    // always closer than that), so the second variant is 3 mm with self-collision, 2 cm without.
    for (int variant = 0; variant < 3; ++variant) {
      const double margin = variant == 0 ? 0.0 : variant == 1 ? 0.003 : 0.02;
      Request req;
      req.method = Method::kPoints;
      req.certified = true;
      req.margin = margin;
      req.self_collision = variant != 2;
      std::vector<std::uint8_t> v(B, 0xab);
      std::vector<gpu::BatchHit> h(B, gpu::BatchHit{{-7, -7, -7}, -7});
      g.checkBatch(q, v, req, h);
      std::size_t hits = 0;
      for (std::size_t i = 0; i < B; ++i) {
        const Result r = cpu.check(std::span<const double>(q).subspan(i * w.robot.numDof(), w.robot.numDof()), req);
        ASSERT_NE(v[i], 0xab) << "verdict " << i << " unwritten";
        ASSERT_EQ(v[i] != 0, r.colliding) << GetParam() << " B=" << B << " config " << i;
        const PairHit p = r.pairs.empty() ? PairHit{} : r.pairs.front();
        ASSERT_EQ(h[i].pair.link, p.link) << "config " << i;
        ASSERT_EQ(h[i].pair.obstacle, p.obstacle) << "config " << i;
        ASSERT_EQ(h[i].pair.other_link, p.other_link) << "config " << i;
        hits += r.colliding;
      }
      if (B == 5000) {
        std::cout << "[ certified] " << GetParam() << " margin " << margin << (req.self_collision ? "" : " no self")
                  << ": " << hits << " of " << B << " colliding\n";
        EXPECT_GT(hits, 0u);
        EXPECT_LT(hits, B);
      }
    }
  }
}

TEST_P(GpuContacts, ResidentModeGivesTheLaunchedKernelsAnswers) {
  // The resident kernel runs the same tests as the one-configuration launch: identical first
  // pairs, and interleaving other calls (a batch, a contact check) stops and restarts it. The
  // launched answers come first, so that no other kernel is launched while the resident one
  // runs: compute-sanitizer serialises kernels, and would wait for the resident one forever.
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  test::Random rng(test::testSeed());
  constexpr int kChecks = 400;
  std::vector<std::vector<double>> qs;
  std::vector<Request> reqs;
  std::vector<Result> launched, launched_contacts;
  std::vector<std::uint8_t> launched_batch;
  {
    const gpu::GpuChecker plain(w.robot, w.scene);
    for (int n = 0; n < kChecks; ++n) {
      qs.push_back(test::randomConfiguration(w.robot, rng));
      // The resident kernel serves kPoints; the interleaved batches and contact checks below
      // are exact mode (the default), so the exact kernel runs between resident checks.
      Request req;
      req.method = Method::kPoints;
      req.self_collision = n % 3 != 0;
      req.margin = n % 5 == 0 ? 0.02 : 0.0;
      reqs.push_back(req);
      launched.push_back(plain.check(qs.back(), req));
      Request c;
      c.contacts = ContactMode::kAll;
      if (n % 50 == 7) {
        launched_contacts.push_back(plain.check(qs.back(), c));
        std::vector<std::uint8_t> v(1);
        plain.checkBatch(qs.back(), v);
        launched_batch.push_back(v[0]);
      }
    }
  }
  gpu::GpuChecker g(w.robot, w.scene);
  g.setResident(true);
  EXPECT_TRUE(g.resident());
  std::size_t next_contacts = 0;
  for (int n = 0; n < kChecks; ++n) {
    const std::vector<double>& q = qs[n];
    expectSameResult(g.check(q, reqs[n]), launched[n], std::string(GetParam()) + " resident config " + std::to_string(n));
    if (HasFatalFailure()) return;
    if (n % 50 == 7) {
      std::vector<std::uint8_t> v(3);
      std::vector<double> q3;
      for (int k = 0; k < 3; ++k) q3.insert(q3.end(), q.begin(), q.end());
      g.checkBatch(q3, v);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(v[k], launched_batch.at(next_contacts)) << "batch row " << k << " at " << n;
      Request c;
      c.contacts = ContactMode::kAll;
      expectSameResult(g.check(q, c), launched_contacts.at(next_contacts), "contacts between resident checks");
      ++next_contacts;
    }
  }
  EXPECT_EQ(g.usesGpu(), gpu::gpuAvailable()) << g.status();
  g.setResident(false);
  EXPECT_FALSE(g.resident());
}

TEST(GpuContactsCloud, DenseCloudEqualsCpuPerPairAndAll) {
  // The contact path's speed goal is for clouds of >= 1e5 points: 1e5 and 2e5 points, bare and
  // as balls, colliding configurations, kPerPair and kAll (plain and certified, margins 0 and
  // 1 cm; kNone too for balls, which take this path for verdicts), every field equal.
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const std::uint64_t seed = test::testSeed();
  for (auto [n, radius] : {std::pair{std::size_t{100000}, 0.0}, std::pair{std::size_t{200000}, 0.0},
                           std::pair{std::size_t{100000}, 0.01}}) {
    const Scene scene = withDenseCloud(w.scene, n, radius, seed + n);
    const Checker cpu(w.robot, scene);
    const gpu::GpuChecker g(w.robot, scene);
    ASSERT_TRUE(g.usesGpu()) << g.status();
    test::Random rng(seed + 1);
    const std::vector<std::vector<double>> qs = meetingConfigurations(w.robot, cpu, rng, 12, 600);
    ASSERT_EQ(qs.size(), 12u) << "too few colliding configurations";
    int found = 0;
    std::size_t contacts = 0;
    for (const std::vector<double>& q : qs) {
      ++found;
      for (Request req : contactRequests()) {
        if (req.contacts == ContactMode::kNone && radius == 0.0 && !req.certified) continue;  // the float kernel
        if (req.margin > 0.0) req.margin = 0.01;
        req.self_collision = found % 2 == 0;
        const Result a = g.check(q, req), b = cpu.check(q, req);
        expectSameResult(a, b, std::to_string(n) + " points r=" + std::to_string(radius) + " config " +
                                   std::to_string(found) + " " + requestText(req));
        if (HasFatalFailure()) return;
        contacts += b.contacts.size();
      }
    }
    ASSERT_TRUE(g.usesGpu()) << "the GPU path fell back during the test: " << g.status();
    std::cout << "[ contacts ] cloud of " << n << " points r=" << radius << ": " << contacts << " contacts compared\n";
  }
}

class GpuFaults : public ::testing::TestWithParam<const char*> {};

TEST_P(GpuFaults, EachIsReportedOnceAndTheCpuAnswersUnchanged) {
  // MANIPCD_GPU_FAULT makes a step throw the error a failed CUDA call there throws (out of
  // memory at upload or for batch buffers, a failed launch); the real device is needed so that
  // the fault is the only thing that goes wrong.
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker cpu(w.robot, w.scene);
  ASSERT_EQ(setenv("MANIPCD_GPU_FAULT", GetParam(), 1), 0);
  testing::internal::CaptureStderr();
  std::string log;
  {
    const gpu::GpuChecker g(w.robot, w.scene);
    unsetenv("MANIPCD_GPU_FAULT");
    test::Random rng(test::testSeed());
    std::vector<double> rows;
    for (int n = 0; n < 200; ++n) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      rows.insert(rows.end(), q.begin(), q.end());
      // Both methods: the exact kernel and the points kernels meet the same injected faults.
      Request req;
      if (n % 2) req.contacts = ContactMode::kPerPair;
      if ((n / 2) % 2) req.method = Method::kPoints;
      expectSameResult(g.check(q, req), cpu.check(q, req), std::string(GetParam()) + " check " + std::to_string(n));
    }
    std::vector<std::uint8_t> v(200, 0xab);
    g.checkBatch(rows, v);
    const std::vector<std::uint8_t> vc = cpu.checkBatch(rows);
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], vc[i]) << "batch row " << i;
    log = testing::internal::GetCapturedStderr();
    EXPECT_FALSE(g.usesGpu()) << "the fault should have moved every call to the CPU";
    EXPECT_NE(g.status().find("injected"), std::string::npos) << g.status();
  }
  std::size_t lines = 0;
  for (std::size_t p = log.find("GPU backend unavailable"); p != std::string::npos; p = log.find("GPU backend unavailable", p + 1))
    ++lines;
  EXPECT_EQ(lines, 1u) << "stderr:\n" << log;
  EXPECT_NE(log.find("injected by MANIPCD_GPU_FAULT"), std::string::npos) << log;
}

INSTANTIATE_TEST_SUITE_P(Kinds, GpuFaults, ::testing::Values("upload", "launch", "batch"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

INSTANTIATE_TEST_SUITE_P(Scenes, GpuContacts, ::testing::Values("scene1", "scene2", "scene3"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

}  // namespace
}  // namespace manipcd
