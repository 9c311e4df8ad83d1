// Batched GPU distances against the CPU DistanceQuery (double) on seeded random configurations of
// all three scenes, batch sizes 0, 1, 31, 32, 33 and a large one, outputs poisoned before each
// run. Float on the device: each GPU distance must lie within kBand of the CPU's, and the sample
// it names, measured in double, must be within kBand of the CPU's minimum (near-ties may pick
// another sample).
#include "gpu_skip.h"
#include "manipcd/gpu/gpu_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "manipcd/collision/distance.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

using gpu::GpuDistance;
using gpu::LinkSampleDistance;

constexpr double kBand = 1e-5;  // metres: the stated float/double band

const LinkSampleDistance kPoison{std::numeric_limits<float>::quiet_NaN(), -7, -7};

std::vector<double> randomBatch(const RobotModel& robot, test::Random& rng, std::size_t n) {
  std::vector<double> q;
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double> row = test::randomConfiguration(robot, rng);
    q.insert(q.end(), row.begin(), row.end());
  }
  return q;
}

struct Stats {
  std::size_t entries = 0, other_witness = 0;
  std::size_t negative = 0;  ///< entries whose CPU distance is < 0 (the box contains samples)
  double worst = 0.0;
};

// Every entry against the CPU query; the band rule above.
void compareWithCpu(const GpuDistance& g, const test::LoadedScenario& w, std::span<const double> q,
                    std::span<const LinkSampleDistance> out, double margin, const std::string& where,
                    Stats& st) {
  const std::size_t dof = static_cast<std::size_t>(w.robot.numDof());
  const std::size_t S = static_cast<std::size_t>(g.numBoxes());
  ASSERT_EQ(out.size() * dof, q.size() * S);
  DistanceRequest req;
  req.margin = margin;
  req.self_collision = false;
  for (std::size_t i = 0; i < out.size() / S; ++i) {
    const std::span<const double> qi = q.subspan(i * dof, dof);
    const DistanceResult r = g.cpu().compute(qi, req);
    const std::vector<Obb> boxes = g.cpu().linkBoxes(qi, margin);
    for (std::size_t s = 0; s < S; ++s) {
      const LinkSampleDistance& d = out[i * S + s];
      const SampleDistance& c = r.per_link[s];
      const std::string at = where + " config " + std::to_string(i) + " box " + std::to_string(s);
      ASSERT_FALSE(std::isnan(d.distance)) << at << ": entry left poisoned";
      ASSERT_GE(d.obstacle, 0) << at;
      ASSERT_LT(d.obstacle, static_cast<int>(w.scene.obstacles.size())) << at;
      const PointsSoA& pts = w.scene.obstacles[d.obstacle].samples.points;
      ASSERT_GE(d.point, 0) << at;
      ASSERT_LT(static_cast<std::size_t>(d.point), pts.size()) << at;
      EXPECT_NEAR(d.distance, c.distance, kBand) << at;
      const double witness = pointBoxSignedDistance(boxes[s], pts[static_cast<std::size_t>(d.point)]);
      EXPECT_NEAR(witness, c.distance, kBand) << at << ": GPU witness sample " << d.point;
      if (d.obstacle != c.obstacle || d.point != c.point) ++st.other_witness;
      st.negative += c.distance < 0.0;
      st.worst = std::max(st.worst, std::fabs(d.distance - c.distance));
      ++st.entries;
    }
  }
}

class GpuDistanceOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(GpuDistanceOnScene, MatchesCpuForEveryBatchSize) {
  SKIP_WITHOUT_GPU();
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const GpuDistance g(w.robot, w.scene);
  ASSERT_TRUE(g.usesGpu()) << g.status();
  test::Random rng(test::testSeed());
  const std::size_t S = static_cast<std::size_t>(g.numBoxes());
  Stats st;
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{32},
                              std::size_t{33}, std::size_t{2053}}) {
    for (const double margin : {0.0, 0.02}) {
      const std::vector<double> q = randomBatch(w.robot, rng, n);
      std::vector<LinkSampleDistance> out(n * S + 1, kPoison);  // one guard entry past the end
      g.computeBatch(q, std::span(out).first(n * S), margin);
      EXPECT_TRUE(std::isnan(out.back().distance) && out.back().obstacle == -7) << "wrote past the end";
      compareWithCpu(g, w, q, std::span(out).first(n * S), margin,
                     std::string(GetParam()) + " B=" + std::to_string(n) + " margin " + std::to_string(margin), st);
      // The same batch again: the same answers (keys are reset between launches).
      std::vector<LinkSampleDistance> again(n * S, kPoison);
      g.computeBatch(q, again, margin);
      for (std::size_t i = 0; i < again.size(); ++i) {
        EXPECT_EQ(again[i].distance, out[i].distance) << i;
        EXPECT_EQ(again[i].point, out[i].point) << i;
      }
    }
  }
  EXPECT_TRUE(g.usesGpu()) << "fell back to the CPU mid-test: " << g.status();
  std::cout << "[ measured ] " << GetParam() << ": " << st.entries << " entries, max |gpu - cpu| = " << st.worst
            << " m, other witness sample on " << st.other_witness << "\n";
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuDistanceOnScene, ::testing::Values("scene1", "scene2", "scene3"));

TEST(GpuDistance, ConfigurationsAtTheirLimitsAndDeepInside) {
  SKIP_WITHOUT_GPU();
  // Joint limits (the reach extremes) and a configuration list that puts links inside obstacles:
  // negative distances must agree as well.
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const GpuDistance g(w.robot, w.scene);
  std::vector<double> q;
  std::size_t n = 0;
  for (int corner = 0; corner < 64; ++corner, ++n)
    for (int j = 0; j < w.robot.numDof(); ++j) {
      const Joint& J = w.robot.joints()[w.robot.dofJoints()[j]];
      const double v = (corner >> (j % 6)) & 1 ? J.upper : J.lower;
      q.push_back(std::isfinite(v) ? v : 0.0);  // continuous joints have no limit
    }
  // Deep inside: random configurations where some link box holds samples 1 cm or more inside
  // (by the CPU query).
  test::Random rng(test::testSeed());
  DistanceRequest req;
  req.self_collision = false;
  std::size_t deep = 0;
  for (int tries = 0; tries < 20000 && deep < 32; ++tries) {
    const std::vector<double> qi = test::randomConfiguration(w.robot, rng);
    const DistanceResult r = g.cpu().compute(qi, req);
    if (std::none_of(r.per_link.begin(), r.per_link.end(),
                     [](const SampleDistance& d) { return d.distance < -0.01; }))
      continue;
    q.insert(q.end(), qi.begin(), qi.end());
    ++n, ++deep;
  }
  ASSERT_EQ(deep, 32u) << "too few configurations deep inside an obstacle";
  std::vector<LinkSampleDistance> out(n * g.numBoxes(), kPoison);
  g.computeBatch(q, out, 0.0);
  Stats st;
  compareWithCpu(g, w, q, out, 0.0, "limits and deep inside", st);
  EXPECT_GE(st.negative, deep) << "every deep configuration has a negative distance";
  std::cout << "[ measured ] limits and deep inside: " << st.negative << " negative entries, max |gpu - cpu| = "
            << st.worst << " m\n";
}

// Runs everywhere: without a device the object falls back to the CPU query and must say so.
TEST(GpuDistance, FallbackAnswersWithTheCpuQuery) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const GpuDistance g(w.robot, w.scene);
  EXPECT_EQ(g.numBoxes(), static_cast<int>(w.robot.collisionLinks().size()));
  test::Random rng(test::testSeed());
  const std::vector<double> q = randomBatch(w.robot, rng, 5);
  std::vector<LinkSampleDistance> out(5 * g.numBoxes(), kPoison);
  g.computeBatch(q, out, 0.01);
  if (!g.usesGpu()) {
    EXPECT_FALSE(g.status().empty());
    DistanceRequest req;
    req.margin = 0.01;
    for (std::size_t i = 0; i < 5; ++i) {
      const DistanceResult r = g.cpu().compute(std::span(q).subspan(i * w.robot.numDof(), w.robot.numDof()), req);
      for (std::size_t s = 0; s < r.per_link.size(); ++s) {
        const LinkSampleDistance& d = out[i * g.numBoxes() + s];
        EXPECT_EQ(d.distance, static_cast<float>(r.per_link[s].distance));
        EXPECT_EQ(d.obstacle, r.per_link[s].obstacle);
        EXPECT_EQ(d.point, r.per_link[s].point);
      }
    }
  } else {
    Stats st;
    compareWithCpu(g, w, q, out, 0.01, "fallback test on a GPU", st);
  }
  // Bad sizes and margins are errors on either path.
  std::vector<LinkSampleDistance> wrong(3);
  EXPECT_THROW(g.computeBatch(q, wrong, 0.0), Error);
  EXPECT_THROW(g.computeBatch(q, out, -1.0), Error);
  EXPECT_THROW(g.computeBatch(q, out, std::nan("")), Error);
  g.computeBatch({}, {}, 0.0);  // B = 0 does nothing
}

}  // namespace
}  // namespace manipcd
