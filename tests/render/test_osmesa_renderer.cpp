// The GL backend: contact pixels where contacts project, none in a free scene, same bytes twice.
#include <gtest/gtest.h>

#include <cmath>

#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "render/osmesa_renderer.h"
#include "render/scene_view.h"
#include "sim/trajectory.h"
#include "util/scenario.h"

namespace manipcd::render {
namespace {

#define MANIPCD_REQUIRE_GL()                                     \
  do {                                                           \
    std::string why;                                             \
    if (!offscreenRenderingAvailable(&why)) GTEST_SKIP() << why; \
  } while (0)

constexpr int kW = 320, kH = 240;

int countColour(const Image& img, Rgb8 c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y) == c;
  return n;
}

struct Frame {
  const test::LoadedScenario* world;
  RobotMeshes meshes;
  std::vector<Iso3> X_WL;
  Camera camera;
};

Frame frameAt(const std::string& scene, const std::vector<double>& q) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(scene);
  Frame f{&w, RobotMeshes::load(w.robot), forwardKinematics(w.robot, q), {}};
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  for (const Obstacle& o : w.scene.obstacles) {
    lo = lo.cwiseMin(o.aabb_min_W);
    hi = hi.cwiseMax(o.aabb_max_W);
  }
  hi.z() = std::max(hi.z(), 1.0);
  f.camera = frameBox(lo, hi, double(kW) / kH);
  return f;
}

Image renderResult(OsMesaRenderer& r, const Frame& f, const Result& result) {
  FrameContent c{&f.world->robot, &f.meshes, &f.world->scene, f.X_WL, &result, 0, 1, 0.0};
  return r.render(buildFrameView(c, f.camera, kW, kH));
}

// A sample of the obstacle facing the camera (nearest the eye), so nothing hides its marker's
// depth; markers are drawn on top anyway.
Vec3 visibleSample(const Obstacle& o, const Camera& cam) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < o.samples.points.size(); ++k)
    if ((o.samples.points[k] - cam.eye_W).norm() < (o.samples.points[best] - cam.eye_W).norm())
      best = k;
  return o.samples.points[best];
}

TEST(OsMesaRenderer, OneContactShowsAtItsProjectionAndAFreeSceneHasNone) {
  MANIPCD_REQUIRE_GL();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const Frame f = frameAt("scene1", std::vector<double>(w.robot.numDof(), 0.0));
  OsMesaRenderer renderer(kW, kH);

  const Image free_img = renderResult(renderer, f, Result{});
  EXPECT_EQ(countColour(free_img, kContactRgb), 0);
  // Not an empty picture: most pixels are background, but robot and obstacles cover many.
  const Rgb8 bg = free_img.at(kW - 1, kH - 1);
  int drawn = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) drawn += !(free_img.at(x, y) == bg);
  EXPECT_GT(drawn, kW * kH / 20);

  Result one;
  one.colliding = true;
  Contact c;
  c.link = w.robot.collisionLinks().back();
  c.obstacle = 0;
  c.p_W = visibleSample(w.scene.obstacles[0], f.camera);
  c.normal_W = Vec3::UnitZ();
  c.depth = -0.002;
  one.contacts.push_back(c);
  one.pairs.push_back({c.link, 0, -1});
  const Image hit_img = renderResult(renderer, f, one);
  const auto px = projectToPixel(f.camera, kW, kH, c.p_W);
  ASSERT_TRUE(px.has_value());
  const int x = static_cast<int>(std::floor(px->x())), y = static_cast<int>(std::floor(px->y()));
  ASSERT_TRUE(x >= 0 && x < kW && y >= 0 && y < kH) << x << ", " << y;
  EXPECT_EQ(hit_img.at(x, y), kContactRgb) << "at " << x << ", " << y;
  // One 5 px marker (less the normal drawn beneath it), nothing else in that colour.
  const int n = countColour(hit_img, kContactRgb);
  EXPECT_GE(n, 9);
  EXPECT_LE(n, 36);
}

TEST(OsMesaRenderer, CheckerContactsLandOnContactPixels) {
  MANIPCD_REQUIRE_GL();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  const Checker checker(w.robot, w.scene);
  Request req;
  req.contacts = ContactMode::kAll;
  OsMesaRenderer renderer(kW, kH);
  int checked_steps = 0;
  for (std::size_t s = 0; s < t.q.size(); s += 7) {
    const Result r = checker.check(t.q[s], req);
    Frame f = frameAt("scene1", t.q[s]);
    const Image img = renderResult(renderer, f, r);
    if (!r.colliding) {
      EXPECT_EQ(countColour(img, kContactRgb), 0) << "step " << s;
      continue;
    }
    ++checked_steps;
    for (const Contact& c : r.contacts) {
      const auto px = projectToPixel(f.camera, kW, kH, c.p_W);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= kW || px->y() >= kH) continue;
      EXPECT_EQ(img.at(int(px->x()), int(px->y())), kContactRgb) << "step " << s;
    }
  }
  EXPECT_GT(checked_steps, 0);
}

TEST(OsMesaRenderer, SameViewGivesTheSameBytes) {
  MANIPCD_REQUIRE_GL();
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  const Checker checker(w.robot, w.scene);
  Request req;
  req.contacts = ContactMode::kAll;
  const std::size_t s = t.q.size() / 2;
  const Result r = checker.check(t.q[s], req);
  const Frame f = frameAt("scene2", t.q[s]);
  OsMesaRenderer a(kW, kH);
  const Image first = renderResult(a, f, r);
  const Image again = renderResult(a, f, r);
  OsMesaRenderer b(kW, kH);
  const Image other = renderResult(b, f, r);
  EXPECT_EQ(first.rgb, again.rgb);
  EXPECT_EQ(first.rgb, other.rgb);
}

TEST(OsMesaRenderer, RejectsSillySizes) {
  MANIPCD_REQUIRE_GL();
  EXPECT_THROW({ OsMesaRenderer tiny(4, 4); }, Error);
}

}  // namespace
}  // namespace manipcd::render
