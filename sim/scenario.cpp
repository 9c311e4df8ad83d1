#include "sim/scenario.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include "manipcd/core/error.h"

namespace manipcd::sim {

namespace fs = std::filesystem;

namespace {
std::optional<fs::path> executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  return exe.parent_path();
}
}  // namespace

fs::path assetsDir() {
  if (const char* env = std::getenv("MANIPCD_ASSETS_DIR")) {
    if (fs::is_directory(env)) return env;
    fail("MANIPCD_ASSETS_DIR", std::string("'") + env + "' is not a directory");
  }
  if (auto dir = executableDir()) {
    const fs::path installed = *dir / ".." / "share" / "manipcd" / "assets";
    if (fs::is_directory(installed)) return fs::weakly_canonical(installed);
  }
  if (fs::is_directory(MANIPCD_INSTALL_ASSETS_DIR)) return MANIPCD_INSTALL_ASSETS_DIR;
  if (fs::is_directory(MANIPCD_SOURCE_ASSETS_DIR)) return MANIPCD_SOURCE_ASSETS_DIR;
  fail("manipcd", "cannot find the built-in assets; set MANIPCD_ASSETS_DIR");
}

fs::path resolveScene(const std::string& arg) {
  const std::string name = arg.empty() ? "scene1" : arg;
  if (fs::exists(name) || name.find('/') != std::string::npos ||
      name.ends_with(".yaml") || name.ends_with(".yml"))
    return name;
  const std::string stem = (name.size() == 1 && std::isdigit(name[0])) ? "scene" + name : name;
  const fs::path builtin = assetsDir() / "scenes" / (stem + ".yaml");
  if (!fs::exists(builtin))
    fail(name, "no such scene file and no built-in scene of that name (try scene1, scene2, scene3)");
  return builtin;
}

Scenario loadScenario(const std::string& scene_arg) {
  ScenarioOptions options;
  options.load_trajectory = false;
  return manipcd::loadScenario(resolveScene(scene_arg), options);
}

void requireSolidObstacles(const Scene& scene, const std::string& why) {
  for (const Obstacle& ob : scene.obstacles)
    if (ob.cloud_radius)
      fail(scene.source.string(), "obstacle '" + ob.name + "' is a point cloud; " + why);
}

}  // namespace manipcd::sim
