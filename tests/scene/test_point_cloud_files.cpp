// Point-cloud files in scenes (issue 15): PLY (ascii, binary both endians), PCD (ascii, binary),
// XYZ read through the helper give the same points; voxel and pose apply; every bad cloud is a
// one-line error naming the file.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"
#include "util/cli.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;
const fs::path kAssets = MANIPCD_TEST_ASSETS_DIR;

std::vector<Vec3> somePoints(test::Random& rng, int n) {
  std::vector<Vec3> p;
  // float-exact values so that every format (float32 ones included) gives the same doubles
  for (int i = 0; i < n; ++i)
    p.push_back(rng.vec3(-1, 1).unaryExpr([](double v) { return double(float(v)); }));
  return p;
}

template <typename T>
std::string bytesOf(T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  return std::string(b, sizeof(T));
}

std::string plyAscii(const std::vector<Vec3>& p) {
  std::string s = "ply\nformat ascii 1.0\ncomment x\nelement vertex " + std::to_string(p.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                  "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
  char line[128];
  for (const Vec3& v : p) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g 7\n", v.x(), v.y(), v.z());
    s += line;
  }
  return s;
}

std::string plyBinary(const std::vector<Vec3>& p, bool big) {
  // An element before the vertices, with a list, to be skipped.
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement camera 1\nproperty list uchar float k\nelement vertex " +
                  std::to_string(p.size()) +
                  "\nproperty double x\nproperty float y\nproperty float z\nend_header\n";
  s += bytesOf<std::uint8_t>(2, big) + bytesOf<float>(1.5f, big) + bytesOf<float>(2.5f, big);
  for (const Vec3& v : p)
    s += bytesOf<double>(v.x(), big) + bytesOf<float>(float(v.y()), big) + bytesOf<float>(float(v.z()), big);
  return s;
}

std::string pcd(const std::vector<Vec3>& p, bool binary) {
  std::string s = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                  "WIDTH " + std::to_string(p.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                  std::to_string(p.size()) + "\nDATA " + (binary ? "binary\n" : "ascii\n");
  char line[128];
  for (const Vec3& v : p) {
    if (binary) {
      s += bytesOf<float>(float(v.x()), false) + bytesOf<float>(float(v.y()), false) +
           bytesOf<float>(float(v.z()), false) + bytesOf<std::uint32_t>(0xffu, false);
    } else {
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g 4294967295\n", v.x(), v.y(), v.z());
      s += line;
    }
  }
  return s;
}

std::string xyz(const std::vector<Vec3>& p) {
  std::string s = "# a scan\n\n";
  char line[128];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(line, sizeof line, i % 2 ? "%.17g, %.17g, %.17g, 0.1, 0.2\n" : "  %.17g %.17g %.17g\n",
                  p[i].x(), p[i].y(), p[i].z());
    s += line;
  }
  return s;
}

class CloudFiles : public ::testing::Test {
 protected:
  // One directory per test: ctest runs the tests of this fixture in parallel.
  void SetUp() override {
    dir_ = test::freshDir(std::string("cloud_files_") +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // A scene with one pointcloud obstacle reading `name` (written with `bytes`).
  fs::path scene(const std::string& name, const std::string& bytes, const std::string& extra = "") {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    const fs::path yaml = dir_ / "s.yaml";
    std::ofstream(yaml) << "name: s\nobstacles:\n  - name: scan\n    pointcloud: {file: " << name << extra
                        << "}\n";
    return yaml;
  }
  std::string errorOf(const fs::path& yaml) {
    try {
      loadScene(yaml);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(CloudFiles, EveryFormatGivesTheSamePoints) {
  test::Random rng(test::testSeed());
  const std::vector<Vec3> p = somePoints(rng, 500);
  const std::pair<std::string, std::string> files[] = {
      {"a.ply", plyAscii(p)},   {"l.ply", plyBinary(p, false)}, {"b.PLY", plyBinary(p, true)},
      {"a.pcd", pcd(p, false)}, {"b.pcd", pcd(p, true)},        {"c.xyz", xyz(p)}};
  for (const auto& [name, bytes] : files) {
    const Scene s = loadScene(scene(name, bytes));
    ASSERT_EQ(s.obstacles.size(), 1u) << name;
    const Obstacle& o = s.obstacles[0];
    ASSERT_TRUE(o.cloud_radius) << name;
    EXPECT_EQ(*o.cloud_radius, 0.0);
    EXPECT_TRUE(o.samples.covering_radius_is_bound);
    EXPECT_EQ(o.polyhedron_W.numPlanes(), 0);
    ASSERT_EQ(o.samples.points.size(), p.size()) << name;
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(o.samples.points[i], p[i]) << name << " point " << i;
  }
}

TEST_F(CloudFiles, PoseVoxelAndRadiusApply) {
  std::vector<Vec3> p;
  // Two points share a 1 cm voxel (the first is kept), one does not.
  p.push_back({0.001, 0.001, 0.001});
  p.push_back({0.004, 0.002, 0.003});
  p.push_back({0.5, 0.5, 0.5});
  const fs::path yaml = scene("v.xyz", xyz(p), ", voxel: 0.01, radius: 0.02");
  {
    std::ofstream(yaml) << "name: s\nobstacles:\n  - name: scan\n    pose: {xyz: [1, 2, 3]}\n"
                           "    pointcloud: {file: v.xyz, voxel: 0.01, radius: 0.02}\n";
  }
  const Scene s = loadScene(yaml);
  const Obstacle& o = s.obstacles[0];
  ASSERT_EQ(o.samples.points.size(), 2u);
  EXPECT_EQ(o.samples.points[0], Vec3(1.001, 2.001, 3.001));
  EXPECT_EQ(*o.cloud_radius, 0.02);
  EXPECT_NEAR(o.aabb_min_W.x(), 1.001 - 0.02, 1e-12);
  EXPECT_NEAR(o.aabb_max_W.z(), 3.5 + 0.02, 1e-12);
}

TEST_F(CloudFiles, TheDemoSceneLoads) {
  const Scene s = loadScene(kAssets / "scenes" / "table_scan.yaml");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_GT(s.obstacles[0].samples.points.size(), 10000u);
  EXPECT_EQ(*s.obstacles[0].cloud_radius, 0.003);
}

TEST_F(CloudFiles, BadCloudsAreOneLineErrorsNamingTheFile) {
  test::Random rng(test::testSeed());
  const std::vector<Vec3> p = somePoints(rng, 50);
  std::string truncated_ply = plyBinary(p, false);
  truncated_ply.resize(truncated_ply.size() - 7);
  std::string truncated_pcd = pcd(p, true);
  truncated_pcd.resize(truncated_pcd.size() - 1);
  // Cut at a line end: a cut inside a number ("-", "1e") is a malformed value, not a short file
  // (also a one-line error, but not the one this row is about).
  std::string truncated_ascii = pcd(p, false);
  truncated_ascii.resize(truncated_ascii.rfind('\n', truncated_ascii.size() / 2) + 1);
  std::string nan_xyz = xyz(p) + "1 nan 2\n";
  std::string over = "ply\nformat binary_little_endian 1.0\nelement vertex 7000000\nproperty float x\n"
                     "property float y\nproperty float z\nend_header\n";
  std::string many_xyz;
  const struct {
    std::string name, bytes, extra, needle;
  } cases[] = {
      {"t.ply", truncated_ply, "", "truncated: the header declares 50 vertices"},
      {"t.pcd", truncated_pcd, "", "truncated: the header declares 50 points"},
      {"h.pcd", truncated_ascii, "", "truncated"},
      {"n.xyz", nan_xyz, "", "point 50 is not finite"},
      {"o.ply", over, "", "declares 7000000 points, above the limit of 5000000"},
      {"e.xyz", "# nothing\n", "", "has no points"},
      {"e.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n", "", "has no points"},
      {"p.xyz", "1 2\n", "", "line 1: expected three numbers x y z"},
      {"z.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA binary_compressed\n", "", "binary_compressed"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "", "no 'end_header' line"},
      {"noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n", "", "no property 'z'"},
      {"c.obj", "v 1 2 3\n", "", "unknown point cloud format '.obj'"},
      {"f.xyz", "3e6 0 0\n", "", "lies beyond"},
      {"r.xyz", "1 2 3\n", ", radius: -1", "radius must be >= 0"},
      {"v.xyz", "1 2 3\n", ", voxel: 0", "voxel must be positive"},
      {"k.xyz", "1 2 3\n", ", scale: 2", "unknown key 'scale'"},
  };
  for (const auto& c : cases) {
    const std::string e = errorOf(scene(c.name, c.bytes, c.extra));
    EXPECT_NE(e.find(c.needle), std::string::npos) << c.name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    if (c.extra.empty() && c.name != "f.xyz") {
      EXPECT_NE(e.find(c.name), std::string::npos) << e;
    }
  }
  // A cloud obstacle takes no sampling and no mass.
  std::ofstream(dir_ / "ok.xyz") << "1 2 3\n";
  for (const std::string key : {"sampling: {subdivisions: 3}", "mass: 2"}) {
    std::ofstream(dir_ / "s.yaml") << "name: s\nobstacles:\n  - name: scan\n    " << key
                                    << "\n    pointcloud: {file: ok.xyz}\n";
    const std::string e = errorOf(dir_ / "s.yaml");
    EXPECT_NE(e.find("pointcloud"), std::string::npos) << e;
  }
  // Missing file.
  std::ofstream(dir_ / "s.yaml") << "name: s\nobstacles:\n  - name: scan\n    pointcloud: {file: none.ply}\n";
  EXPECT_NE(errorOf(dir_ / "s.yaml").find("not found"), std::string::npos);
}

}  // namespace
}  // namespace manipcd
