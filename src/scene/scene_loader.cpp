// Scene YAML loading (format: docs/scene-format.md). Every problem is reported as one line
// "<file>:<line>: <problem>"; unknown keys are errors so that a typo never passes silently.
#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/scene/scene.h"
#include "scene/point_cloud.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

// Default robot of the built-in scenes, relative to the scene file.
constexpr const char* kDefaultUrdf = "../robots/rv2fq/rv2fq.urdf";
constexpr const char* kDefaultSrdf = "../robots/rv2fq/rv2fq.srdf";
// Relative tolerance (of a hull's extent) for "this vertex lies on that facet plane".
constexpr double kOnPlaneTolerance = 1e-9;
// The same for faces of a mesh declared convex: mesh files often store float32 coordinates.
constexpr double kConvexMeshTolerance = 1e-6;

/// The corners of an axis-aligned box centred at the origin, faces counter-clockwise from outside.
PolygonMesh boxSurface(const Vec3& size) {
  PolygonMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.push_back(0.5 * Vec3((i & 1) ? size.x() : -size.x(),
                                       (i & 2) ? size.y() : -size.y(),
                                       (i & 4) ? size.z() : -size.z()));
  }
  mesh.faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  return mesh;
}

/// Reads typed values out of a YAML tree, failing with the file and the node's line.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  static int lineOf(const YAML::Node& node) {
    const YAML::Mark mark = node.Mark();
    return mark.is_null() ? 0 : mark.line + 1;
  }

  [[noreturn]] void error(const YAML::Node& node, const std::string& problem) const {
    fail(file_, lineOf(node), problem);
  }

  void expectMap(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) error(node, where + " must be a mapping of keys");
  }

  /// Rejects keys outside `allowed` and repeated keys (yaml-cpp would silently keep one).
  void checkKeys(const YAML::Node& map, const std::string& where,
                 std::initializer_list<std::string_view> allowed) const {
    expectMap(map, where);
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) error(key, where + ": keys must be plain names");
      const std::string name = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        error(key, where + ": unknown key '" + name + "' (allowed: " + list + ")");
      }
      if (!seen.insert(name).second) error(key, where + ": key '" + name + "' given twice");
    }
  }

  /// The child `key` of a mapping; fails naming the mapping's line when it is absent.
  YAML::Node required(const YAML::Node& map, const std::string& key,
                      const std::string& where) const {
    const YAML::Node child = map[key];
    if (!child) error(map, where + ": missing key '" + key + "'");
    return child;
  }

  std::string string(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar() || node.Scalar().empty())
      error(node, what + " must be a non-empty string");
    return node.Scalar();
  }

  double number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) error(node, what + " must be a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      error(node, what + " must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) error(node, what + " must be finite, got '" + node.Scalar() + "'");
    return value;
  }

  double positive(const YAML::Node& node, const std::string& what) const {
    const double value = number(node, what);
    if (!(value > 0.0)) error(node, what + " must be positive, got " + node.Scalar());
    return value;
  }

  /// A whole decimal number within [lo, hi] (as<int> would accept "10.0" on some versions).
  std::int64_t integer(const YAML::Node& node, const std::string& what, std::int64_t lo,
                       std::int64_t hi) const {
    if (!node.IsScalar()) error(node, what + " must be an integer");
    const std::string& text = node.Scalar();
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
      error(node, what + " must be an integer, got '" + text + "'");
    }
    if (value < lo || value > hi) {
      error(node, what + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + text);
    }
    return value;
  }

  bool boolean(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) error(node, what + " must be true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      error(node, what + " must be true or false, got '" + node.Scalar() + "'");
    }
  }

  Vec3 vec3(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence() || node.size() != 3) error(node, what + " must be a list [x, y, z]");
    return {number(node[0], what), number(node[1], what), number(node[2], what)};
  }

 private:
  std::string file_;
};

SamplingOptions readSampling(const Reader& r, const YAML::Node& node, SamplingOptions options,
                             const std::string& where) {
  r.checkKeys(node, where, {"method", "subdivisions", "spacing", "count", "seed"});
  if (node["subdivisions"] && node["spacing"]) {
    r.error(node, where + ": give either subdivisions or spacing, not both");
  }
  const bool subdivision_keys = node["subdivisions"] || node["spacing"];
  if (node["method"]) {
    const std::string method = r.string(node["method"], where + ": method");
    if (method == "subdivision") {
      options.method = SamplingOptions::Method::kSubdivision;
    } else if (method == "uniform") {
      options.method = SamplingOptions::Method::kUniformArea;
    } else {
      r.error(node["method"],
              where + ": method must be 'subdivision' or 'uniform', got '" + method + "'");
    }
  } else if (subdivision_keys) {
    options.method = SamplingOptions::Method::kSubdivision;
  } else if (node["count"]) {
    options.method = SamplingOptions::Method::kUniformArea;
  }
  const bool uniform = options.method == SamplingOptions::Method::kUniformArea;
  if (uniform && subdivision_keys) {
    r.error(node, where + ": subdivisions/spacing do not apply to method 'uniform'");
  }
  if (!uniform && node["count"]) r.error(node["count"], where + ": count needs method 'uniform'");

  if (node["subdivisions"]) {
    options.subdivisions =
        static_cast<int>(r.integer(node["subdivisions"], where + ": subdivisions", 1, 100000));
    options.spacing = 0.0;
  }
  if (node["spacing"]) options.spacing = r.positive(node["spacing"], where + ": spacing");
  if (node["count"]) {
    options.count =
        static_cast<std::size_t>(r.integer(node["count"], where + ": count", 1, 100000000));
  }
  if (node["seed"]) {
    options.seed = static_cast<std::uint64_t>(
        r.integer(node["seed"], where + ": seed", 0, std::numeric_limits<std::int64_t>::max()));
  }
  if (uniform && options.count == 0) r.error(node, where + ": method 'uniform' needs a count");
  return options;
}

/// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll), angles in radians.
Iso3 readPose(const Reader& r, const YAML::Node& node, const std::string& where) {
  Iso3 X = Iso3::Identity();
  if (!node) return X;
  r.checkKeys(node, where + ": pose", {"xyz", "rpy", "rpy_deg"});
  if (node["rpy"] && node["rpy_deg"])
    r.error(node, where + ": pose: give rpy or rpy_deg, not both");
  if (node["xyz"]) X.translation() = r.vec3(node["xyz"], where + ": pose xyz");
  Vec3 rpy = Vec3::Zero();
  if (node["rpy"]) rpy = r.vec3(node["rpy"], where + ": pose rpy");
  if (node["rpy_deg"])
    rpy = r.vec3(node["rpy_deg"], where + ": pose rpy_deg") * (std::numbers::pi / 180.0);
  X.linear() =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  return X;
}

/// The facets of a hull as vertex loops, counter-clockwise seen from outside. A hull vertex is a
/// point on at least three facet planes; each facet's loop is its vertices sorted by angle around
/// their centroid.
PolygonMesh hullSurface(const Polyhedron& hull_O, const std::vector<Vec3>& points_O,
                        const std::string& what) {
  const std::vector<Vec3>& candidates = hull_O.vertices.empty() ? points_O : hull_O.vertices;
  Vec3 lo = candidates.front(), hi = candidates.front();
  for (const Vec3& p : candidates) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double tol = kOnPlaneTolerance * std::max((hi - lo).norm(), 1e-300);
  const int planes = hull_O.numPlanes();

  PolygonMesh mesh;
  for (const Vec3& p : candidates) {
    int on = 0;
    for (int i = 0; i < planes; ++i) on += std::abs(hull_O.A.row(i).dot(p) - hull_O.b(i)) <= tol;
    if (on < 3) continue;  // inside a facet or on an edge: not a corner
    const bool repeated = std::any_of(mesh.vertices.begin(), mesh.vertices.end(),
                                      [&](const Vec3& q) { return (q - p).norm() <= tol; });
    if (!repeated) mesh.vertices.push_back(p);
  }

  std::vector<int> kept_planes;
  for (int i = 0; i < planes; ++i) {
    const Vec3 n = hull_O.A.row(i).transpose();
    // Qhull output that was not fully merged would repeat a facet: keep one.
    const bool repeated = std::any_of(kept_planes.begin(), kept_planes.end(), [&](int j) {
      return hull_O.A.row(j).dot(n) > 1.0 - 1e-12 && std::abs(hull_O.b(j) - hull_O.b(i)) <= tol;
    });
    if (repeated) continue;
    kept_planes.push_back(i);

    std::vector<int> loop;
    Vec3 centroid = Vec3::Zero();
    for (int v = 0; v < static_cast<int>(mesh.vertices.size()); ++v) {
      if (std::abs(n.dot(mesh.vertices[v]) - hull_O.b(i)) <= tol) {
        loop.push_back(v);
        centroid += mesh.vertices[v];
      }
    }
    if (loop.size() < 3)
      fail(what, "hull facet " + std::to_string(i) + " has fewer than 3 corners");
    centroid /= static_cast<double>(loop.size());
    // (u, v, n) is right-handed, so increasing angle is counter-clockwise seen from outside.
    const Vec3 u = n.unitOrthogonal();
    const Vec3 v = n.cross(u);
    std::vector<std::pair<double, int>> by_angle;
    for (int k : loop) {
      const Vec3 d = mesh.vertices[k] - centroid;
      by_angle.push_back({std::atan2(d.dot(v), d.dot(u)), k});
    }
    std::sort(by_angle.begin(), by_angle.end());
    std::vector<int> face;
    for (const auto& [angle, k] : by_angle) face.push_back(k);
    mesh.faces.push_back(std::move(face));
  }

  // A closed surface uses every directed edge once and its reverse once; anything else means the
  // facets did not come out as a watertight set and the samples would be wrong.
  std::map<std::pair<int, int>, int> directed;
  for (const std::vector<int>& face : mesh.faces) {
    for (std::size_t k = 0; k < face.size(); ++k)
      ++directed[{face[k], face[(k + 1) % face.size()]}];
  }
  for (const auto& [edge, uses] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (uses != 1 || reverse == directed.end() || reverse->second != 1) {
      fail(what, "convex hull facets do not form a closed surface");
    }
  }
  return mesh;
}

/// Fails when fewer than 4 points or the points are (numerically) coplanar, before Qhull sees them.
void checkSolidPointSet(const Reader& r, const YAML::Node& node, const std::vector<Vec3>& points,
                        const std::string& what) {
  if (points.size() < 4) {
    r.error(node, what + ": a convex solid needs at least 4 vertices, got " +
                      std::to_string(points.size()));
  }
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::MatrixXd centred(points.size(), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    centred.row(i) = (points[i] - centroid).transpose();
  const Vec3 singular = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  if (!(singular(2) > 1e-9 * singular(0))) {
    r.error(node, what + ": vertices are flat (coplanar, collinear or coincident): no volume");
  }
}

/// A mesh declared convex must be its own convex hull: every face lies in one hull facet plane.
/// A notch (a vertex inside the hull) or a face cutting through the hull means it is not.
void checkMeshIsConvex(const Reader& r, const YAML::Node& at, const PolygonMesh& surface_O,
                       const Polyhedron& hull_O, const std::string& what) {
  Vec3 lo = surface_O.vertices.front(), hi = lo;
  for (const Vec3& p : surface_O.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double tol = kConvexMeshTolerance * (hi - lo).norm();
  for (std::size_t f = 0; f < surface_O.faces.size(); ++f) {
    const std::vector<int>& face = surface_O.faces[f];
    bool on_facet = false;
    for (int i = 0; i < hull_O.numPlanes() && !on_facet; ++i) {
      on_facet = std::all_of(face.begin(), face.end(), [&](int v) {
        return std::abs(hull_O.A.row(i).dot(surface_O.vertices[v]) - hull_O.b(i)) <= tol;
      });
    }
    if (!on_facet) {
      r.error(at, what + ": mesh is declared convex but is not (face " + std::to_string(f) +
                      " lies inside its convex hull); use convex: false");
    }
  }
}

// Geometry and sampling errors carry only `what`; this prefixes them with the line of `at`.
template <typename Step>
auto withLine(const Reader& r, const YAML::Node& at, Step&& step) {
  try {
    return step();
  } catch (const Error& e) {
    r.error(at, e.what());
  }
}

// The file a `file:` key names, relative to the scene's folder; fails unless it exists. `key` is
// the obstacle's key (pointcloud, mesh), `noun` how the messages call the file.
fs::path existingFile(const Reader& r, const YAML::Node& file_node, const fs::path& scene_dir,
                      const std::string& what, const std::string& key, const std::string& noun) {
  const fs::path file =
      (scene_dir / r.string(file_node, what + ": " + key + " file")).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    r.error(file_node, what + ": " + noun + " file '" + file.string() + "' not found");
  return file;
}

// A `pointcloud:` obstacle: the points are the geometry, so there is no surface to sample and no
// solid to move.
Obstacle readPointCloudObstacle(const Reader& r, const YAML::Node& node, const std::string& name,
                                const std::string& what, const Iso3& X_WO,
                                const fs::path& scene_dir) {
  if (node["sampling"])
    r.error(node["sampling"],
            what + ": sampling does not apply to a pointcloud (its points are the geometry)");
  if (node["mass"]) r.error(node["mass"], what + ": a pointcloud is static; it cannot have a mass");
  const YAML::Node cloud = node["pointcloud"];
  r.checkKeys(cloud, what + ": pointcloud", {"file", "voxel", "radius"});
  const YAML::Node file_node = r.required(cloud, "file", what + ": pointcloud");
  const fs::path file = existingFile(r, file_node, scene_dir, what, "pointcloud", "point cloud");
  double voxel = 0.0, radius = 0.0;
  if (const YAML::Node v = cloud["voxel"]) voxel = r.positive(v, what + ": pointcloud voxel");
  if (const YAML::Node v = cloud["radius"]) {
    radius = r.number(v, what + ": pointcloud radius");
    if (radius < 0.0) r.error(v, what + ": pointcloud radius must be >= 0, got " + v.Scalar());
  }
  PointsSoA points =
      withLine(r, file_node, [&] { return readPointCloudFile(file, file.string()); });
  if (points.empty())
    r.error(file_node, what + ": point cloud file '" + file.string() + "' has no points");
  withLine(r, file_node, [&] { checkPointCloud(points, file.string()); });
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 p_W = X_WO * points[i];
    points.x[i] = p_W.x();
    points.y[i] = p_W.y();
    points.z[i] = p_W.z();
  }
  if (voxel > 0.0) points = voxelFilter(points, voxel);
  return withLine(r, node, [&] { return makePointCloudObstacle(name, std::move(points), radius); });
}

// The solid and surface of a `box:` obstacle, in W.
void readBox(const Reader& r, const YAML::Node& box, const std::string& what, const Iso3& X_WO,
             Obstacle& obstacle) {
  r.checkKeys(box, what + ": box", {"size"});
  const YAML::Node size_node = r.required(box, "size", what + ": box");
  const Vec3 size = r.vec3(size_node, what + ": box size");
  if (!(size.minCoeff() > 0.0)) r.error(size_node, what + ": box size must be positive");
  Obb obb;
  obb.X_FB = X_WO;
  obb.half_extents = 0.5 * size;
  obstacle.polyhedron_W = withLine(r, box, [&] { return Polyhedron::fromObb(obb); });
  obstacle.surface_W = boxSurface(size).transformed(X_WO);
}

// The solid and surface of a `convex:` obstacle (the hull of its vertices), in W.
void readConvex(const Reader& r, const YAML::Node& convex, const std::string& what,
                const Iso3& X_WO, Obstacle& obstacle) {
  r.checkKeys(convex, what + ": convex", {"vertices"});
  const YAML::Node list = r.required(convex, "vertices", what + ": convex");
  if (!list.IsSequence()) r.error(list, what + ": convex vertices must be a list of [x, y, z]");
  std::vector<Vec3> points_O;
  for (std::size_t i = 0; i < list.size(); ++i) {
    points_O.push_back(r.vec3(list[i], what + ": convex vertex " + std::to_string(i)));
  }
  checkSolidPointSet(r, list, points_O, what);
  const Polyhedron hull_O =
      withLine(r, list, [&] { return Polyhedron::fromConvexHull(points_O, what); });
  obstacle.polyhedron_W = withLine(r, list, [&] { return hull_O.transformed(X_WO); });
  obstacle.surface_W =
      withLine(r, list, [&] { return hullSurface(hull_O, points_O, what); }).transformed(X_WO);
}

// The surface of a `mesh:` obstacle and its convex hull (the exact solid when the mesh is declared
// convex), in W.
void readMesh(const Reader& r, const YAML::Node& mesh, const std::string& what, const Iso3& X_WO,
              const fs::path& scene_dir, Obstacle& obstacle) {
  r.checkKeys(mesh, what + ": mesh", {"file", "scale", "convex"});
  const YAML::Node file_node = r.required(mesh, "file", what + ": mesh");
  const fs::path file = existingFile(r, file_node, scene_dir, what, "mesh", "mesh");
  Vec3 scale = Vec3::Ones();
  if (const YAML::Node s = mesh["scale"]) {
    scale = s.IsSequence() ? r.vec3(s, what + ": mesh scale")
                           : Vec3::Constant(r.number(s, what + ": mesh scale"));
    if (!(scale.minCoeff() > 0.0)) r.error(s, what + ": mesh scale must be positive");
  }
  if (mesh["convex"])
    obstacle.convex = r.boolean(mesh["convex"], what + ": mesh convex");
  else
    obstacle.convex = false;
  const PolygonMesh surface_O = withLine(r, file_node, [&] { return loadMeshFile(file, scale); });
  if (surface_O.vertices.empty()) r.error(file_node, what + ": mesh file has no vertices");
  checkSolidPointSet(r, file_node, surface_O.vertices, what);
  const Polyhedron hull_O =
      withLine(r, file_node, [&] { return Polyhedron::fromConvexHull(surface_O.vertices, what); });
  if (obstacle.convex) checkMeshIsConvex(r, file_node, surface_O, hull_O, what);
  obstacle.polyhedron_W = withLine(r, file_node, [&] { return hull_O.transformed(X_WO); });
  obstacle.surface_W = surface_O.transformed(X_WO);
}

// What every solid obstacle gets once its shape is read: the solid validated, the surface
// sampled (the scene's sampling options, or the obstacle's own), the world AABB.
void finishSolid(const Reader& r, const YAML::Node& node, const SamplingOptions& defaults,
                 const std::string& what, Obstacle& obstacle) {
  withLine(r, node, [&] { obstacle.polyhedron_W.validate(what); });
  SamplingOptions options = defaults;
  if (const YAML::Node s = node["sampling"])
    options = readSampling(r, s, defaults, what + ": sampling");
  obstacle.samples =
      withLine(r, node, [&] { return sampleSurface(obstacle.surface_W, options, what); });
  obstacle.aabb_min_W = obstacle.surface_W.vertices.front();
  obstacle.aabb_max_W = obstacle.surface_W.vertices.front();
  for (const Vec3& p_W : obstacle.surface_W.vertices) {
    obstacle.aabb_min_W = obstacle.aabb_min_W.cwiseMin(p_W);
    obstacle.aabb_max_W = obstacle.aabb_max_W.cwiseMax(p_W);
  }
}

Obstacle readObstacle(const Reader& r, const YAML::Node& node, const SamplingOptions& defaults,
                      const fs::path& scene_dir) {
  r.checkKeys(node, "obstacle",
              {"name", "pose", "box", "convex", "mesh", "pointcloud", "sampling", "mass"});
  Obstacle obstacle;
  obstacle.name = r.string(r.required(node, "name", "obstacle"), "obstacle name");
  const std::string what = "obstacle '" + obstacle.name + "'";
  if (const YAML::Node m = node["mass"]) obstacle.mass = r.positive(m, what + ": mass (kg)");
  const Iso3 X_WO = readPose(r, node["pose"], what);

  const int shapes = (node["box"] ? 1 : 0) + (node["convex"] ? 1 : 0) + (node["mesh"] ? 1 : 0) +
                     (node["pointcloud"] ? 1 : 0);
  if (shapes != 1) r.error(node, what + ": give exactly one of box, convex, mesh, pointcloud");
  if (node["pointcloud"])
    return readPointCloudObstacle(r, node, obstacle.name, what, X_WO, scene_dir);
  if (const YAML::Node box = node["box"])
    readBox(r, box, what, X_WO, obstacle);
  else if (const YAML::Node convex = node["convex"])
    readConvex(r, convex, what, X_WO, obstacle);
  else
    readMesh(r, node["mesh"], what, X_WO, scene_dir, obstacle);
  finishSolid(r, node, defaults, what, obstacle);
  return obstacle;
}

YAML::Node parseFile(const fs::path& yaml, const std::string& source) {
  std::error_code ec;
  if (!fs::exists(yaml, ec)) fail(source, "scene file not found");
  if (!fs::is_regular_file(yaml, ec)) fail(source, "scene path is not a regular file");
  std::ifstream in(yaml);
  if (!in) fail(source, "cannot open scene file");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    fail(source, e.mark.is_null() ? 0 : e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
}

Scene readScene(const fs::path& yaml, const std::string& source) {
  const YAML::Node root = parseFile(yaml, source);
  const Reader r(source);
  if (!root || root.IsNull()) fail(source, "scene file is empty");
  r.checkKeys(
      root, "scene",
      {"name", "robot", "srdf", "trajectory", "sampling", "self_collision_pairs", "obstacles"});

  const fs::path dir = yaml.parent_path();
  auto resolve = [&](const std::string& relative) { return (dir / relative).lexically_normal(); };

  Scene scene;
  scene.source = yaml;
  scene.name = root["name"] ? r.string(root["name"], "scene name") : yaml.stem().string();
  scene.robot_urdf = resolve(root["robot"] ? r.string(root["robot"], "robot") : kDefaultUrdf);
  if (root["srdf"]) {
    scene.robot_srdf = resolve(r.string(root["srdf"], "srdf"));
  } else {
    std::error_code ec;
    const fs::path srdf = resolve(kDefaultSrdf);
    if (fs::exists(srdf, ec)) scene.robot_srdf = srdf;
  }
  if (root["trajectory"]) scene.trajectory = resolve(r.string(root["trajectory"], "trajectory"));

  if (const YAML::Node pairs = root["self_collision_pairs"]) {
    if (!pairs.IsSequence())
      r.error(pairs, "self_collision_pairs must be a list of [linkA, linkB]");
    std::vector<std::pair<std::string, std::string>> out;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const YAML::Node pair = pairs[i];
      if (!pair.IsSequence() || pair.size() != 2) {
        r.error(pair, "self_collision_pairs entry must be [linkA, linkB]");
      }
      const std::string a = r.string(pair[0], "link name"), b = r.string(pair[1], "link name");
      if (a == b) r.error(pair, "self_collision_pairs entry pairs link '" + a + "' with itself");
      out.emplace_back(a, b);
    }
    scene.self_collision_pairs = std::move(out);
  }

  SamplingOptions defaults;
  if (const YAML::Node s = root["sampling"]) defaults = readSampling(r, s, defaults, "sampling");

  const YAML::Node obstacles = r.required(root, "obstacles", "scene");
  if (!obstacles.IsSequence()) r.error(obstacles, "obstacles must be a list");
  if (obstacles.size() == 0) r.error(obstacles, "obstacles list is empty");
  std::set<std::string> names;
  std::size_t points = 0;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    Obstacle obstacle = readObstacle(r, obstacles[i], defaults, dir);
    if (!names.insert(obstacle.name).second) {
      r.error(obstacles[i]["name"], "duplicate obstacle name '" + obstacle.name + "'");
    }
    points += obstacle.samples.points.size();
    if (points > kMaxScenePoints) {
      r.error(obstacles[i], "obstacle '" + obstacle.name + "' brings the scene to " +
                                std::to_string(points) + " sample points, above the limit of " +
                                std::to_string(kMaxScenePoints));
    }
    scene.obstacles.push_back(std::move(obstacle));
  }
  return scene;
}

}  // namespace

Obstacle makePointCloudObstacle(const std::string& name, PointsSoA points_W, double radius) {
  const std::string what = "obstacle '" + name + "'";
  if (!std::isfinite(radius) || radius < 0.0)
    fail(what, "point radius must be finite and >= 0");
  if (radius > kMaxCoordinate) fail(what, "point radius is beyond the coordinate limit");
  checkPointCloud(points_W, what);
  Obstacle o;
  o.name = name;
  o.convex = false;
  o.cloud_radius = radius;
  o.samples.points = std::move(points_W);
  // Nothing lies between the points: they are the geometry, so ρ = 0 is a bound.
  o.samples.covering_radius = 0.0;
  o.samples.covering_radius_is_bound = true;
  const PointsSoA& p = o.samples.points;
  if (!p.empty()) {
    o.aabb_min_W = o.aabb_max_W = p[0];
    for (std::size_t i = 1; i < p.size(); ++i) {
      o.aabb_min_W = o.aabb_min_W.cwiseMin(p[i]);
      o.aabb_max_W = o.aabb_max_W.cwiseMax(p[i]);
    }
    o.aabb_min_W.array() -= radius;
    o.aabb_max_W.array() += radius;
  }
  return o;
}

std::size_t Scene::numPoints() const {
  std::size_t total = 0;
  for (const Obstacle& o : obstacles) total += o.samples.points.size();
  return total;
}

Scene loadScene(const fs::path& yaml) {
  const std::string source = yaml.string();
  // yaml-cpp may still throw on shapes we did not foresee; keep the one-line error contract.
  try {
    return readScene(yaml, source);
  } catch (const YAML::Exception& e) {
    fail(source, e.mark.is_null() ? 0 : e.mark.line + 1, e.msg);
  }
}

}  // namespace manipcd
