// Camera files (manipcd run --camera): the keys, and one-line errors naming file and line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "manipcd/core/error.h"
#include "sim/camera_file.h"

namespace manipcd::sim {
namespace {

namespace fs = std::filesystem;
using render::Camera;

fs::path writeFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("manipcd_camera_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(Camera, YamlOverrideAndErrors) {
  const Camera c =
      loadCameraYaml(writeFile("cam.yaml", "eye: [2, 0, 1]\ntarget: [0, 0, 0.5]\nfov: 30\n"));
  EXPECT_EQ(c.eye_W, Vec3(2, 0, 1));
  EXPECT_EQ(c.target_W, Vec3(0, 0, 0.5));
  EXPECT_EQ(c.fov_y_deg, 30.0);
  EXPECT_THROW(loadCameraYaml(writeFile("c1.yaml", "eye: [2, 0, 1]\ntarget: [0, 0, 0]\nzoom: 2\n")),
               Error);
  EXPECT_THROW(loadCameraYaml(writeFile("c2.yaml", "eye: [2, 0]\ntarget: [0, 0, 0]\n")), Error);
  EXPECT_THROW(loadCameraYaml(writeFile("c3.yaml", "target: [0, 0, 0]\n")), Error);
  EXPECT_THROW(loadCameraYaml(writeFile("c4.yaml", "eye: [0, 0, 1]\ntarget: [0, 0, 0]\n")), Error);
  EXPECT_THROW(loadCameraYaml(writeFile("c5.yaml", "eye: [1, 0, 1]\ntarget: [0, 0, 0]\nfov: -3\n")),
               Error);
  EXPECT_THROW(loadCameraYaml("/nonexistent/cam.yaml"), Error);
  try {
    loadCameraYaml(writeFile("c6.yaml", "eye: [2, 0, 1]\ntarget: [0, 0, 0]\nzoom: 2\n"));
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace manipcd::sim
