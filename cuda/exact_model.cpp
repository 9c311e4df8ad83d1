// Flattening of the scene's exact shapes for the device (no CUDA here: the tests use it on
// machines without a GPU). The shapes come from narrow::makeObstacleShape, the CPU checker's own
// construction, so the double arrays are the CPU's values bit for bit.
#include "exact_model.h"

#include <algorithm>
#include <limits>

#include "collision/narrow_phase/obstacle_shape.h"
#include "manipcd/scene/scene.h"

namespace manipcd::gpu::detail {

HostExactScene flattenExactScene(const Scene& scene) {
  HostExactScene out;
  std::vector<narrow::ObstacleShape> shapes;
  shapes.reserve(scene.obstacles.size());
  for (const Obstacle& o : scene.obstacles) shapes.push_back(narrow::makeObstacleShape(o));
  for (const narrow::ObstacleShape& s : shapes) {
    using Kind = narrow::ObstacleShape::Kind;
    if (out.unsupported.empty()) {
      if (s.kind == Kind::kMesh)
        out.unsupported = "obstacle '" + s.name + "' is a non-convex mesh";
      else if (s.kind == Kind::kPoints)
        out.unsupported = "obstacle '" + s.name + "' is a point cloud";
      else if (s.kind == Kind::kConvex &&
               static_cast<int>(s.vx.size()) > narrow::ObstacleShape::kSatMaxVertices)
        out.unsupported = "obstacle '" + s.name + "' has " + std::to_string(s.vx.size()) +
                          " hull vertices (the SAT serves at most " +
                          std::to_string(narrow::ObstacleShape::kSatMaxVertices) + ")";
    }
    if (s.kind != Kind::kMesh) {
      out.nv += static_cast<int>(s.vx.size());
      out.nf += static_cast<int>(s.fx.size());
      out.ne += static_cast<int>(s.ex.size());
    }
  }
  // Component blocks [vx vy vz fx fy fz ex ey ez] (ExactArrays).
  const std::size_t total = 3 * static_cast<std::size_t>(out.nv + out.nf + out.ne);
  out.data_d.assign(total, 0.0);
  const std::size_t block[9] = {0,
                                static_cast<std::size_t>(out.nv),
                                2 * static_cast<std::size_t>(out.nv),
                                3 * static_cast<std::size_t>(out.nv),
                                3 * static_cast<std::size_t>(out.nv) + out.nf,
                                3 * static_cast<std::size_t>(out.nv) + 2 * static_cast<std::size_t>(out.nf),
                                3 * static_cast<std::size_t>(out.nv + out.nf),
                                3 * static_cast<std::size_t>(out.nv + out.nf) + out.ne,
                                3 * static_cast<std::size_t>(out.nv + out.nf) + 2 * static_cast<std::size_t>(out.ne)};
  int v0 = 0, f0 = 0, e0 = 0;
  for (const narrow::ObstacleShape& s : shapes) {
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
      // Inverted bounds (no vertex: a mesh, never tested on the device) touch nothing.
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
