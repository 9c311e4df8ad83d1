// The GPU's contact and certified paths: the device filters samples conservatively, the CPU's own
// code decides. So, unlike the float verdict kernel, these must equal the CPU checker exactly
// (pairs, every contact field), and the tests compare with ==, no band. These paths serve method
// kPoints (certified or not); every request names it, since kExact is Request's default.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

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
