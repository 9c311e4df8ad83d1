// Exact mode on the GPU (issue 12, item 4) against the CPU checker (Checker, Method::kExact):
// verdicts and first pairs must be equal on every random configuration, and on the near-contact
// ones found by bisection (where the device's float pass must hand pairs to its double pass) equal
// or, rarely, different by rounding at the contact threshold (fkExplanation checks which).
// The device's decision (cuda/exact_model.h) also runs here on the CPU, so its logic is checked
// on machines without a GPU; the device tests skip (with the reason) where none is usable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <thread>

#include "gpu_skip.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

#if defined(MANIPCD_HAVE_CUDA)
#include "chain_math.h"
#include "device_model.h"
#include "exact_model.h"
#endif

namespace manipcd {
namespace {

using gpu::BatchHit;
using gpu::HostPin;
using gpu::GpuChecker;

const char* const kScenes[] = {"scene1", "scene2", "scene3"};

/// Margins and self-collision: 2 cm of margin makes every RV-2F-Q configuration self-collide (the
/// forearm and the flange are always closer than that), so it runs without self-collision, and
/// 3 mm with it.
struct Variant {
  double margin;
  bool self;
};
const Variant kVariants[] = {{0.0, true}, {0.0, false}, {0.003, true}, {0.02, false}};

Request exactRequest(const Variant& v) {
  Request req;
  req.method = Method::kExact;
  req.margin = v.margin;
  req.self_collision = v.self;
  return req;
}

std::string variantText(const Variant& v) {
  return "margin " + std::to_string(v.margin) + (v.self ? " self" : " no self");
}

std::vector<double> randomRows(const RobotModel& robot, test::Random& rng, std::size_t n) {
  std::vector<double> q;
  q.reserve(n * robot.numDof());
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double> r = test::randomConfiguration(robot, rng);
    q.insert(q.end(), r.begin(), r.end());
  }
  return q;
}

/// The CPU's first pair of every configuration (Checker::check, kNone), on all cores.
std::vector<PairHit> cpuFirstPairs(const Checker& cpu, const std::vector<double>& q, int dof, const Request& req) {
  std::vector<PairHit> out(q.size() / static_cast<std::size_t>(dof));
  (void)cpu.checkBatch(q, out, req, 0);
  return out;
}

/// Index of the first entry where a and b differ (a.size() when none), so that a failure names
/// one configuration instead of printing two vectors of 200,000 entries.
std::size_t firstDifference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  return static_cast<std::size_t>(std::mismatch(a.begin(), a.end(), b.begin(), b.end()).first - a.begin());
}

bool samePair(const PairHit& a, const PairHit& b) {
  return a.link == b.link && a.obstacle == b.obstacle && a.other_link == b.other_link;
}

std::string pairText(const PairHit& p) {
  if (p.link < 0) return "free";
  return p.obstacle >= 0 ? "link " + std::to_string(p.link) + " / obstacle " + std::to_string(p.obstacle)
                         : "links " + std::to_string(p.link) + " / " + std::to_string(p.other_link);
}

/// Near-contact configurations: for pairs (free, colliding) of random configurations (CPU
/// verdicts), bisection along the segment between them for `steps` halvings; both final ends
/// (the free one and the colliding one) are returned. With joint ranges of ~1-6 rad and links of
/// ~1 m, 24 / 30 / 36 halvings leave the ends ~1e-7 / 1e-9 / 1e-11 m from the CPU's verdict
/// boundary, inside the float band. The ends sit at that boundary by construction, so now and
/// then (about one configuration in a few thousand) a pair lies within the two sides' rounding
/// (~1e-15 m: FK and SAT arithmetic in another order) of the CPU's threshold and the device
/// decides it the other way; fkExplanation tells such a difference from a wrong decision.
std::vector<double> nearContact(const Checker& cpu, const RobotModel& robot, test::Random& rng, int segments,
                                int steps, const Request& req) {
  const int dof = robot.numDof();
  std::vector<double> out;
  int found = 0;
  for (int attempt = 0; attempt < 200 * segments && found < segments; ++attempt) {
    const std::vector<double> a = test::randomConfiguration(robot, rng);
    const std::vector<double> b = test::randomConfiguration(robot, rng);
    const bool ca = cpu.check(a, req).colliding, cb = cpu.check(b, req).colliding;
    if (ca == cb) continue;
    const std::vector<double>& lo_q = ca ? b : a;  // free end
    const std::vector<double>& hi_q = ca ? a : b;  // colliding end
    double lo = 0.0, hi = 1.0;
    std::vector<double> q(dof);
    auto at = [&](double t) {
      for (int j = 0; j < dof; ++j) q[j] = lo_q[j] + t * (hi_q[j] - lo_q[j]);
      return q;
    };
    for (int s = 0; s < steps; ++s) {
      const double mid = 0.5 * (lo + hi);
      (cpu.check(at(mid), req).colliding ? hi : lo) = mid;
    }
    const std::vector<double> qf = at(lo), qc = at(hi);
    out.insert(out.end(), qf.begin(), qf.end());
    out.insert(out.end(), qc.begin(), qc.end());
    ++found;
  }
  return out;
}

#if defined(MANIPCD_HAVE_CUDA)
/// The exact kernel's walk for one configuration, on the CPU: the same FK (split form), boxes,
/// pair order, chunks of 32 and double-pass count as the device.
struct Emulated {
  PairHit pair;
  int doubles = 0;
};

Emulated emulate(const RobotModel& robot, const gpu::detail::ChainModel& m, const gpu::detail::HostExactScene& ex,
                 const double* q, double margin, bool self) {
  using namespace gpu::detail;
  Pose X[kMaxLinks];
  for (int i = 0; i < m.num_steps; ++i) X[i] = localStepPose(m, i, q);
  chainLocalPoses(m, X);
  std::vector<ExactLinkBox> boxes(m.num_boxes);
  for (int b = 0; b < m.num_boxes; ++b) makeExactLinkBox(worldBox(m, b, X[m.box_link[b]], margin), boxes[b]);
  const int O = static_cast<int>(ex.obstacles.size());
  const int env = m.num_boxes * O, total = env + (self ? m.num_pairs : 0);
  Emulated e;
  for (int i0 = 0; i0 < total; i0 += 32) {
    int first = -1;
    for (int i = i0; i < std::min(total, i0 + 32); ++i) {
      const ExactPair r = i < env ? decideExactObstacle(boxes[i / O], ex.obstacles[i % O], ex.arraysF(), ex.arraysD())
                                  : decideExactSelf(boxes[m.pair_a[i - env]], boxes[m.pair_b[i - env]]);
      e.doubles += r.used_double;
      if (r.hit && first < 0) first = i;
    }
    if (first < 0) continue;
    if (first < env) {
      e.pair.link = robot.collisionLinks()[first / O];
      e.pair.obstacle = first % O;
    } else {
      const auto& [a, b] = robot.selfCollisionPairs()[first - env];
      e.pair.link = a;
      e.pair.other_link = b;
    }
    break;
  }
  return e;
}

/// The largest corner displacement (m) between the device's world boxes (its FK, chain_math.h)
/// and the CPU's (forwardKinematics) at q: what the two FK implementations' rounding moves a box.
double fkGap(const RobotModel& robot, const gpu::detail::ChainModel& m, const double* q) {
  using namespace gpu::detail;
  Pose X[kMaxLinks];
  for (int i = 0; i < m.num_steps; ++i) X[i] = localStepPose(m, i, q);
  chainLocalPoses(m, X);
  const std::vector<Iso3> X_WL = forwardKinematics(robot, std::span<const double>(q, robot.numDof()));
  double gap = 0.0;
  for (int b = 0; b < m.num_boxes; ++b) {
    const raw::BoxW<double> d = worldBox(m, b, X[m.box_link[b]], 0.0);
    const int l = robot.collisionLinks()[b];
    const Obb c = robot.links()[l].obb_L->transformed(X_WL[l]);
    double g = 0.0;
    for (int k = 0; k < 3; ++k) {
      g += std::fabs(d.c[k] - c.X_FB.translation()[k]);
      double axis = 0.0;
      for (int j = 0; j < 3; ++j) axis += std::fabs(d.axis[k][j] - c.X_FB.linear()(j, k));
      g += c.half_extents[k] * axis;
    }
    gap = std::max(gap, g);
  }
  return gap;
}

/// Position of a first pair in the walk's order (link-obstacle pairs by slot and obstacle, then
/// the self pairs of I); "free" is last.
long pairOrder(const RobotModel& robot, int obstacles, const PairHit& p) {
  if (p.link < 0) return std::numeric_limits<long>::max();
  const auto& links = robot.collisionLinks();
  const auto& I = robot.selfCollisionPairs();
  if (p.obstacle >= 0)
    return (std::find(links.begin(), links.end(), p.link) - links.begin()) * obstacles + p.obstacle;
  const long env = static_cast<long>(links.size()) * obstacles;
  return env + (std::find(I.begin(), I.end(), std::make_pair(p.link, p.other_link)) - I.begin());
}

/// The device's and the CPU's first pairs at q differ: is it rounding? The device's boxes are at
/// most fkGap from forwardKinematics' (and the CPU's own chain agrees with that to ~1e-16 m), so
/// with delta = 2 fkGap + 1e-15 m of extra margin on the side that found the later pair (or
/// none), that side must find the other's pair: the pair then lies within delta of the contact
/// threshold, far inside the stated 1e-9 m band. Returns "" when explained (and fkGap is within
/// the 1e-12 m the chain test bounds it by), else why not.
std::string fkExplanation(const RobotModel& robot, const gpu::detail::ChainModel& m,
                          const gpu::detail::HostExactScene& ex, const Checker& cpu, const double* q,
                          const Request& req, const PairHit& device, const PairHit& host) {
  const double gap = fkGap(robot, m, q);
  if (gap > 1e-12) return "FK gap " + std::to_string(gap) + " m above 1e-12 m";
  const int O = static_cast<int>(ex.obstacles.size());
  Request grown = req;
  grown.margin += 2.0 * gap + 1e-15;
  PairHit again;
  const PairHit* want;
  if (pairOrder(robot, O, device) < pairOrder(robot, O, host)) {
    const Result r = cpu.check(std::span<const double>(q, robot.numDof()), grown);
    if (!r.pairs.empty()) again = r.pairs.front();
    want = &device;
  } else {
    again = emulate(robot, m, ex, q, grown.margin, req.self_collision).pair;
    want = &host;
  }
  if (samePair(again, *want)) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "not explained by rounding (FK gap %.3g m): grown by %.3g m gives %s",
                gap, grown.margin - req.margin, pairText(again).c_str());
  return buf;
}

/// The device's decision run on the CPU equals the CPU checker on random and near-contact
/// configurations, with and without margin; the near-contact ones need the double pass. On a
/// near-contact configuration a difference must be rounding (fkExplanation): a pair within
/// 2 fkGap + 1e-15 m of the contact threshold; those are counted. Random ones must be equal.
TEST(GpuExactModel, DeviceDecisionOnTheCpuEqualsChecker) {
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const Checker cpu(w.robot, w.scene);
    const gpu::detail::ChainModel m = gpu::detail::flattenRobot(w.robot);
    const gpu::detail::HostExactScene ex = gpu::detail::flattenExactScene(w.scene);
    ASSERT_TRUE(ex.unsupported.empty()) << name << ": " << ex.unsupported;
    test::Random rng(test::testSeed());
    const int dof = w.robot.numDof();
    for (const Variant& var : kVariants) {
      const Request req = exactRequest(var);
      const std::vector<double> random = randomRows(w.robot, rng, 10000);
      std::vector<double> near;
      for (int steps : {24, 30, 36}) {
        const std::vector<double> n = nearContact(cpu, w.robot, rng, 100, steps, req);
        near.insert(near.end(), n.begin(), n.end());
      }
      for (int set = 0; set < 2; ++set) {
        const std::vector<double>& q = set == 0 ? random : near;
        const std::vector<PairHit> ref = cpuFirstPairs(cpu, q, dof, req);
        int doubles = 0, colliding = 0, differ = 0;
        double widest = 0.0;
        for (std::size_t i = 0; i < ref.size(); ++i) {
          const Emulated e = emulate(w.robot, m, ex, &q[i * dof], var.margin, var.self);
          doubles += e.doubles;
          colliding += ref[i].link >= 0;
          if (!samePair(e.pair, ref[i])) {
            ++differ;
            widest = std::max(widest, fkGap(w.robot, m, &q[i * dof]));
            const std::string why = fkExplanation(w.robot, m, ex, cpu, &q[i * dof], req, e.pair, ref[i]);
            if (!why.empty() || set == 0)
              ADD_FAILURE() << name << " " << variantText(var) << (set ? " near-contact" : " random") << " config "
                            << i << ": device decision " << pairText(e.pair) << ", CPU " << pairText(ref[i])
                            << (why.empty() ? " (rounding, but on a random configuration)" : ": " + why);
          }
        }
        std::cout << "[ exact    ] " << name << " " << variantText(var) << (set ? " near-contact: " : " random: ")
                  << ref.size() << " configurations (" << colliding << " colliding), " << differ
                  << " differ (each explained by rounding; largest FK gap there " << widest
                  << " m), double passes " << doubles << "\n";
        if (set == 1) {
          ASSERT_GT(ref.size(), 0u) << name << ": no near-contact configuration found";
          EXPECT_GT(doubles, 0) << name << ": near-contact configurations never needed the double pass";
        }
      }
    }
  }
}

/// The flattened shapes are the CPU's (double copies bit for bit, float copies rounded).
TEST(GpuExactModel, FlattenedShapesMatchTheScene) {
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const gpu::detail::HostExactScene ex = gpu::detail::flattenExactScene(w.scene);
    ASSERT_EQ(ex.obstacles.size(), w.scene.obstacles.size());
    ASSERT_EQ(ex.data_d.size(), 3u * static_cast<std::size_t>(ex.nv + ex.nf + ex.ne));
    for (std::size_t i = 0; i < ex.data_d.size(); ++i) ASSERT_EQ(ex.data_f[i], static_cast<float>(ex.data_d[i]));
    for (std::size_t o = 0; o < ex.obstacles.size(); ++o) {
      const gpu::detail::ExactObstacle& eo = ex.obstacles[o];
      // Every vertex of the solid lies inside the padded bounds.
      for (const Vec3& v : w.scene.obstacles[o].polyhedron_W.vertices)
        for (int k = 0; k < 3; ++k) {
          EXPECT_LE(eo.lo[k], v[k]);
          EXPECT_GE(eo.hi[k], v[k]);
        }
      if (eo.kind == gpu::detail::kExactConvex) {
        EXPECT_GT(eo.num_vertices, 3);
        EXPECT_GT(eo.num_faces, 3);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// On the device (the host model above explains any difference from the CPU).

class GpuExactBatch : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

/// Random configurations: verdicts (with and without first hits) and first pairs equal the CPU's
/// Checker::checkBatch / check in exact mode on every configuration.
TEST_P(GpuExactBatch, EqualsCpuOnEveryConfiguration) {
  SKIP_WITHOUT_GPU();
  const auto [name, n] = GetParam();
  const test::LoadedScenario& w = test::loadBuiltinScenario(name);
  const GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.exactOnGpu()) << g.status();
  const Checker& cpu = g.cpu();
  test::Random rng(test::testSeed());
  const int dof = w.robot.numDof();
  for (const Variant& var : kVariants) {
    const Request req = exactRequest(var);
    const double margin = var.margin;
    const bool self = var.self;
    const std::vector<double> q = randomRows(w.robot, rng, static_cast<std::size_t>(n));
    std::vector<std::uint8_t> v(n, 0xab), v2(n, 0xcd);
    std::vector<BatchHit> hits(n);
    g.checkBatch(q, v, req, hits);
    const std::uint64_t doubles = g.lastDoublePasses();
    g.checkBatch(q, v2, req);
    const std::vector<std::uint8_t> ref = cpu.checkBatch(q, req, 0);
    const std::vector<PairHit> first = cpuFirstPairs(cpu, q, dof, req);
    int colliding = 0;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(v[i], ref[i]) << name << " margin " << margin << " self " << self << " config " << i
                              << ": GPU " << int(v[i]) << " CPU " << int(ref[i]) << " (CPU pair "
                              << pairText(first[i]) << ", GPU " << pairText(hits[i].pair) << ")";
      ASSERT_EQ(v2[i], ref[i]) << name << " config " << i << " (verdict-only batch)";
      ASSERT_TRUE(samePair(hits[i].pair, first[i]))
          << name << " margin " << margin << " config " << i << ": GPU first pair " << pairText(hits[i].pair)
          << ", CPU " << pairText(first[i]);
      ASSERT_EQ(hits[i].point, -1);
      colliding += ref[i];
    }
    std::cout << "[ exact    ] " << name << " B=" << n << " margin " << margin << " self " << self << ": " << n
              << " equal (" << colliding << " colliding), double passes " << doubles << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, GpuExactBatch,
                         ::testing::Combine(::testing::ValuesIn(kScenes),
                                            ::testing::Values(0, 1, 31, 32, 33, 1000, 100000)),
                         [](const auto& p) {
                           return std::string(std::get<0>(p.param)) + "_B" + std::to_string(std::get<1>(p.param));
                         });

/// Near-contact configurations (ends of bisections 1e-7 .. 1e-11 m from touching): the device
/// must use its double pass there and still give the CPU's verdicts and pairs.
TEST(GpuExact, NearContactNeedsTheDoublePassAndStaysEqual) {
  SKIP_WITHOUT_GPU();
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const GpuChecker g(w.robot, w.scene);
    ASSERT_TRUE(g.exactOnGpu()) << g.status();
    const Checker& cpu = g.cpu();
    // The device's host model, for telling rounding at the threshold from a wrong decision.
    const gpu::detail::ChainModel chain = gpu::detail::flattenRobot(w.robot);
    const gpu::detail::HostExactScene ex = gpu::detail::flattenExactScene(w.scene);
    test::Random rng(test::testSeed());
    const int dof = w.robot.numDof();
    for (const Variant& var : kVariants) {
      const Request req = exactRequest(var);
      std::vector<double> q;
      for (int steps : {24, 30, 36}) {
        const std::vector<double> n = nearContact(cpu, w.robot, rng, 100, steps, req);
        q.insert(q.end(), n.begin(), n.end());
      }
      const std::size_t n = q.size() / dof;
      ASSERT_GT(n, 0u) << name << ": no near-contact configuration found";
      std::vector<std::uint8_t> v(n, 0xab);
      std::vector<BatchHit> hits(n);
      g.checkBatch(q, v, req, hits);
      const std::uint64_t doubles = g.lastDoublePasses();
      const std::vector<std::uint8_t> ref = cpu.checkBatch(q, req, 0);
      const std::vector<PairHit> first = cpuFirstPairs(cpu, q, dof, req);
      int colliding = 0, rounding = 0;
      for (std::size_t i = 0; i < n; ++i) {
        colliding += ref[i];
        if (v[i] == ref[i] && samePair(hits[i].pair, first[i])) continue;
        // The device may differ from the CPU only by rounding at the threshold (fkExplanation).
        const std::string why = fkExplanation(w.robot, chain, ex, cpu, &q[i * dof], req, hits[i].pair, first[i]);
        EXPECT_EQ(why, "") << name << " " << variantText(var) << " near-contact config " << i << ": GPU "
                           << pairText(hits[i].pair) << ", CPU " << pairText(first[i]);
        // It should also be its own host model (the decision emulated on the host), but there the
        // two may round apart as well: the device's chain step by the warp and its FMA
        // contractions order the sums otherwise (seen once in 3,600 near-contact configurations,
        // kernel variant 3w, H100, 2026-12-22: the device free, its model and the CPU a self pair
        // 1e-15 m inside the threshold). So a difference from the model is reported, and fails
        // only when the rounding explanation above does not hold either.
        const Emulated e = emulate(w.robot, chain, ex, &q[i * dof], var.margin, var.self);
        if (!samePair(hits[i].pair, e.pair) || (v[i] != 0) != (e.pair.link >= 0))
          std::cout << "[ exact    ] " << name << " near-contact config " << i << ": GPU " << pairText(hits[i].pair)
                    << ", its host model " << pairText(e.pair) << " (rounding: " << (why.empty() ? "explained" : why)
                    << ")\n";
        ++rounding;
      }
      std::cout << "[ exact    ] " << name << " " << variantText(var) << " near-contact: " << n << " configurations ("
                << colliding << " colliding), " << rounding << " differ by rounding, double passes "
                << doubles << "\n";
      EXPECT_GT(doubles, 0u) << name << ": the double pass was never exercised";
      // One at a time through check(), 40 spread over the bisection depths: the same answers.
      for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 40)) {
        const std::span<const double> qi(&q[i * dof], dof);
        const Result r = g.check(qi, req);
        const PairHit got = r.pairs.empty() ? PairHit{} : r.pairs.front();
        if (samePair(got, first[i]) && r.colliding == (ref[i] != 0)) continue;
        EXPECT_EQ(fkExplanation(w.robot, chain, ex, cpu, &q[i * dof], req, got, first[i]), "")
            << name << " check() near-contact config " << i << ": GPU " << pairText(got) << ", CPU "
            << pairText(first[i]);
      }
    }
  }
}

/// check() in exact mode equals Checker::check on random configurations.
TEST(GpuExact, SingleCheckEqualsCpu) {
  SKIP_WITHOUT_GPU();
  for (const char* name : kScenes) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const GpuChecker g(w.robot, w.scene);
    test::Random rng(test::testSeed());
    Request req;  // kExact by default
    for (int i = 0; i < 300; ++i) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      const Result a = g.check(q, req), b = g.cpu().check(q, req);
      ASSERT_EQ(a.colliding, b.colliding) << name << " config " << i;
      ASSERT_EQ(a.pairs.size(), b.pairs.size());
      if (a.colliding) {
        ASSERT_TRUE(samePair(a.pairs.front(), b.pairs.front())) << name << " config " << i;
      }
    }
  }
}

/// Batches of several pipeline chunks (65,536 configurations each, a partial last one), float
/// rows, and rows and verdicts in page-locked caller memory (DMA without staging): every row's
/// verdict and first pair equal the CPU's (for float rows, the CPU's on the widened doubles).
TEST(GpuExact, ChunkedFloatAndPinnedBatchesEqualCpu) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.exactOnGpu()) << g.status();
  const Checker& cpu = g.cpu();
  test::Random rng(test::testSeed());
  const int dof = w.robot.numDof();
  const std::size_t n = 2 * 65536 + 4097;
  const Request req = exactRequest(kVariants[0]);
  const std::vector<double> q = randomRows(w.robot, rng, n);
  const std::vector<float> qf(q.begin(), q.end());
  const std::vector<double> widened(qf.begin(), qf.end());
  const std::vector<std::uint8_t> ref = cpu.checkBatch(q, req, 0);
  const std::vector<std::uint8_t> ref_f = cpu.checkBatch(widened, req, 0);
  const std::vector<PairHit> first = cpuFirstPairs(cpu, q, dof, req);
  const std::vector<PairHit> first_f = cpuFirstPairs(cpu, widened, dof, req);
  auto expectEqual = [&](const std::vector<std::uint8_t>& v, const std::vector<std::uint8_t>& r, const char* what) {
    const std::size_t i = firstDifference(v, r);
    EXPECT_EQ(i, n) << what << ": configuration " << i << " GPU " << int(v[std::min(i, n - 1)]) << " CPU "
                    << int(r[std::min(i, n - 1)]);
  };
  auto expectPairs = [&](const std::vector<BatchHit>& h, const std::vector<PairHit>& f, const char* what) {
    for (std::size_t i = 0; i < n; ++i)
      ASSERT_TRUE(samePair(h[i].pair, f[i])) << what << ": configuration " << i << " GPU " << pairText(h[i].pair)
                                             << ", CPU " << pairText(f[i]);
  };
  std::vector<std::uint8_t> v(n, 0xab);
  std::vector<BatchHit> hits(n);
  g.checkBatch(q, v, req);
  expectEqual(v, ref, "double rows, verdicts");
  g.checkBatch(q, v, req, hits);
  expectEqual(v, ref, "double rows, first hits");
  expectPairs(hits, first, "double rows");
  g.checkBatch(std::span<const float>(qf), v, req);
  expectEqual(v, ref_f, "float rows, verdicts");
  g.checkBatch(std::span<const float>(qf), v, req, hits);
  expectEqual(v, ref_f, "float rows, first hits");
  expectPairs(hits, first_f, "float rows");
  // The same rows in page-locked memory, verdicts too.
  std::vector<double> qp = q;
  std::vector<float> qfp = qf;
  std::vector<std::uint8_t> vp(n, 0xab);
  const HostPin pin_q(qp.data(), qp.size() * sizeof(double)), pin_qf(qfp.data(), qfp.size() * sizeof(float)),
      pin_v(vp.data(), vp.size());
  ASSERT_TRUE(pin_q.pinned() && pin_qf.pinned() && pin_v.pinned())
      << pin_q.why() << " / " << pin_qf.why() << " / " << pin_v.why();
  g.checkBatch(qp, vp, req);
  expectEqual(vp, ref, "pinned double rows and verdicts");
  std::fill(vp.begin(), vp.end(), 0xab);
  g.checkBatch(std::span<const float>(qfp), vp, req);
  expectEqual(vp, ref_f, "pinned float rows and verdicts");
  g.checkBatch(qp, v, req, hits);
  expectEqual(v, ref, "pinned double rows, first hits");
  expectPairs(hits, first, "pinned double rows");
  // The crossover: a finite one means the GPU won the largest measured batch, and from
  // min_batch on every measured size; checkBatchAuto answers as the CPU on both sides of it.
  const GpuChecker::Crossover& c = g.crossover();
  std::cout << "[ crossover] scene2: " << (c.min_batch == SIZE_MAX ? std::string("never") : std::to_string(c.min_batch))
            << " (" << c.how << ")\n";
  if (c.min_batch != SIZE_MAX) {
    ASSERT_EQ(c.sizes.size(), c.gpu_us.size());
    ASSERT_EQ(c.sizes.size(), c.cpu_us.size());
    for (std::size_t i = 0; i < c.sizes.size(); ++i)
      if (c.sizes[i] >= c.min_batch) EXPECT_LT(c.gpu_us[i], c.cpu_us[i]) << "B=" << c.sizes[i] << ": " << c.how;
    for (std::size_t m : {c.min_batch > 1 ? c.min_batch - 1 : 1, c.min_batch}) {
      if (m > n) continue;
      const std::vector<double> qm(q.begin(), q.begin() + static_cast<long>(m) * dof);
      std::vector<std::uint8_t> vm(m, 0xab);
      g.checkBatchAuto(qm, vm, req);
      const std::vector<std::uint8_t> rm(ref.begin(), ref.begin() + static_cast<long>(m));
      EXPECT_EQ(firstDifference(vm, rm), m) << "checkBatchAuto, B=" << m;
    }
  }
  // Pinning the same range twice is refused, with a reason, and leaves the first pin working.
  const HostPin again(qp.data(), qp.size() * sizeof(double));
  EXPECT_FALSE(again.pinned());
  EXPECT_NE(again.why(), "");
  g.checkBatch(qp, vp, req);
  expectEqual(vp, ref, "pinned double rows after a refused second pin");
}

#else
TEST(GpuExact, DeviceTests) { GTEST_SKIP() << "built without CUDA: no device code to test"; }
#endif

/// Without a device (or in a build without CUDA) exact mode is the CPU Checker.
TEST(GpuExactFallback, WithoutDeviceTheCpuAnswers) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const GpuChecker g(w.robot, w.scene);
  EXPECT_EQ(g.exactOnGpu(), g.usesGpu());
  test::Random rng(test::testSeed());
  const std::vector<double> q = randomRows(w.robot, rng, 200);
  std::vector<std::uint8_t> v(200);
  Request req;
  g.checkBatch(q, v, req);
  EXPECT_EQ(v, g.cpu().checkBatch(q, req, 1));
  if (!g.usesGpu()) {
    EXPECT_EQ(g.lastDoublePasses(), 0u);
  }
  // Float rows: the verdicts and first pairs of the widened doubles.
  const std::vector<float> qf(q.begin(), q.end());
  const std::vector<double> widened(qf.begin(), qf.end());
  std::vector<BatchHit> hits(200);
  g.checkBatch(std::span<const float>(qf), v, req, hits);
  EXPECT_EQ(v, g.cpu().checkBatch(widened, req, 1));
  const std::vector<PairHit> first = cpuFirstPairs(g.cpu(), widened, w.robot.numDof(), req);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(samePair(hits[i].pair, first[i])) << "configuration " << i;
  // Bad arguments are refused the same way in both builds.
  EXPECT_THROW(g.checkBatch(std::span<const float>(qf).subspan(1), v, req), Error);
  Request bad = req;
  bad.margin = -1.0;
  EXPECT_THROW(g.checkBatch(std::span<const float>(qf), v, bad), Error);
  // checkBatchAuto: the same answers on either side of the crossover; without a device there
  // is none, and the reason says so.
  const GpuChecker::Crossover& c = g.crossover();
  EXPECT_NE(c.how, "");
  std::vector<std::uint8_t> va(200);
  std::vector<BatchHit> ha(200);
  g.checkBatchAuto(q, va, req, ha);
  EXPECT_EQ(va, g.cpu().checkBatch(q, req, 1));
  const std::vector<PairHit> first_d = cpuFirstPairs(g.cpu(), q, w.robot.numDof(), req);
  for (std::size_t i = 0; i < first_d.size(); ++i) EXPECT_TRUE(samePair(ha[i].pair, first_d[i])) << "configuration " << i;
  // Without a device nothing is pinned, and the reason says so.
  if (!g.usesGpu()) {
    EXPECT_EQ(c.min_batch, SIZE_MAX);
    const HostPin pin(qf.data(), qf.size() * sizeof(float));
    EXPECT_FALSE(pin.pinned());
    EXPECT_NE(pin.why(), "");
  }
}

}  // namespace
}  // namespace manipcd
