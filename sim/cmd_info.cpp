// `manipcd info`: what the tool will work with: robot, link boxes, pair set I, scene points.
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>

#include "manipcd/core/error.h"
#include "sim/commands.h"
#include "sim/scenario.h"

namespace manipcd::sim {

namespace {

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

void runInfo(const std::string& scene_arg) {
  const Scenario w = loadScenario(scene_arg);
  const RobotModel& robot = w.robot;
  std::printf("robot %s (%s): %d joints, %zu links\n", robot.name().c_str(),
              robot.urdfPath().string().c_str(), robot.numDof(), robot.links().size());
  for (int j : robot.dofJoints()) {
    const Joint& joint = robot.joints()[j];
    std::printf("  joint %-6s %-9s limits [%8.2f, %8.2f] deg\n", joint.name.c_str(),
                joint.type == JointType::kPrismatic ? "prismatic" : "revolute",
                deg(joint.lower), deg(joint.upper));
  }
  std::printf("link polyhedra (OBBs, link frame):\n");
  for (int l : robot.collisionLinks()) {
    const Link& link = robot.links()[l];
    const Obb& b = *link.obb_L;
    const Vec3 c = b.X_FB.translation();
    std::printf("  %-10s size %.3f x %.3f x %.3f m  centre (%.3f, %.3f, %.3f)", link.name.c_str(),
                2 * b.half_extents.x(), 2 * b.half_extents.y(), 2 * b.half_extents.z(), c.x(),
                c.y(), c.z());
    if (link.obb_fit_volume_ratio > 0)
      std::printf("  fitted to mesh, volume ratio %.3f", link.obb_fit_volume_ratio);
    std::printf("\n");
  }
  std::printf("self-collision pair set I (%zu pairs):", robot.selfCollisionPairs().size());
  for (const auto& [a, b] : robot.selfCollisionPairs())
    std::printf(" (%s, %s)", robot.links()[a].name.c_str(), robot.links()[b].name.c_str());
  std::printf("\n");

  const Scene& s = w.scene;
  std::printf("scene %s (%s): %zu obstacles, %zu points\n", s.name.c_str(), s.source.string().c_str(),
              s.obstacles.size(), s.numPoints());
  double rho_max = 0.0;
  for (const Obstacle& o : s.obstacles) {
    rho_max = std::max(rho_max, o.samples.covering_radius);
    if (o.cloud_radius) {
      std::printf("  %-14s %-7s %6zu points, radius %.4f m (the points are the geometry)\n",
                  o.name.c_str(), "cloud", o.samples.points.size(), *o.cloud_radius);
      continue;
    }
    std::printf("  %-14s %-7s %3d planes %6zu points  rho %.4f m%s\n", o.name.c_str(),
                o.convex ? "convex" : "mesh", o.polyhedron_W.numPlanes(), o.samples.points.size(),
                o.samples.covering_radius, o.samples.covering_radius_is_bound ? "" : " (estimate)");
  }
  std::printf("total points %zu, largest covering radius %.4f m\n", s.numPoints(), rho_max);
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto scene = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("info", "Robot, link OBBs, pair set I, scene point counts");
  cmd->add_option("--scene", *scene, "Scene YAML or built-in name (scene1, scene2, scene3)");
  cmd->callback([scene] { runInfo(*scene); });
}

}  // namespace manipcd::sim
