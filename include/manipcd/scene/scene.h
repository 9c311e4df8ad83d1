// Obstacles of a scene: exact geometry, surface meshes and their sample points (static, world frame).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/mesh.h"
#include "manipcd/geometry/polyhedron.h"

namespace manipcd {

/// How a surface is turned into points.
struct SamplingOptions {
  enum class Method {
    /// The paper's face subdivision: every edge is cut into n segments; a quad face becomes an
    /// (n+1)x(n+1) grid, a triangle its barycentric lattice, other polygons a fan of triangles.
    /// Points shared by faces are kept once, so a box with n = 10 gives 602 points.
    kSubdivision,
    /// `count` points drawn uniformly by area (seeded); ρ is then an estimate, not a bound.
    kUniformArea,
  };
  Method method = Method::kSubdivision;
  int subdivisions = 10;  ///< n for kSubdivision
  /// When > 0 (metres), overrides `subdivisions`: n = ceil(longest edge / spacing), where fan
  /// diagonals of polygons with more than 4 corners count as edges.
  double spacing = 0.0;
  std::size_t count = 0;  ///< for kUniformArea
  std::uint64_t seed = 1;
};

struct SurfaceSamples {
  PointsSoA points;
  /// ρ: the largest distance from any surface point to its nearest sample (metres). For
  /// subdivision it is an upper bound computed cell by cell from the cells' own corners.
  double covering_radius = 0.0;
  bool covering_radius_is_bound = false;
};

/// The most sample points one surface, and one scene in all, may have (about 120 MB as doubles):
/// options that would give more are an error before any point is generated, so that a typo in
/// `subdivisions` or `spacing` fails at once instead of exhausting memory.
inline constexpr std::size_t kMaxScenePoints = 5'000'000;

/// Samples a surface. Throws Error naming `what` for an empty or zero-area surface, bad options,
/// or more than kMaxScenePoints points.
SurfaceSamples sampleSurface(const PolygonMesh& mesh, const SamplingOptions& options,
                             const std::string& what);

/// One obstacle, everything in the world frame W (static unless it has a mass).
struct Obstacle {
  std::string name;
  /// The exact solid when `convex`; otherwise the convex hull of the mesh (method 1 is then
  /// conservative for this obstacle).
  Polyhedron polyhedron_W;
  bool convex = true;
  PolygonMesh surface_W;
  SurfaceSamples samples;  ///< the paper's mesh points M^(j)
  Vec3 aabb_min_W = Vec3::Zero(), aabb_max_W = Vec3::Zero();
  /// Mass in kg when the scene makes this obstacle a dynamic body (`mass:` key, > 0); absent:
  /// static. Only physics (manipcd run --dynamics) reads it; the geometry above is its pose at
  /// the start.
  std::optional<double> mass;
  /// Set for a point cloud (a scan, `pointcloud:` in a scene): `samples.points` are then the
  /// geometry itself, closed balls of this radius (metres, >= 0; 0: bare points) around each
  /// point, so methods kExact and kPoints and certified mode give one verdict on it; polyhedron_W
  /// and surface_W are empty, and the methods that need a solid (kLp, kLinkPoints) refuse it.
  std::optional<double> cloud_radius;
};

/// A point-cloud obstacle from points in W: samples = the points (covering radius 0, a bound),
/// the AABB around the balls. Throws Error naming the obstacle for a negative or non-finite
/// radius, a non-finite coordinate, one beyond kMaxCoordinate, or more than kMaxScenePoints
/// points. An empty cloud is allowed (it meets nothing).
Obstacle makePointCloudObstacle(const std::string& name, PointsSoA points_W, double radius);

/// A scene file: obstacles plus the robot and trajectory it was made for.
struct Scene {
  std::string name;
  std::filesystem::path source;  ///< the YAML file
  std::filesystem::path robot_urdf;
  std::optional<std::filesystem::path> robot_srdf;
  std::optional<std::filesystem::path> trajectory;  ///< default trajectory CSV
  /// Overrides the robot's self-collision set when present (pairs of link names).
  std::optional<std::vector<std::pair<std::string, std::string>>> self_collision_pairs;
  std::vector<Obstacle> obstacles;

  std::size_t numPoints() const;
};

/// Loads a scene YAML (format in docs/scene-format.md). Relative paths are resolved against the
/// file's directory; robot, SRDF and trajectory paths are stored, not opened. Throws Error naming
/// the file (and line when known) on any problem, unknown keys included.
Scene loadScene(const std::filesystem::path& yaml);

}  // namespace manipcd
