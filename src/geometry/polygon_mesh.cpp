#include "manipcd/geometry/mesh.h"

namespace manipcd {

double PolygonMesh::area() const {
  double total = 0.0;
  for (const std::vector<int>& face : faces) {
    if (face.size() < 3) continue;
    // Fan from vertex 0: for a planar polygon |sum of the fan's cross products| is twice its area.
    const Vec3& p0 = vertices[face[0]];
    Vec3 twice_area_vector = Vec3::Zero();
    for (std::size_t k = 1; k + 1 < face.size(); ++k) {
      twice_area_vector += (vertices[face[k]] - p0).cross(vertices[face[k + 1]] - p0);
    }
    total += 0.5 * twice_area_vector.norm();
  }
  return total;
}

PolygonMesh PolygonMesh::transformed(const Iso3& X_WF) const {
  PolygonMesh out;
  out.faces = faces;
  out.vertices.reserve(vertices.size());
  for (const Vec3& p_F : vertices) out.vertices.push_back(X_WF * p_F);
  return out;
}

}  // namespace manipcd
