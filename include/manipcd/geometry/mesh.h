// Surface meshes made of planar convex polygons, and reading them from files (any format assimp
// reads, through the manipcd-mesh-reader helper). Used by robot links and scene obstacles alike.
#pragma once

#include <filesystem>
#include <vector>

#include "manipcd/core/types.h"

namespace manipcd {

/// A surface made of planar convex polygons (boxes keep their quads, hulls their merged facets,
/// loaded meshes are triangles). Faces list vertex indices counter-clockwise seen from outside.
struct PolygonMesh {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;

  double area() const;
  PolygonMesh transformed(const Iso3& X_WF) const;
};

/// The largest coordinate or size, in metres, that loaded geometry (scene surfaces, URDF
/// collision shapes) may have: far beyond any workcell, and far from overflow in the squared
/// distances and areas computed from it, so a unit slip such as 1e300 fails at load.
inline constexpr double kMaxCoordinate = 1e6;

/// Loads a mesh file through assimp (STL, OBJ, PLY, DAE, ...) scaled by `scale`, as triangles.
/// assimp runs in the helper executable manipcd-mesh-reader ($MANIPCD_MESH_READER, else beside
/// the program or in ../libexec/manipcd/ from it, else where the build put or installs it).
PolygonMesh loadMeshFile(const std::filesystem::path& file, const Vec3& scale = Vec3::Ones());

}  // namespace manipcd
