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

void applySceneSelfCollisionPairs(const Scene& scene, RobotModel& robot) {
  if (!scene.self_collision_pairs) return;
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [a, b] : *scene.self_collision_pairs) {
    const int ia = robot.linkIndex(a), ib = robot.linkIndex(b);
    if (ia < 0 || ib < 0)
      fail(scene.source.string(), "self_collision_pairs names unknown link '" +
                                      (ia < 0 ? a : b) + "'");
    pairs.emplace_back(std::min(ia, ib), std::max(ia, ib));
  }
  try {
    robot.setSelfCollisionPairs(std::move(pairs));
  } catch (const Error& e) {
    fail(scene.source.string(), std::string("self_collision_pairs: ") + e.what());
  }
}

Scenario loadScenario(const std::string& scene_arg) {
  Scene scene = loadScene(resolveScene(scene_arg));
  RobotModel robot = RobotModel::loadUrdf(scene.robot_urdf, scene.robot_srdf);
  applySceneSelfCollisionPairs(scene, robot);
  return {std::move(scene), std::move(robot)};
}

}  // namespace manipcd::sim
