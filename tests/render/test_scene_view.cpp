// The abstract frame: camera maths and what a frame contains (no GL needed).
#include <gtest/gtest.h>

#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "render/scene_view.h"
#include "util/scenario.h"

namespace manipcd::render {
namespace {

TEST(Camera, TargetProjectsToTheImageCentre) {
  Camera c;
  const auto px = projectToPixel(c, 640, 480, c.target_W);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 320.0, 1e-9);
  EXPECT_NEAR(px->y(), 240.0, 1e-9);
  // Up in the world is up in the image; behind the eye is nowhere.
  const auto above = projectToPixel(c, 640, 480, c.target_W + 0.1 * Vec3::UnitZ());
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y(), 240.0);
  EXPECT_FALSE(projectToPixel(c, 640, 480, c.eye_W + (c.eye_W - c.target_W)).has_value());
}

TEST(Camera, FrameBoxKeepsEveryCornerInView) {
  test::Random rng(test::testSeed());
  for (int n = 0; n < 20; ++n) {
    const Vec3 lo = rng.vec3(-1.0, 0.0), hi = lo + rng.vec3(0.05, 2.0);
    const double aspect = rng.uniform(0.5, 2.0);
    const int w = 400, h = static_cast<int>(400 / aspect);
    const Camera c = frameBox(lo, hi, aspect);
    double max_dev = 0.0;
    for (int i = 0; i < 8; ++i) {
      const Vec3 p((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
      const auto px = projectToPixel(c, w, h, p);
      ASSERT_TRUE(px.has_value());
      EXPECT_GE(px->x(), 0.0);
      EXPECT_LE(px->x(), w);
      EXPECT_GE(px->y(), 0.0);
      EXPECT_LE(px->y(), h);
      max_dev = std::max({max_dev, std::abs(px->x() / w - 0.5), std::abs(px->y() / h - 0.5)});
    }
    EXPECT_GT(max_dev, 0.3) << "the box should fill a good part of the frame";
  }
}

TEST(FrameView, ShowsWhatTheResultSays) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const RobotMeshes meshes = RobotMeshes::load(w.robot);
  const std::vector<double> q(w.robot.numDof(), 0.0);
  const std::vector<Iso3> X_WL = forwardKinematics(w.robot, q);
  const int link = w.robot.collisionLinks().back();
  Result r;
  r.colliding = true;
  r.pairs.push_back({link, 1, -1});
  for (int k = 0; k < 3; ++k) {
    Contact c;
    c.link = link;
    c.obstacle = 1;
    c.point = k;
    c.p_W = w.scene.obstacles[1].samples.points[k];
    c.normal_W = Vec3::UnitZ();
    c.depth = -0.001 * (k + 1);
    r.contacts.push_back(c);
  }
  FrameContent f{&w.robot, &meshes, &w.scene, X_WL, &r, 7, 100, 0.7};
  const SceneView v = buildFrameView(f, Camera{}, 640, 480);
  std::size_t markers = 0;
  for (const PointSet& p : v.points)
    if (p.on_top) markers += p.points_W.size();
  EXPECT_EQ(markers, 3u);
  EXPECT_EQ(v.translucent.size(), w.scene.obstacles.size());
  ASSERT_GE(v.text.size(), 3u);
  EXPECT_NE(v.text[0].text.find("Step 7/99  t = 0.70 s"), std::string::npos);
  EXPECT_NE(v.text[1].text.find("colliding: " + w.robot.links()[link].name + "~" +
                                w.scene.obstacles[1].name),
            std::string::npos)
      << v.text[1].text;
  EXPECT_NE(v.text[2].text.find("3 contacts, deepest 3.0 mm"), std::string::npos) << v.text[2].text;

  const Result free;
  FrameContent g{&w.robot, &meshes, &w.scene, X_WL, &free, 0, 100, 0.0};
  const SceneView u = buildFrameView(g, Camera{}, 640, 480);
  for (const PointSet& p : u.points)
    if (p.on_top) {
      EXPECT_TRUE(p.points_W.empty());
    }
  EXPECT_EQ(u.text[1].text, "free");
  // One mesh set per link with visuals, and a differently coloured one for the colliding link.
  ASSERT_EQ(u.opaque.size(), v.opaque.size());
  int recoloured = 0;
  for (std::size_t i = 0; i < u.opaque.size(); ++i)
    recoloured += u.opaque[i].color.r != v.opaque[i].color.r;
  EXPECT_EQ(recoloured, 1);
}

}  // namespace
}  // namespace manipcd::render
