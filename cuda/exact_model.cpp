// Flattening of the scene's exact shapes for the device (no CUDA here: the tests use it on
// machines without a GPU). The shapes come from narrow::makeObstacleShape, the CPU checker's own
// construction, so the double arrays are the CPU's values bit for bit.
#include "exact_model.h"

#include <algorithm>
#include <limits>
#include <string>

#include "collision/narrow_phase/obstacle_shape.h"
#include "manipcd/scene/scene.h"

namespace manipcd::gpu::detail {

namespace {

/// Why the device cannot decide this shape in exact mode ("" when it can).
std::string unsupportedReason(const narrow::ObstacleShape& s) {
  using Kind = narrow::ObstacleShape::Kind;
  if (s.kind == Kind::kMesh) return "obstacle '" + s.name + "' is a non-convex mesh";
  if (s.kind == Kind::kPoints) return "obstacle '" + s.name + "' is a point cloud";
  if (s.kind == Kind::kConvex && static_cast<int>(s.vx.size()) > narrow::ObstacleShape::kSatMaxVertices)
    return "obstacle '" + s.name + "' has " + std::to_string(s.vx.size()) + " hull vertices (the SAT serves at most " +
           std::to_string(narrow::ObstacleShape::kSatMaxVertices) + ")";
  return "";
}

/// The shape's solid bounds grown by the cull pad (inverted, touching nothing, for a mesh: no
/// vertex, never tested on the device), its kind, tolerance and box.
ExactObstacle describeShape(const narrow::ObstacleShape& s) {
  ExactObstacle o;
  o.kind = s.kind == narrow::ObstacleShape::Kind::kBox ? kExactBox : kExactConvex;
  o.tol = s.tolerance();
  o.scale = static_cast<float>(s.scale);
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
  for (const Vec3& v : s.solid.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  for (int k = 0; k < 3; ++k) {
    o.lo[k] = static_cast<float>(lo[k] - kExactCullPad);
    o.hi[k] = static_cast<float>(hi[k] + kExactCullPad);
  }
  if (s.kind != narrow::ObstacleShape::Kind::kMesh) {
    o.box_d = s.box;
    for (int k = 0; k < 3; ++k) {
      o.box_f.c[k] = static_cast<float>(s.box.c[k]);
      o.box_f.h[k] = static_cast<float>(s.box.h[k]);
      for (int j = 0; j < 3; ++j) o.box_f.axis[k][j] = static_cast<float>(s.box.axis[k][j]);
    }
  }
  return o;
}

}  // namespace

HostExactScene flattenExactScene(const Scene& scene) {
  HostExactScene out;
  std::vector<narrow::ObstacleShape> shapes;
  shapes.reserve(scene.obstacles.size());
  for (const Obstacle& o : scene.obstacles) shapes.push_back(narrow::makeObstacleShape(o));
  for (const narrow::ObstacleShape& s : shapes) {
    if (out.unsupported.empty()) out.unsupported = unsupportedReason(s);
    if (s.kind != narrow::ObstacleShape::Kind::kMesh) {
      out.nv += static_cast<int>(s.vx.size());
      out.nf += static_cast<int>(s.fx.size());
      out.ne += static_cast<int>(s.ex.size());
    }
  }
  // Component blocks [vx vy vz fx fy fz ex ey ez] (ExactArrays): block c of component group g
  // (vertices, faces, edges) starts after the groups before it and the components before it.
  const std::size_t nv = static_cast<std::size_t>(out.nv), nf = static_cast<std::size_t>(out.nf),
                    ne = static_cast<std::size_t>(out.ne);
  out.data_d.assign(3 * (nv + nf + ne), 0.0);
  const std::size_t block[9] = {0,      nv,          2 * nv,           3 * nv,          3 * nv + nf,
                                3 * nv + 2 * nf, 3 * (nv + nf), 3 * (nv + nf) + ne, 3 * (nv + nf) + 2 * ne};
  int v0 = 0, f0 = 0, e0 = 0;
  for (const narrow::ObstacleShape& s : shapes) {
    ExactObstacle o = describeShape(s);
    if (s.kind != narrow::ObstacleShape::Kind::kMesh) {
      o.first_vertex = v0;
      o.num_vertices = static_cast<int>(s.vx.size());
      o.first_face = f0;
      o.num_faces = static_cast<int>(s.fx.size());
      o.first_edge = e0;
      o.num_edges = static_cast<int>(s.ex.size());
      const std::vector<double>* comp[9] = {&s.vx, &s.vy, &s.vz, &s.fx, &s.fy, &s.fz, &s.ex, &s.ey, &s.ez};
      const int first[9] = {v0, v0, v0, f0, f0, f0, e0, e0, e0};
      for (int c = 0; c < 9; ++c)
        std::copy(comp[c]->begin(), comp[c]->end(), out.data_d.begin() + static_cast<long>(block[c] + first[c]));
      v0 += o.num_vertices;
      f0 += o.num_faces;
      e0 += o.num_edges;
    }
    out.obstacles.push_back(o);
  }
  out.data_f.resize(out.data_d.size());
  std::transform(out.data_d.begin(), out.data_d.end(), out.data_f.begin(),
                 [](double v) { return static_cast<float>(v); });
  return out;
}

}  // namespace manipcd::gpu::detail
