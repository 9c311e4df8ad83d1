// GPU backend against the CPU checker (Checker, method kPoints) on seeded random configurations.
// Method kExact is the default of Request: every request here names kPoints (test_gpu_exact.cpp
// covers the exact kernel).
// Float on the GPU, double on the CPU: a sample within kBand of a link face (or two boxes within
// kBand of touching) may get the other verdict. Every disagreement is explained here by the CPU's
// own slack of the deciding sample and must lie inside the band; flips are counted and printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <thread>

#include "gpu_skip.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "util/results.h"
#include "util/scenario.h"

#if defined(MANIPCD_HAVE_CUDA)
#include "chain_math.h"
#include "device_model.h"
#endif

namespace manipcd {
namespace {

using gpu::BatchHit;
using gpu::GpuChecker;

constexpr double kBand = 1e-5;  // metres: the stated float/double disagreement band

std::vector<Obb> worldBoxes(const RobotModel& robot, std::span<const double> q, double margin) {
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  std::vector<Obb> out;
  for (int l : robot.collisionLinks()) {
    Obb b = robot.links()[l].obb_L->transformed(X_WL[l]);
    b.half_extents.array() += margin;
    out.push_back(b);
  }
  return out;
}

int slotOf(const RobotModel& robot, int link) {
  const auto& cl = robot.collisionLinks();
  return static_cast<int>(std::find(cl.begin(), cl.end(), link) - cl.begin());
}

/// Signed slack of p to the box (>= 0 inside): min_k (h_k - |u_k|), in double.
double slack(const Obb& box, const Vec3& p_W) {
  const Vec3 u = box.X_FB.inverse() * p_W;
  return (box.half_extents - u.cwiseAbs()).minCoeff();
}

/// Position of a pair in the CPU checker's scan order (links, obstacles, then self pairs); an
/// empty pair (no collision) sorts last.
long long scanOrder(const RobotModel& robot, int num_obstacles, const PairHit& p) {
  if (p.link < 0) return std::numeric_limits<long long>::max();
  const long long boxes = static_cast<long long>(robot.collisionLinks().size());
  if (p.obstacle >= 0) return slotOf(robot, p.link) * static_cast<long long>(num_obstacles) + p.obstacle;
  const auto& I = robot.selfCollisionPairs();
  const auto it = std::find(I.begin(), I.end(), std::make_pair(p.link, p.other_link));
  return boxes * num_obstacles + (it - I.begin());
}

std::string pairText(const PairHit& p) {
  if (p.link < 0) return "free";
  return p.obstacle >= 0 ? "link " + std::to_string(p.link) + " / obstacle " + std::to_string(p.obstacle)
                         : "links " + std::to_string(p.link) + " / " + std::to_string(p.other_link);
}

struct FlipStats {
  int configs = 0, flips = 0, colliding = 0;
  double worst = 0.0;  // largest |CPU slack| among the explained flips
};

/// Explains one disagreement between the CPU's first pair `cpu` and the GPU's `gpu_hit`; returns
/// the |slack| that decided it, or fails the test when it lies outside the band.
double explainFlip(const RobotModel& robot, const Scene& scene, std::span<const double> q, double margin,
                   const PairHit& cpu, const BatchHit& gpu_hit, const std::string& where) {
  const std::vector<Obb> boxes = worldBoxes(robot, q, margin);
  const int nobs = static_cast<int>(scene.obstacles.size());
  const long long c = scanOrder(robot, nobs, cpu), g = scanOrder(robot, nobs, gpu_hit.pair);
  if (g < c) {
    // The GPU reports a collision earlier in the scan than the CPU: its sample (or box pair) must
    // be outside by at most the band in double.
    const PairHit& p = gpu_hit.pair;
    if (p.obstacle >= 0) {
      const PointsSoA& pts = scene.obstacles[p.obstacle].samples.points;
      EXPECT_GE(gpu_hit.point, 0) << where;
      EXPECT_LT(gpu_hit.point, static_cast<std::int64_t>(pts.size())) << where;
      if (gpu_hit.point < 0 || gpu_hit.point >= static_cast<std::int64_t>(pts.size())) return 1.0;
      const double s = slack(boxes[slotOf(robot, p.link)], pts[gpu_hit.point]);
      EXPECT_GE(s, -kBand) << where << ": GPU hit " << pairText(p) << " sample " << gpu_hit.point
                           << " is outside by " << -s << " m in double (CPU: " << pairText(cpu) << ")";
      return std::fabs(s);
    }
    const Obb& a = boxes[slotOf(robot, p.link)];
    const Obb& b = boxes[slotOf(robot, p.other_link)];
    EXPECT_TRUE(obbsOverlapSat(a, b, kBand)) << where << ": GPU self hit " << pairText(p)
                                             << " is separated by more than the band";
    // The gap itself, by bisection on the SAT tolerance.
    double lo = 0.0, hi = kBand;
    for (int it = 0; it < 40; ++it) (obbsOverlapSat(a, b, 0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    return hi;
  }
  // The CPU reports a collision the GPU missed: every sample inside in double must be within the
  // band of a face (or the boxes overlap by less than the band).
  if (cpu.obstacle >= 0) {
    const Obb& box = boxes[slotOf(robot, cpu.link)];
    const PointsSoA& pts = scene.obstacles[cpu.obstacle].samples.points;
    double deepest = -1.0;
    for (std::size_t i = 0; i < pts.size(); ++i) deepest = std::max(deepest, slack(box, pts[i]));
    EXPECT_LE(deepest, kBand) << where << ": GPU missed " << pairText(cpu) << " with a sample "
                              << deepest << " m inside (GPU: " << pairText(gpu_hit.pair) << ")";
    return std::fabs(deepest);
  }
  Obb a = boxes[slotOf(robot, cpu.link)], b = boxes[slotOf(robot, cpu.other_link)];
  a.half_extents.array() -= kBand;
  b.half_extents.array() -= kBand;
  EXPECT_FALSE(obbsOverlapSat(a, b)) << where << ": GPU missed self pair " << pairText(cpu)
                                     << " that overlaps by more than the band";
  // The overlap itself: the largest shrink of both boxes that still overlaps.
  double lo = 0.0, hi = kBand;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    Obb as = boxes[slotOf(robot, cpu.link)], bs = boxes[slotOf(robot, cpu.other_link)];
    as.half_extents.array() -= mid;
    bs.half_extents.array() -= mid;
    (obbsOverlapSat(as, bs) ? lo : hi) = mid;
  }
  return lo;
}

/// CPU verdicts of many configurations on all cores (Checker::check is thread-safe).
std::vector<Result> cpuResults(const Checker& cpu, const std::vector<double>& q, int dof, const Request& req) {
  const std::size_t n = q.size() / std::max(1, dof);
  std::vector<Result> out(n);
  const unsigned threads = std::max(1u, std::min(16u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (std::size_t i = t; i < n; i += threads)
        out[i] = cpu.check(std::span<const double>(&q[i * dof], dof), req);
    });
  for (auto& th : pool) th.join();
  return out;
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

/// Compares a batch's GPU answers with the CPU's, explaining each flip.
void compareBatch(const test::LoadedScenario& w, const Checker& cpu, const std::vector<double>& q,
                  const std::vector<std::uint8_t>& verdicts, const std::vector<BatchHit>* hits,
                  const Request& req, const std::string& what, FlipStats& st) {
  const int dof = w.robot.numDof();
  const std::vector<Result> ref = cpuResults(cpu, q, dof, req);
  st = FlipStats{};
  st.configs = static_cast<int>(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const std::string where = what + " config " + std::to_string(i);
    ASSERT_TRUE(verdicts[i] == 0 || verdicts[i] == 1) << where << ": verdict left unwritten (" << int(verdicts[i]) << ")";
    const PairHit cpu_pair = ref[i].pairs.empty() ? PairHit{} : ref[i].pairs.front();
    st.colliding += ref[i].colliding;
    bool flip = (verdicts[i] != 0) != ref[i].colliding;
    BatchHit gh;
    if (hits) {
      gh = (*hits)[i];
      ASSERT_EQ(gh.pair.link >= 0, verdicts[i] != 0) << where << ": hit and verdict disagree";
      flip = flip || gh.pair.link != cpu_pair.link || gh.pair.obstacle != cpu_pair.obstacle ||
             gh.pair.other_link != cpu_pair.other_link;
    }
    if (!flip) continue;
    ++st.flips;
    if (!hits) continue;  // verdict-only runs carry no pair; callers compare them with a hit run
    st.worst = std::max(st.worst, explainFlip(w.robot, w.scene, std::span<const double>(&q[i * dof], dof),
                                              req.margin, cpu_pair, gh, where));
  }
  std::cout << "[ flips    ] " << what << ": " << st.flips << " of " << st.configs << " configurations ("
            << st.colliding << " colliding on the CPU), largest |slack| " << st.worst << " m, band " << kBand
            << " m\n";
  ::testing::Test::RecordProperty("flips", st.flips);
}

// ---------------------------------------------------------------------------------------------
// Without a device.

TEST(GpuAvailability, ReportsAReasonOrADevice) {
  std::string why;
  const bool ok = gpu::gpuAvailable(&why);
  std::cout << "[ gpu      ] " << (ok ? gpu::gpuDescription() : why) << "\n";
  if (!ok) {
    EXPECT_FALSE(why.empty());
  }
}

TEST(GpuFallback, UnservedRequestsAndMissingDevicesGoToTheCpu) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const GpuChecker g(w.robot, w.scene);
  EXPECT_EQ(g.usesGpu(), gpu::gpuAvailable());
  EXPECT_FALSE(g.status().empty());
  test::Random rng(test::testSeed());
  // Requests the GPU paths do not serve (contacts in exact mode, the LP and link-points methods)
  // always come from the CPU checker, bit for bit.
  std::vector<Request> unserved(3);
  unserved[0].contacts = ContactMode::kPerPair;  // kExact, the default
  unserved[1].method = Method::kLp;
  unserved[2].method = Method::kLinkPoints;
  for (int i = 0; i < 50; ++i) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    for (const Request& req : unserved) {
      if (req.method != Method::kExact && i >= 10) continue;  // the LP costs ~1 ms a check
      test::expectSameResult(g.check(q, req), g.cpu().check(q, req),
                             "configuration " + std::to_string(i) + ", method " + methodName(req.method));
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(GpuChecker, RejectsMismatchedSizes) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const GpuChecker g(w.robot, w.scene);
  const int dof = w.robot.numDof();
  std::vector<double> q(2 * dof + 1, 0.0);
  std::vector<std::uint8_t> v(2);
  EXPECT_THROW(g.checkBatch(q, v), Error);
  q.resize(2 * dof);
  std::vector<BatchHit> hits(3);
  EXPECT_THROW(g.checkBatch(q, v, {}, hits), Error);
  Request bad;
  bad.margin = -1.0;
  EXPECT_THROW(g.checkBatch(q, v, bad), Error);
  EXPECT_THROW(g.check(std::vector<double>(dof + 1, 0.0)), Error);
  // B = 0 is valid and does nothing.
  EXPECT_NO_THROW(g.checkBatch(std::span<const double>{}, {}));
}

#if defined(MANIPCD_HAVE_CUDA)
// The device's math, run on the CPU: the flattened chain must reproduce forwardKinematics and the
// world boxes, and the SAT must agree with obbsOverlapSat away from touching.
TEST(GpuChainMath, FlattenedChainMatchesForwardKinematics) {
  for (const char* name : {"scene1", "scene2", "scene3"}) {
    const test::LoadedScenario& w = test::loadBuiltinScenario(name);
    const gpu::detail::ChainModel m = gpu::detail::flattenRobot(w.robot);
    ASSERT_EQ(m.num_boxes, static_cast<int>(w.robot.collisionLinks().size()));
    ASSERT_EQ(m.num_pairs, static_cast<int>(w.robot.selfCollisionPairs().size()));
    test::Random rng(test::testSeed());
    for (int n = 0; n < 200; ++n) {
      const std::vector<double> q = test::randomConfiguration(w.robot, rng);
      const std::vector<Obb> ref = worldBoxes(w.robot, q, 0.01);
      gpu::detail::Pose X_WL[gpu::detail::kMaxLinks], X_split[gpu::detail::kMaxLinks];
      gpu::detail::forwardChain(m, q.data(), X_WL);
      // The warp's split form (local transforms in parallel, then the chain) is the same FK.
      for (int i = 0; i < m.num_steps; ++i) X_split[i] = gpu::detail::localStepPose(m, i, q.data());
      gpu::detail::chainLocalPoses(m, X_split);
      for (int i = 0; i < m.num_steps; ++i)
        for (int k = 0; k < 9; ++k) ASSERT_NEAR(X_split[i].R[k], X_WL[i].R[k], 1e-14);
      for (int b = 0; b < m.num_boxes; ++b) {
        const raw::BoxW<double> box = gpu::detail::worldBox(m, b, X_WL[m.box_link[b]], 0.01);
        const Vec3 c = ref[b].X_FB.translation();
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(box.c[k], c[k], 1e-12);
          EXPECT_NEAR(box.h[k], ref[b].half_extents[k], 1e-15);
          for (int j = 0; j < 3; ++j) EXPECT_NEAR(box.axis[k][j], ref[b].X_FB.linear()(j, k), 1e-12);
        }
      }
    }
  }
}

TEST(GpuChainMath, SeparatingAxesAgreeWithObbSat) {
  test::Random rng(test::testSeed());
  int overlapping = 0;
  for (int n = 0; n < 5000; ++n) {
    const Obb a = rng.obb(0.3, 0.02, 0.2), b = rng.obb(0.3, 0.02, 0.2);
    auto raw = [](const Obb& o) {
      raw::BoxW<double> r;
      for (int k = 0; k < 3; ++k) {
        r.c[k] = o.X_FB.translation()[k];
        r.h[k] = o.half_extents[k];
        for (int j = 0; j < 3; ++j) r.axis[k][j] = o.X_FB.linear()(j, k);
      }
      return r;
    };
    const bool mine = gpu::detail::boxesOverlap(raw(a), raw(b), 0.0);
    overlapping += mine;
    if (mine != obbsOverlapSat(a, b)) {
      // Only boxes within the band of touching may differ.
      Obb as = a, bs = b;
      as.half_extents.array() -= kBand;
      bs.half_extents.array() -= kBand;
      EXPECT_TRUE(obbsOverlapSat(a, b, kBand) && !obbsOverlapSat(as, bs)) << "case " << n;
    }
  }
  EXPECT_GT(overlapping, 100);
}

TEST(GpuDeviceModel, ScenePointsArePaddedAndBounded) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const int tile = 2048, warp = 256;
  const gpu::detail::HostPoints h = gpu::detail::flattenScene(w.scene, tile, warp);
  ASSERT_EQ(h.num_points, static_cast<int>(w.scene.numPoints()));
  ASSERT_EQ(h.x.size(), static_cast<std::size_t>(h.num_tiles) * tile);
  ASSERT_EQ(h.obstacle_begin.size(), w.scene.obstacles.size() + 1);
  for (std::size_t i = h.num_points; i < h.x.size(); ++i) ASSERT_TRUE(std::isnan(h.x[i]));
  for (int i = 0; i < h.num_points; ++i) {
    const float* wb = &h.warp_bounds[6 * (i / warp)];
    ASSERT_TRUE(h.x[i] >= wb[0] && h.x[i] <= wb[3] && h.y[i] >= wb[1] && h.y[i] <= wb[4] &&
                h.z[i] >= wb[2] && h.z[i] <= wb[5]);
  }
}

// The flattening's bounds are the exact ones (the culls skip a warp or an obstacle by them, so
// one too small would miss points): every warp's and obstacle's against a plain loop over its
// float points, on obstacles of random sizes around the warp size (empty, shorter than a warp,
// sharing warps with their neighbours), the points and the padding as they should be.
TEST(GpuDeviceModel, BoundsAreExactForObstaclesOfEverySize) {
  test::Random rng(test::testSeed());
  const int tile = 2048, warp = 256;
  for (int round = 0; round < 20; ++round) {
    Scene scene;
    const int count = rng.uniformInt(1, 12);
    for (int o = 0; o < count; ++o) {
      Obstacle ob;
      ob.name = "o" + std::to_string(o);
      const int kind = rng.uniformInt(0, 3);
      const int n = kind == 0 ? 0 : kind == 1 ? rng.uniformInt(1, warp + 1) : rng.uniformInt(1, 5000);
      for (int i = 0; i < n; ++i) ob.samples.points.push_back(rng.vec3(-3.0, 3.0) + Vec3(o, -o, 0.5 * o));
      scene.obstacles.push_back(std::move(ob));
    }
    const gpu::detail::HostPoints h = gpu::detail::flattenScene(scene, tile, warp);
    const std::vector<float>* axis[3] = {&h.x, &h.y, &h.z};
    auto exact = [&](int b, int e, int j, bool hi) {
      float v = hi ? -INFINITY : INFINITY;
      for (int k = b; k < e; ++k) v = hi ? std::max(v, (*axis[j])[k]) : std::min(v, (*axis[j])[k]);
      return v;
    };
    int i = 0;
    for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
      const PointsSoA& p = scene.obstacles[o].samples.points;
      ASSERT_EQ(h.obstacle_begin[o], i);
      for (std::size_t k = 0; k < p.size(); ++k, ++i)
        ASSERT_TRUE(h.x[i] == static_cast<float>(p.x[k]) && h.y[i] == static_cast<float>(p.y[k]) &&
                    h.z[i] == static_cast<float>(p.z[k]));
      for (int j = 0; j < 3; ++j) {
        const int b = h.obstacle_begin[o], e = h.obstacle_begin[o + 1];
        EXPECT_EQ(h.obstacle_bounds[6 * o + j], exact(b, e, j, false)) << "round " << round << " obstacle " << o;
        EXPECT_EQ(h.obstacle_bounds[6 * o + 3 + j], exact(b, e, j, true)) << "round " << round << " obstacle " << o;
      }
    }
    ASSERT_EQ(h.num_points, i);
    for (std::size_t k = static_cast<std::size_t>(i); k < h.x.size(); ++k) ASSERT_TRUE(std::isnan(h.z[k]));
    for (std::size_t w = 0; w < h.warp_bounds.size() / 6; ++w) {
      const int b = static_cast<int>(w) * warp, e = std::min(i, b + warp);
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(h.warp_bounds[6 * w + j], exact(b, e, j, false)) << "round " << round << " warp " << w;
        EXPECT_EQ(h.warp_bounds[6 * w + 3 + j], exact(b, e, j, true)) << "round " << round << " warp " << w;
      }
    }
    if (HasFailure()) return;
  }
}
#endif

// ---------------------------------------------------------------------------------------------
// On the device.

struct BatchCase {
  const char* scene;
  std::size_t batch;
};

class GpuBatch : public ::testing::TestWithParam<BatchCase> {};

TEST_P(GpuBatch, MatchesCpuChecker) {
  SKIP_WITHOUT_GPU();
  const BatchCase bc = GetParam();
  const test::LoadedScenario& w = test::loadBuiltinScenario(bc.scene);
  const Checker cpu(w.robot, w.scene);
  const GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  const std::vector<double> q = randomRows(w.robot, rng, bc.batch);
  Request req;
  req.method = Method::kPoints;
  // Poisoned outputs: a result the kernel does not write fails below.
  std::vector<std::uint8_t> verdicts(bc.batch, 0xab);
  std::vector<BatchHit> hits(bc.batch, BatchHit{{-7, -7, -7}, -7});
  g.checkBatch(q, verdicts, req, hits);
  for (std::size_t i = 0; i < bc.batch; ++i) {
    ASSERT_NE(hits[i].pair.link, -7) << "first hit " << i << " left unwritten";
    ASSERT_NE(verdicts[i], 0xab) << "verdict " << i << " left unwritten";
  }
  const std::string what = std::string(bc.scene) + " B=" + std::to_string(bc.batch) + " first hit";
  FlipStats st;
  compareBatch(w, cpu, q, verdicts, &hits, req, what, st);
  // Flips are rare events at the band's scale; many would mean a real bug hiding in the band.
  EXPECT_LE(st.flips, std::max<int>(2, st.configs / 1000)) << what;

  // Verdict only (the kernel may stop a configuration at any pair): same verdicts as with hits.
  std::vector<std::uint8_t> v2(bc.batch, 0xab);
  g.checkBatch(q, v2, req);
  for (std::size_t i = 0; i < bc.batch; ++i) ASSERT_EQ(v2[i], verdicts[i]) << "config " << i;
}

std::string batchName(const ::testing::TestParamInfo<BatchCase>& info) {
  return std::string(info.param.scene) + "_B" + std::to_string(info.param.batch);
}

std::vector<BatchCase> batchCases() {
  std::vector<BatchCase> c;
  for (const char* s : {"scene1", "scene2", "scene3"})
    for (std::size_t b : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{32}, std::size_t{33},
                          std::size_t{100000}})
      c.push_back({s, b});
  return c;
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuBatch, ::testing::ValuesIn(batchCases()), batchName);

class GpuSingle : public ::testing::TestWithParam<const char*> {};

TEST_P(GpuSingle, CheckMatchesCpuChecker) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker cpu(w.robot, w.scene);
  const GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  int flips = 0;
  for (int n = 0; n < 300; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    Request req;
    req.method = Method::kPoints;
    req.self_collision = (n % 3) != 0;
    req.margin = (n % 5 == 0) ? 0.02 : 0.0;
    const Result a = g.check(q, req), b = cpu.check(q, req);
    ASSERT_LE(a.pairs.size(), 1u);
    ASSERT_EQ(a.colliding, !a.pairs.empty());
    const PairHit pa = a.pairs.empty() ? PairHit{} : a.pairs[0];
    const PairHit pb = b.pairs.empty() ? PairHit{} : b.pairs[0];
    if (a.colliding == b.colliding && pa.link == pb.link && pa.obstacle == pb.obstacle &&
        pa.other_link == pb.other_link)
      continue;
    ++flips;
    // check() carries no sample index: explain through a one-configuration batch.
    std::vector<std::uint8_t> v(1);
    std::vector<BatchHit> h(1);
    g.checkBatch(q, v, req, h);
    explainFlip(w.robot, w.scene, q, req.margin, pb, h[0], std::string(GetParam()) + " config " + std::to_string(n));
  }
  std::cout << "[ flips    ] " << GetParam() << " check(): " << flips << " of 300\n";
  EXPECT_LE(flips, 2);
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuSingle, ::testing::Values("scene1", "scene2", "scene3"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

TEST(GpuOptions, MarginSelfCollisionAndCullingFollowTheCpu) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const Checker cpu(w.robot, w.scene);
  GpuChecker g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  const std::size_t n = 4096;
  const std::vector<double> q = randomRows(w.robot, rng, n);
  for (int variant = 0; variant < 3; ++variant) {
    Request req;
    req.method = Method::kPoints;
    if (variant == 1) req.margin = 0.03;
    if (variant == 2) req.self_collision = false;
    std::vector<std::uint8_t> v(n, 0xab), v_brute(n, 0xab);
    std::vector<BatchHit> h(n), h_brute(n);
    g.setCulling(true);
    g.checkBatch(q, v, req, h);
    g.setCulling(false);
    g.checkBatch(q, v_brute, req, h_brute);
    // Culling only skips work: the answers are identical, bit for bit.
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(v[i], v_brute[i]) << "variant " << variant << " config " << i;
      ASSERT_EQ(h[i].pair.link, h_brute[i].pair.link);
      ASSERT_EQ(h[i].pair.obstacle, h_brute[i].pair.obstacle);
      ASSERT_EQ(h[i].point, h_brute[i].point);
    }
    FlipStats st;
    compareBatch(w, cpu, q, v, &h, req, "scene2 options variant " + std::to_string(variant), st);
    EXPECT_LE(st.flips, 4);
  }
}

}  // namespace
}  // namespace manipcd
