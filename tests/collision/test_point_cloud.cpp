// Point-cloud obstacles (issue 15): the points (or balls of radius r) are the geometry, so every
// mode's verdict must equal a brute-force loop over all points; after updatePointCloud the
// checker must equal one freshly built from the same cloud. Fresh seeds each run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "collision/candidate_check.h"
#include "collision/narrow_phase/obstacle_shape.h"
#include "collision/point_index.h"
#include "manipcd/collision/checker.h"
#include "manipcd/collision/distance.h"
#include "manipcd/core/error.h"
#include "scene/point_cloud.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

// A cloud in front of the robot, clear of its base: a "table top" slab, a few dense clumps and
// scattered points, n in all.
PointsSoA randomCloud(test::Random& rng, int n) {
  PointsSoA p;
  Vec3 clump[3];
  for (Vec3& c : clump) c = Vec3(rng.uniform(0.25, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(0.15, 0.6));
  for (int i = 0; i < n; ++i) {
    Vec3 v;
    if (i % 10 == 0)
      v = Vec3(rng.uniform(0.3, 0.7), rng.uniform(-0.6, 0.6), rng.uniform(0.0, 0.8));
    else if (i % 2 == 0)
      v = Vec3(rng.uniform(0.3, 0.65), rng.uniform(-0.4, 0.4), rng.uniform(0.2, 0.22));
    else
      v = clump[rng.uniformInt(0, 2)] + rng.vec3(-0.04, 0.04);
    p.push_back(v);
  }
  return p;
}

Scene withCloud(const Scene& base, PointsSoA cloud, double radius, bool keep_others) {
  Scene s = base;
  if (!keep_others) s.obstacles.clear();
  s.obstacles.push_back(makePointCloudObstacle("scan", std::move(cloud), radius));
  return s;
}

// Brute force: does link slot li's box (grown by margin) meet any ball of the cloud?
bool bruteHits(const raw::BoxW<double>& box, double margin, const PointsSoA& p, double r) {
  raw::BoxW<double> b = box;
  for (double& h : b.h) h += margin;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (r == 0.0) {
      if (raw::pointInBox(b, p.x[i], p.y[i], p.z[i])) return true;
      continue;
    }
    double u[3];
    raw::toBoxFrame(b, p.x[i], p.y[i], p.z[i], u);
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double e = std::fabs(u[k]) - b.h[k];
      if (e > 0) d2 += e * e;
    }
    if (d2 <= r * r) return true;
  }
  return false;
}

std::set<std::pair<int, int>> pairsOf(const Result& r) {
  std::set<std::pair<int, int>> s;
  for (const PairHit& p : r.pairs)
    if (p.obstacle >= 0) s.insert({p.link, p.obstacle});
  return s;
}

void expectSame(const Result& a, const Result& b, const std::string& what) {
  ASSERT_EQ(a.colliding, b.colliding) << what;
  ASSERT_EQ(a.pairs.size(), b.pairs.size()) << what;
  for (std::size_t i = 0; i < a.pairs.size(); ++i) {
    EXPECT_EQ(a.pairs[i].link, b.pairs[i].link) << what;
    EXPECT_EQ(a.pairs[i].obstacle, b.pairs[i].obstacle) << what;
    EXPECT_EQ(a.pairs[i].other_link, b.pairs[i].other_link) << what;
  }
  ASSERT_EQ(a.contacts.size(), b.contacts.size()) << what;
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_EQ(a.contacts[i].point, b.contacts[i].point) << what;
    EXPECT_EQ(a.contacts[i].p_W, b.contacts[i].p_W) << what;
    EXPECT_EQ(a.contacts[i].normal_W, b.contacts[i].normal_W) << what;
    EXPECT_EQ(a.contacts[i].depth, b.contacts[i].depth) << what;
  }
}

// Every mode, indexed or not, on a cloud-only scene: the set of colliding (link, cloud) pairs
// equals the brute-force loop, and the verdicts of exact, points and certified agree.
void checkAgainstBruteForce(const Checker& checker, const std::vector<double>& q, double margin,
                            const std::string& what, int* hits) {
  const Scene& scene = checker.scene();
  const int cloud = static_cast<int>(scene.obstacles.size()) - 1;
  const Obstacle& o = scene.obstacles.back();
  std::vector<raw::BoxW<double>> boxes;
  detail::CandidateAccess::rawBoxes(checker, q, boxes);
  std::set<std::pair<int, int>> expect;
  for (std::size_t li = 0; li < boxes.size(); ++li)
    if (bruteHits(boxes[li], margin, o.samples.points, *o.cloud_radius))
      expect.insert({checker.robot().collisionLinks()[li], cloud});
  *hits += !expect.empty();
  for (Method method : {Method::kExact, Method::kPoints})
    for (bool certified : {false, true}) {
      if (certified && method != Method::kPoints) continue;
      for (bool use_index : {true, false}) {
        Request req;
        req.method = method;
        req.certified = certified;
        req.use_index = use_index;
        req.margin = margin;
        req.self_collision = false;
        req.contacts = ContactMode::kPerPair;
        std::set<std::pair<int, int>> got;
        for (const auto& pr : pairsOf(checker.check(q, req)))
          if (pr.second == cloud) got.insert(pr);
        ASSERT_EQ(got, expect) << what << " " << methodName(method) << (certified ? " certified" : "")
                               << (use_index ? " indexed" : " naive");
        req.contacts = ContactMode::kNone;
        if (static_cast<int>(scene.obstacles.size()) == 1) {
          ASSERT_EQ(checker.check(q, req).colliding, !expect.empty()) << what;
        }
      }
    }
}

TEST(PointCloud, EveryModeEqualsBruteForce) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  for (double radius : {0.0, 0.004, 0.03}) {
    const Checker checker(w.robot, withCloud(w.scene, randomCloud(rng, 3000), radius, false));
    int hits = 0;
    for (int n = 0; n < 1500; ++n) {
      const double margin = n % 4 == 0 ? 0.01 : 0.0;
      checkAgainstBruteForce(checker, test::randomConfiguration(w.robot, rng), margin,
                             "radius " + std::to_string(radius) + " config " + std::to_string(n),
                             &hits);
      if (HasFatalFailure()) return;
    }
    std::printf("radius %g: %d of 1500 configurations meet the cloud\n", radius, hits);
    // Both verdicts well represented, or the comparison proves little.
    EXPECT_GT(hits, 75) << radius;
    EXPECT_LT(hits, 1425) << radius;
  }
}

// After each update (grown, shrunk, moved, empty, back) every request equals a Checker built
// from the scene with that cloud, contacts included, and the cloud pairs equal brute force.
TEST(PointCloud, UpdateEqualsFreshCheckerAndBruteForce) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  for (double radius : {0.0, 0.01}) {
    Checker updated(w.robot, withCloud(w.scene, randomCloud(rng, 500), radius, true));
    const int cloud = static_cast<int>(updated.scene().obstacles.size()) - 1;
    for (int frame = 0; frame < 6; ++frame) {
      const int n = frame == 3 ? 0 : rng.uniformInt(1, 20000);
      PointsSoA pts = randomCloud(rng, n);
      if (frame == 4)  // moved far from the first frame's bounds: the slack must follow
        for (double& x : pts.x) x += 50.0;
      if (frame % 2) {  // moved in: the caller gets back an empty PointsSoA
        PointsSoA moved = pts;
        updated.updatePointCloud(cloud, std::move(moved));
        EXPECT_TRUE(moved.x.empty() && moved.y.empty() && moved.z.empty()) << "frame " << frame;
      } else {
        updated.updatePointCloud(cloud, pts);
      }
      const Checker fresh(w.robot, withCloud(w.scene, pts, radius, true));
      ASSERT_EQ(updated.scene().obstacles.back().samples.points.size(), pts.size());
      int hits = 0;
      for (int k = 0; k < 400; ++k) {
        const std::vector<double> q = test::randomConfiguration(w.robot, rng);
        for (Method method : {Method::kExact, Method::kPoints})
          for (ContactMode mode : {ContactMode::kNone, ContactMode::kPerPair, ContactMode::kAll}) {
            Request req;
            req.method = method;
            req.contacts = mode;
            req.margin = k % 3 == 0 ? 0.02 : 0.0;
            expectSame(updated.check(q, req), fresh.check(q, req),
                       "frame " + std::to_string(frame) + " config " + std::to_string(k));
            if (HasFatalFailure()) return;
          }
        std::vector<raw::BoxW<double>> boxes;
        detail::CandidateAccess::rawBoxes(updated, q, boxes);
        Request req;
        req.contacts = ContactMode::kPerPair;
        req.self_collision = false;
        const auto got = pairsOf(updated.check(q, req));
        for (std::size_t li = 0; li < boxes.size(); ++li) {
          const bool brute = bruteHits(boxes[li], 0.0, pts, radius);
          hits += brute;
          ASSERT_EQ(got.count({updated.robot().collisionLinks()[li], cloud}) == 1, brute)
              << "frame " << frame << " config " << k << " slot " << li;
        }
      }
      if (n > 5000 && frame != 4) {
        EXPECT_GT(hits, 0) << "frame " << frame;
      }
    }
  }
}

TEST(PointCloud, MethodsWithoutASolidRefuseACloud) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  test::Random rng(test::testSeed());
  const Checker checker(w.robot, withCloud(w.scene, randomCloud(rng, 100), 0.0, true));
  EXPECT_TRUE(checker.hasPointCloud());
  const std::vector<double> q = test::randomConfiguration(w.robot, rng);
  for (Method m : {Method::kLp, Method::kLinkPoints}) {
    Request req;
    req.method = m;
    try {
      checker.check(q, req);
      ADD_FAILURE() << methodName(m) << " accepted a point cloud";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("obstacle 'scan' is a point cloud"), std::string::npos)
          << e.what();
    }
  }
}

TEST(PointCloud, UpdateRejectsBadInputAndKeepsTheOldCloud) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  test::Random rng(test::testSeed());
  const PointsSoA first = randomCloud(rng, 2000);
  Checker checker(w.robot, withCloud(w.scene, first, 0.0, true));
  const int cloud = static_cast<int>(checker.scene().obstacles.size()) - 1;
  std::vector<std::vector<double>> qs;
  std::vector<bool> before;
  for (int k = 0; k < 200; ++k) {
    qs.push_back(test::randomConfiguration(w.robot, rng));
    before.push_back(checker.check(qs.back()).colliding);
  }
  auto expectError = [&](int obstacle, PointsSoA p, const std::string& needle) {
    try {
      checker.updatePointCloud(obstacle, std::move(p));
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  PointsSoA nan = first;
  nan.y[17] = std::nan("");
  expectError(cloud, nan, "point 17 of the point cloud is not finite");
  PointsSoA inf = first;
  inf.z[3] = INFINITY;
  expectError(cloud, inf, "point 3 of the point cloud is not finite");
  PointsSoA far = first;
  far.x[5] = 2e6;
  expectError(cloud, far, "lies beyond");
  expectError(0, first, "is not a point cloud");
  expectError(cloud + 1, first, "no obstacle");
  PointsSoA ragged = first;
  ragged.z.pop_back();
  expectError(cloud, ragged, "differ in length");
  PointsSoA huge;
  huge.x.assign(kMaxScenePoints + 1, 0.5);
  huge.y = huge.x;
  huge.z = huge.x;
  expectError(cloud, huge, "above the limit");
  // Copied in (const&), a bad frame is found while it overwrites the old cloud, which must then
  // come back exactly: frames longer and shorter than it, bad at the end, the start and between.
  auto expectErrorCopied = [&](const PointsSoA& p, const std::string& needle) {
    try {
      checker.updatePointCloud(cloud, p);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    const PointsSoA& kept = checker.scene().obstacles.back().samples.points;
    EXPECT_TRUE(kept.x == first.x && kept.y == first.y && kept.z == first.z) << needle;
  };
  PointsSoA longer = randomCloud(rng, 3001);
  longer.z[3000] = std::nan("");
  expectErrorCopied(longer, "point 3000 of the point cloud is not finite");
  PointsSoA shorter = randomCloud(rng, 500);
  shorter.x[0] = -INFINITY;
  expectErrorCopied(shorter, "point 0 of the point cloud is not finite");
  PointsSoA beyond = randomCloud(rng, 2000);
  beyond.y[1234] = -1.5e6;
  expectErrorCopied(beyond, "point 1234 of the point cloud lies beyond");
  expectErrorCopied(nan, "point 17 of the point cloud is not finite");
  for (std::size_t k = 0; k < qs.size(); ++k) ASSERT_EQ(checker.check(qs[k]).colliding, before[k]);
  // And the index still answers as before for the restored cloud when it is passed back.
  checker.updatePointCloud(cloud, checker.scene().obstacles.back().samples.points);
  for (std::size_t k = 0; k < qs.size(); ++k) ASSERT_EQ(checker.check(qs[k]).colliding, before[k]);
}

// GpuChecker replaces a cloud and defers its rebuild (CandidateAccess): a bad frame copied in
// after that must leave the replaced cloud, which the index does not hold yet, and the later
// rebuild must then equal a fresh checker of it.
TEST(PointCloud, BadFrameAfterADeferredRebuildKeepsTheReplacedCloud) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  Checker checker(w.robot, withCloud(w.scene, randomCloud(rng, 2000), 0.0, true));
  const int cloud = static_cast<int>(checker.scene().obstacles.size()) - 1;
  const PointsSoA replaced = randomCloud(rng, 3000);
  (void)detail::CandidateAccess::replaceCloudPoints(checker, cloud, replaced);
  PointsSoA bad = randomCloud(rng, 2500);
  bad.x[2499] = std::nan("");
  EXPECT_THROW(checker.updatePointCloud(cloud, bad), Error);
  const PointsSoA& kept = checker.scene().obstacles.back().samples.points;
  ASSERT_TRUE(kept.x == replaced.x && kept.y == replaced.y && kept.z == replaced.z);
  detail::CandidateAccess::rebuildPendingClouds(checker);
  const Checker fresh(w.robot, withCloud(w.scene, replaced, 0.0, true));
  for (int k = 0; k < 300; ++k) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    ASSERT_EQ(checker.check(q).colliding, fresh.check(q).colliding) << "config " << k;
  }
  // Rebuilt, the index gives the cloud back again after a bad frame.
  EXPECT_THROW(checker.updatePointCloud(cloud, bad), Error);
  ASSERT_TRUE(kept.x == replaced.x && kept.y == replaced.y && kept.z == replaced.z);
}

// The grid-built tree on degenerate clouds (one point repeated, flat, on a line) and random
// ones: the leaves reached hold every point within the grown box.
TEST(PointCloud, GridTreeLeavesHoldEveryPointNearTheBox) {
  test::Random rng(test::testSeed());
  for (int shape = 0; shape < 4; ++shape) {
    PointsSoA p;
    for (int i = 0; i < 4000; ++i) {
      Vec3 v = rng.vec3(-0.3, 0.3);
      if (shape == 0) v = Vec3(0.1, 0.2, 0.3);
      if (shape == 1) v.z() = 0.25;
      if (shape == 2) v = Vec3(v.x(), 0.0, 0.0);
      p.push_back(v);
    }
    Scene scene;
    const double radius = shape == 3 ? 0.02 : 0.0;
    scene.obstacles.push_back(makePointCloudObstacle("c", p, radius));
    const PointIndex index(scene);
    for (int n = 0; n < 2000; ++n) {
      raw::BoxW<double> b{};
      const Mat3 R = rng.rotation().toRotationMatrix();
      const Vec3 c = p[static_cast<std::size_t>(rng.uniformInt(0, 3999))] + rng.vec3(-0.02, 0.02);
      for (int k = 0; k < 3; ++k) {
        b.c[k] = c[k];
        b.h[k] = rng.uniform(0.0, 0.05);
        for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
      }
      std::set<std::int64_t> expect, got;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (bruteHits(b, 0.0, PointsSoA{{p.x[i]}, {p.y[i]}, {p.z[i]}}, radius))
          expect.insert(static_cast<std::int64_t>(i));
      std::uint64_t mask = 0;
      index.candidates(b, radius, &mask);
      if (mask & 1) {
        index.forLeaves(0, b, radius, [&](std::size_t first, std::size_t count) {
          for (std::size_t i = first; i < first + count; ++i) {
            const std::int64_t o = index.originalIndex(0, i);
            if (bruteHits(b, 0.0, PointsSoA{{index.x(0)[i]}, {index.y(0)[i]}, {index.z(0)[i]}}, radius))
              got.insert(o);
          }
          return false;
        });
      }
      ASSERT_EQ(got, expect) << "shape " << shape << " box " << n;
    }
  }
}

// Clouds whose cell order has long runs (raster frames, repeats) and short ones (alternation,
// scatter), and degenerate ones: empty, one point, all equal, on a line, huge and tiny extents.
std::vector<PointsSoA> sortCases(test::Random& rng) {
  std::vector<PointsSoA> cases(12);
  for (int r = 0; r < 50; ++r)  // a 60 x 50 raster of a table with a box on it
    for (int c = 0; c < 60; ++c) {
      const bool box = c > 20 && c < 30 && r > 10 && r < 25;
      cases[0].push_back(Vec3(0.3 + 0.4 * c / 60 + rng.uniform(-5e-4, 5e-4),
                              -0.4 + 0.8 * r / 50 + rng.uniform(-5e-4, 5e-4),
                              (box ? 0.2 : 0.05) + rng.uniform(-1e-3, 1e-3)));
    }
  for (std::size_t i = 0; i < cases[0].size(); ++i)  // every point three times in a row
    for (int k = 0; k < 3; ++k) cases[1].push_back(cases[0][i]);
  for (int i = 0; i < 3000; ++i) {
    cases[2].push_back(Vec3(0.1, 0.2, 0.3));                                  // all equal
    cases[3].push_back(Vec3(-0.5 + 1e-3 * i, 0.0, 0.0));                      // a sorted line
    cases[4].push_back(i % 2 ? Vec3(1.0, 1.0, 1.0) : Vec3(-1.0, -1.0, -1.0));  // alternating
    cases[5].push_back(rng.vec3(-1e6, 1e6));                                  // huge extent
    cases[6].push_back(rng.vec3(-0.3, 0.3));                                  // scattered
    // Runs of 1 .. 8 equal points, some of them back in a cell seen before.
    const int run = 1 + (i / 8) % 8;
    cases[7].push_back(Vec3((i / run) % 5 * 0.1, 0.0, (i / run) % 3 * 0.1));
  }
  cases[8].push_back(Vec3(0.4, -0.2, 0.1));  // one point; cases[9] stays empty
  for (int i = 0; i < 500; ++i) {            // a subnormal and a zero extent, then both ends
    cases[10].push_back(Vec3(i % 2 ? 5e-324 : 0.0, 0.25, -1e6 + i));
    cases[11].push_back(i < 250 ? Vec3(-1e6, -1e6, -1e6) : Vec3(1e6, 1e6, 1e6));
  }
  return cases;
}

// buildPointGrid by runs and by the permutation: the same arrays, each a permutation of the
// input with the coordinates of the index it names, and the leaves reached hold every point
// near a box (brute force).
TEST(PointCloud, GridSortByRunsEqualsThePermutationAndDropsNothing) {
  test::Random rng(test::testSeed());
  const std::vector<PointsSoA> cases = sortCases(rng);
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const PointsSoA& p = cases[ci];
    const CloudBounds bounds = checkPointCloud(p, "case " + std::to_string(ci));
    struct Built {
      narrow::BoxTree tree;
      std::vector<double> x, y, z;
      std::vector<std::int32_t> orig;
    } built[3];
    const narrow::PointSortPath paths[3] = {narrow::PointSortPath::kRuns,
                                            narrow::PointSortPath::kPermutation,
                                            narrow::PointSortPath::kAuto};
    for (int k = 0; k < 3; ++k) {
      narrow::PointGridScratch scratch;
      built[k].tree.buildPointGrid(p.x.data(), p.y.data(), p.z.data(), p.size(), bounds.lo,
                                   bounds.hi, 32, 1e-9, built[k].x, built[k].y, built[k].z,
                                   built[k].orig, scratch, paths[k]);
    }
    const std::string what = "case " + std::to_string(ci);
    std::vector<int> seen(p.size(), 0);
    ASSERT_EQ(built[0].orig.size(), p.size()) << what;
    for (std::size_t j = 0; j < p.size(); ++j) {
      const std::int64_t i = built[0].orig[j];
      ASSERT_TRUE(i >= 0 && i < static_cast<std::int64_t>(p.size())) << what << " slot " << j;
      ASSERT_EQ(seen[static_cast<std::size_t>(i)]++, 0) << what << ": point " << i << " twice";
      const std::size_t u = static_cast<std::size_t>(i);
      ASSERT_TRUE(built[0].x[j] == p.x[u] && built[0].y[j] == p.y[u] && built[0].z[j] == p.z[u])
          << what << " slot " << j;
    }
    for (int k = 1; k < 3; ++k) {
      EXPECT_EQ(built[k].orig, built[0].orig) << what << " path " << k;
      EXPECT_EQ(built[k].x, built[0].x) << what << " path " << k;
      EXPECT_EQ(built[k].y, built[0].y) << what << " path " << k;
      EXPECT_EQ(built[k].z, built[0].z) << what << " path " << k;
    }
    EXPECT_EQ(built[0].tree.empty(), p.size() == 0) << what;
    for (int n = 0; n < 300 && !p.empty(); ++n) {
      raw::BoxW<double> b{};
      const Mat3 R = rng.rotation().toRotationMatrix();
      const double size = ci == 5 || ci == 11 ? 1e5 : 0.05;
      const int pick = rng.uniformInt(0, static_cast<int>(p.size()) - 1);
      const Vec3 c = p[static_cast<std::size_t>(pick)] + rng.vec3(-size, size) * 0.5;
      for (int k = 0; k < 3; ++k) {
        b.c[k] = c[k];
        b.h[k] = rng.uniform(0.0, size);
        for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
      }
      std::set<std::int64_t> expect, got;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (raw::pointInBox(b, p.x[i], p.y[i], p.z[i])) expect.insert(static_cast<std::int64_t>(i));
      const Built& t = built[0];
      t.tree.forLeaves(b, 0.0, [&](std::size_t first, std::size_t count) {
        for (std::size_t i = first; i < first + count; ++i)
          if (raw::pointInBox(b, t.x[i], t.y[i], t.z[i])) got.insert(t.orig[i]);
        return false;
      });
      ASSERT_EQ(got, expect) << what << " box " << n;
    }
  }
}

// Distances to a cloud of balls: the nearest centre's signed distance minus the radius, indexed
// equal to brute force; the sign agrees with the checker's verdict.
TEST(PointCloud, DistanceToBallsIsTheCentresMinusTheRadius) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  test::Random rng(test::testSeed());
  const double r = 0.02;
  const Scene scene = withCloud(w.scene, randomCloud(rng, 2000), r, false);
  const DistanceQuery dq(w.robot, scene);
  const Checker checker(w.robot, scene);
  const PointsSoA& p = scene.obstacles[0].samples.points;
  for (int k = 0; k < 300; ++k) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    DistanceRequest req;
    req.self_collision = false;
    const DistanceResult fast = dq.compute(q, req);
    req.use_index = false;
    const DistanceResult naive = dq.compute(q, req);
    const std::vector<Obb> boxes = dq.linkBoxes(q, 0.0);
    bool any_inside = false;
    for (std::size_t li = 0; li < boxes.size(); ++li) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < p.size(); ++i) best = std::min(best, pointBoxSignedDistance(boxes[li], p[i]));
      ASSERT_EQ(fast.per_link[li].distance, naive.per_link[li].distance);
      EXPECT_NEAR(fast.per_link[li].distance, best - r, 1e-12) << "config " << k << " slot " << li;
      any_inside |= fast.per_link[li].distance <= 0.0;
    }
    Request creq;
    creq.self_collision = false;
    ASSERT_EQ(checker.check(q, creq).colliding, any_inside) << "config " << k;
  }
}

}  // namespace
}  // namespace manipcd
