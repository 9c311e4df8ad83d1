// Scene YAML loading: the paper's three scenes with their exact point counts, obstacle geometry,
// and one-line errors (file and line) for every malformed file in tests/data/scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

const fs::path kAssets = MANIPCD_TEST_ASSETS_DIR;
const fs::path kData = fs::path(MANIPCD_TEST_DATA_DIR) / "scenes";

/// Checks the invariants every loaded obstacle must satisfy.
void expectConsistent(const Obstacle& o) {
  SCOPED_TRACE("obstacle " + o.name);
  ASSERT_FALSE(o.samples.points.empty());
  EXPECT_GT(o.polyhedron_W.numPlanes(), 3);
  EXPECT_GT(o.samples.covering_radius, 0.0);
  for (std::size_t i = 0; i < o.samples.points.size(); ++i) {
    const Vec3 p_W = o.samples.points[i];
    ASSERT_TRUE(o.polyhedron_W.contains(p_W, 1e-9))
        << "sample " << i << " slack " << o.polyhedron_W.maxSlack(p_W);
    ASSERT_TRUE((p_W.array() >= o.aabb_min_W.array() - 1e-12).all() &&
                (p_W.array() <= o.aabb_max_W.array() + 1e-12).all())
        << "sample " << i << " outside the AABB";
  }
  for (const Vec3& v_W : o.surface_W.vertices) EXPECT_TRUE(o.polyhedron_W.contains(v_W, 1e-9));
}

struct PaperScene {
  const char* file;
  std::size_t obstacles;
  std::size_t points;
};

class AssetsScene : public ::testing::TestWithParam<PaperScene> {};

TEST_P(AssetsScene, HasThePapersPointCount) {
  const PaperScene expected = GetParam();
  const Scene scene = loadScene(kAssets / "scenes" / expected.file);
  EXPECT_EQ(scene.obstacles.size(), expected.obstacles);
  EXPECT_EQ(scene.numPoints(), expected.points);
  const std::string stem = fs::path(expected.file).stem().string();
  EXPECT_EQ(scene.name, stem);
  EXPECT_EQ(scene.robot_urdf, (kAssets / "robots/rv2fq/rv2fq.urdf").lexically_normal());
  ASSERT_TRUE(scene.trajectory.has_value());
  EXPECT_EQ(*scene.trajectory, (kAssets / "trajectories" / (stem + ".csv")).lexically_normal());

  double rho = 0.0;
  for (const Obstacle& o : scene.obstacles) {
    expectConsistent(o);
    EXPECT_TRUE(o.convex);
    EXPECT_TRUE(o.samples.covering_radius_is_bound);
    rho = std::max(rho, o.samples.covering_radius);
    // Our placement rules: clear of the base column and of the arm standing straight up at q = 0
    // (0.2 m from the z axis), on or above the floor, below 0.75 m.
    for (std::size_t i = 0; i < o.samples.points.size(); ++i) {
      const Vec3 p_W = o.samples.points[i];
      ASSERT_GE(std::hypot(p_W.x(), p_W.y()), 0.2) << o.name;
      ASSERT_GE(p_W.z(), -1e-12) << o.name;
      ASSERT_LE(p_W.z(), 0.75) << o.name;
    }
  }
  std::cout << "[ rho      ] " << expected.file << ": max covering radius " << rho << " m\n";
}

TEST_P(AssetsScene, RobotAtZeroConfigurationIsClear) {
  const Scene scene = loadScene(kAssets / "scenes" / GetParam().file);
  const RobotModel robot = RobotModel::loadUrdf(scene.robot_urdf, scene.robot_srdf);
  const std::vector<double> q(robot.numDof(), 0.0);
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  // Smallest margin by which a sample stays outside a link box (max over the box's slabs).
  double clearance = std::numeric_limits<double>::infinity();
  for (int link : robot.collisionLinks()) {
    const Obb box_W = robot.links()[link].obb_L->transformed(X_WL[link]);
    const Iso3 X_BW = box_W.X_FB.inverse();
    for (const Obstacle& o : scene.obstacles) {
      for (std::size_t i = 0; i < o.samples.points.size(); ++i) {
        const Vec3 p_B = X_BW * o.samples.points[i];
        clearance = std::min(clearance, (p_B.cwiseAbs() - box_W.half_extents).maxCoeff());
      }
    }
  }
  EXPECT_GT(clearance, 0.05) << "an obstacle sample is within 5 cm of a link box at q = 0";
  std::cout << "[ clear    ] " << GetParam().file << ": q = 0 clearance " << clearance << " m\n";
}

INSTANTIATE_TEST_SUITE_P(Paper, AssetsScene,
                         ::testing::Values(PaperScene{"scene1.yaml", 2, 1204},
                                           PaperScene{"scene2.yaml", 30, 18060},
                                           PaperScene{"scene3.yaml", 10, 5240}));

TEST(SceneLoader, LoadsEveryObstacleKindAndOption) {
  const fs::path file = kData / "valid_mixed.yaml";
  const Scene scene = loadScene(file);
  EXPECT_EQ(scene.name, "mixed");
  EXPECT_EQ(scene.source, file);
  EXPECT_EQ(scene.robot_urdf, (kData / "robot/arm.urdf").lexically_normal());
  EXPECT_FALSE(scene.robot_srdf.has_value());  // the default SRDF does not exist next to it
  ASSERT_TRUE(scene.trajectory.has_value());
  EXPECT_EQ(*scene.trajectory, (kData / "../trajectories/mixed.csv").lexically_normal());
  ASSERT_TRUE(scene.self_collision_pairs.has_value());
  ASSERT_EQ(scene.self_collision_pairs->size(), 2u);
  EXPECT_EQ((*scene.self_collision_pairs)[1].first, "link2");
  EXPECT_EQ((*scene.self_collision_pairs)[1].second, "link5");

  ASSERT_EQ(scene.obstacles.size(), 5u);
  for (const Obstacle& o : scene.obstacles) expectConsistent(o);
  const Obstacle& crate = scene.obstacles[0];
  const Obstacle& tilted = scene.obstacles[1];
  const Obstacle& octahedron = scene.obstacles[2];
  const Obstacle& cube_hull = scene.obstacles[3];
  const Obstacle& sprinkled = scene.obstacles[4];
  EXPECT_EQ(crate.samples.points.size(), 6u * 4 * 4 + 2);     // scene default n = 4
  EXPECT_EQ(tilted.samples.points.size(), 6u * 11 * 11 + 2);  // ceil(0.12 / 0.011) = 11
  // The interior point and the edge midpoint are no hull corners.
  EXPECT_EQ(octahedron.surface_W.vertices.size(), 6u);
  EXPECT_EQ(octahedron.surface_W.faces.size(), 8u);
  EXPECT_EQ(octahedron.samples.points.size(), 4u * 4 * 4 + 2);
  // Coplanar hull facets come back as the cube's six quads.
  EXPECT_EQ(cube_hull.surface_W.faces.size(), 6u);
  EXPECT_EQ(cube_hull.samples.points.size(), 602u);
  EXPECT_NEAR(cube_hull.surface_W.area(), 6 * 0.01, 1e-15);
  EXPECT_EQ(sprinkled.samples.points.size(), 500u);
  EXPECT_FALSE(sprinkled.samples.covering_radius_is_bound);

  // Poses: xyz then roll-pitch-yaw about fixed x, y, z (URDF), degrees for rpy_deg.
  const double yaw = 30.0 * std::numbers::pi / 180.0;
  const Vec3 corner_W =
      Vec3(0.4, 0.1, 0.05) + Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Vec3(0.1, 0.05, 0.05);
  EXPECT_NEAR(crate.aabb_max_W.z(), 0.1, 1e-15);
  EXPECT_NEAR(crate.polyhedron_W.maxSlack(corner_W), 0.0, 1e-12);
  const Mat3 R_WT = (Eigen::AngleAxisd(1.1, Vec3::UnitZ()) *
                     Eigen::AngleAxisd(-0.2, Vec3::UnitY()) * Eigen::AngleAxisd(0.3, Vec3::UnitX()))
                        .toRotationMatrix();
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      for (int sz : {-1, 1}) {
        const Vec3 p_W = Vec3(-0.3, 0.2, 0.4) + R_WT * Vec3(sx * 0.05, sy * 0.06, sz * 0.04);
        EXPECT_NEAR(tilted.polyhedron_W.maxSlack(p_W), 0.0, 1e-12);
      }
    }
  }
  EXPECT_NEAR(tilted.surface_W.area(), 2 * (0.1 * 0.12 + 0.12 * 0.08 + 0.1 * 0.08), 1e-14);
}

TEST(SceneLoader, HullFacesAreCounterClockwiseFromOutside) {
  const Scene scene = loadScene(kAssets / "scenes" / "scene3.yaml");
  for (const Obstacle& o : scene.obstacles) {
    Vec3 centre_W = Vec3::Zero();
    for (const Vec3& v : o.surface_W.vertices) centre_W += v;
    centre_W /= static_cast<double>(o.surface_W.vertices.size());
    for (const std::vector<int>& face : o.surface_W.faces) {
      const Vec3& a = o.surface_W.vertices[face[0]];
      const Vec3 normal =
          (o.surface_W.vertices[face[1]] - a).cross(o.surface_W.vertices[face[2]] - a);
      EXPECT_GT(normal.dot(a - centre_W), 0.0) << o.name;
    }
  }
}

TEST(SceneLoader, LoadsMeshObstacles) {
  const Scene scene = loadScene(kData / "valid_mesh.yaml");
  ASSERT_EQ(scene.obstacles.size(), 2u);
  for (const Obstacle& o : scene.obstacles) expectConsistent(o);
  EXPECT_FALSE(scene.obstacles[0].convex);
  EXPECT_TRUE(scene.obstacles[1].convex);
  // 12 triangles of a cube: still (V - 2) n^2 + 2 points once shared corners are welded.
  EXPECT_EQ(scene.obstacles[0].samples.points.size(), 602u);
  EXPECT_EQ(scene.obstacles[1].samples.points.size(), 26u);
  EXPECT_NEAR(scene.obstacles[1].aabb_max_W.y() - scene.obstacles[1].aabb_min_W.y(), 0.2, 1e-6);
}

struct Malformed {
  const char* file;
  int line;  ///< 0: the message names no line
  const char* says;
};

class MalformedScene : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedScene, ThrowsOneLineErrorNamingFileAndLine) {
  const Malformed m = GetParam();
  const fs::path file = kData / m.file;
  try {
    loadScene(file);
    FAIL() << "expected manipcd::Error for " << m.file;
  } catch (const Error& e) {
    const std::string what = e.what();
    std::cout << "[ message  ] " << what << "\n";
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    const std::string where =
        file.string() + (m.line > 0 ? ":" + std::to_string(m.line) : "") + ": ";
    EXPECT_EQ(what.rfind(where, 0), 0u) << what << "\n  expected to start with " << where;
    EXPECT_NE(what.find(m.says), std::string::npos) << what << "\n  expected to mention " << m.says;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, MalformedScene,
    ::testing::Values(Malformed{"no_such_scene.yaml", 0, "not found"},
                      Malformed{"empty_file.yaml", 0, "empty"},
                      Malformed{"syntax_error.yaml", 4, "YAML syntax error"},
                      Malformed{"not_a_map.yaml", 1, "mapping"},
                      Malformed{"unknown_key_top.yaml", 2, "unknown key 'obstacle'"},
                      Malformed{"unknown_key_box.yaml", 4, "unknown key 'sise'"},
                      Malformed{"unknown_key_pose.yaml", 4, "unknown key 'rpy_degrees'"},
                      Malformed{"duplicate_key.yaml", 5, "'box' given twice"},
                      Malformed{"wrong_type_size.yaml", 4, "box size must be a list"},
                      Malformed{"wrong_length_xyz.yaml", 5, "xyz must be a list [x, y, z]"},
                      Malformed{"wrong_type_number.yaml", 4, "got 'zero'"},
                      Malformed{"wrong_type_name.yaml", 3, "obstacle name must be"},
                      Malformed{"nonpositive_box.yaml", 6, "box size must be positive"},
                      Malformed{"negative_box.yaml", 5, "box size must be positive"},
                      Malformed{"nan_value.yaml", 4, "must be finite"},
                      Malformed{"inf_value.yaml", 4, "must be finite"},
                      Malformed{"duplicate_name.yaml", 6, "duplicate obstacle name 'crate'"},
                      Malformed{"empty_obstacles.yaml", 2, "obstacles list is empty"},
                      Malformed{"missing_obstacles.yaml", 1, "missing key 'obstacles'"},
                      Malformed{"missing_name.yaml", 3, "missing key 'name'"},
                      Malformed{"two_shapes.yaml", 3, "exactly one of box, convex, mesh"},
                      Malformed{"no_shape.yaml", 3, "exactly one of box, convex, mesh"},
                      Malformed{"flat_convex.yaml", 5, "flat"},
                      Malformed{"three_point_convex.yaml", 5, "at least 4 vertices"},
                      Malformed{"missing_mesh.yaml", 5, "no_such_mesh.stl' not found"},
                      Malformed{"bad_mesh_scale.yaml", 4, "scale must be positive"},
                      Malformed{"zero_subdivisions.yaml", 2, "subdivisions must be in [1"},
                      Malformed{"fractional_subdivisions.yaml", 5, "must be an integer"},
                      Malformed{"uniform_without_count.yaml", 5, "needs a count"},
                      Malformed{"uniform_zero_count.yaml", 5, "count must be in [1"},
                      Malformed{"spacing_and_subdivisions.yaml", 5, "not both"},
                      Malformed{"unknown_method.yaml", 2, "'poisson'"},
                      Malformed{"rpy_twice.yaml", 4, "rpy or rpy_deg"},
                      Malformed{"bad_self_pairs.yaml", 4, "[linkA, linkB]"}),
    [](const ::testing::TestParamInfo<Malformed>& param_info) {
      std::string name = fs::path(param_info.param.file).stem().string();
      for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

}  // namespace
}  // namespace manipcd
