// What the exact narrow phase keeps of one obstacle, in one frame F (the world for a scene's
// static obstacles, the body frame for a Bullet collision object that moves).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "collision/narrow_phase/sat.h"
#include "collision/point_box_kernel.h"
#include "manipcd/core/types.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/scene/scene.h"

namespace manipcd::narrow {

/// How buildPointGrid moves the points into cell order: chosen by how many runs of equal cells
/// the input has (kAuto), or forced (tests: both must give the same arrays).
enum class PointSortPath { kAuto, kRuns, kPermutation };

/// buildPointGrid's scratch, kept by the caller so that a rebuild allocates nothing: a key per
/// point and the histogram of the cells.
struct PointGridScratch {
  std::vector<std::uint32_t> keys, hist;
};

/// A bounding-volume hierarchy of axis-aligned cells in a frame of its own (the obstacle bound's
/// box frame), over items that are points (samples) or triangles. Leaves hold at most `leaf_size`
/// items in tree order; a cell is skipped only when, in exact arithmetic, it is separated from the
/// query box grown by `grow` + the tree's slack, so the leaves visited hold every item that meets
/// the grown box.
class BoxTree {
 public:
  BoxTree() = default;
  /// `frame`: the cells' frame (its axes and centre; h unused). `corners`: n items of
  /// `per_item` points each (x, y, z in F), item i at corners[3 * per_item * i ...].
  /// order()[k] is the item at tree position k.
  BoxTree(const raw::BoxW<double>& frame, const std::vector<double>& corners, int per_item,
          int leaf_size, double slack);

  /// The fast build for point clouds replaced every frame (Checker::updatePointCloud): no
  /// median splits but one counting sort of the points into a grid of cells in Morton order
  /// (at most 2^15 cells), then leaves of `leaf_size` consecutive sorted points and a balanced
  /// tree over the leaves; O(n). Cells are axis-aligned, centred at the middle of [lo, hi] (the
  /// points' bounds in W). Writes the points in tree order to sx/sy/sz and their input indices
  /// to orig. order() stays empty. `path`: how the points are moved (the same arrays either way).
  void buildPointGrid(const double* x, const double* y, const double* z, std::size_t n,
                      const double lo[3], const double hi[3], int leaf_size, double slack,
                      std::vector<double>& sx, std::vector<double>& sy, std::vector<double>& sz,
                      std::vector<std::int32_t>& orig, PointGridScratch& scratch,
                      PointSortPath path = PointSortPath::kAuto);

  const std::vector<int>& order() const { return order_; }
  bool empty() const { return nodes_.empty(); }

  /// Calls visit(first, count) for each leaf whose cell may meet box_F grown by `grow`; items
  /// first .. first + count - 1 in tree order. visit returns true to stop; returns true if it
  /// did.
  template <typename Visit>
  bool forLeaves(const raw::BoxW<double>& box_F, double grow, Visit&& visit) const;

 private:
  struct Node {
    double lo[3], hi[3];  ///< the cell, in frame_
    int first = 0;        ///< leaf: first item (tree order); inner: index of the right child
    int count = -1;       ///< leaf: items (>= 0); inner: -1 (left child: this + 1)
  };
  int build(int begin, int end, const std::vector<double>& lo, const std::vector<double>& hi,
            const std::vector<double>& centre, int leaf_size);
  /// Inner nodes over the leaves leaf_nodes[l, r) (preorder, as build()): returns the node.
  int buildOverLeaves(const std::vector<Node>& leaves, int l, int r);

  raw::BoxW<double> frame_{};
  double slack_ = 0.0;
  std::vector<Node> nodes_;
  std::vector<int> order_;
};

/// One obstacle for the narrow phase. Built once; read-only afterwards (thread-safe queries).
struct ObstacleShape {
  enum class Kind {
    kBox,     ///< a box: closed-form 15-axis SAT
    kConvex,  ///< a convex polytope: SAT on its faces and edges (LP above kSatMaxVertices)
    kMesh,    ///< a non-convex triangle mesh: triangle SAT + containment when closed
    kPoints,  ///< no solid and no surface, only points (a scan): the points are the geometry
  };
  /// kPoints: the points are closed balls of this radius (Obstacle::cloud_radius; 0: points).
  double point_radius = 0.0;
  /// Hulls with more vertices are decided by method 1's LP instead of face x edge axes (whose
  /// number grows with the edges and each costs a pass over the vertices).
  static constexpr int kSatMaxVertices = 64;

  std::string name;
  Kind kind = Kind::kConvex;
  /// kMesh: every edge is shared by exactly two triangles traversing it in opposite directions
  /// (watertight and consistently oriented), so the mesh bounds a solid; else it is a surface.
  bool closed = false;
  raw::BoxW<double> box{};  ///< kBox: the obstacle
  /// The convex solid (kBox, kConvex) or the mesh's hull (kMesh), in F.
  Polyhedron solid;
  /// SAT data of `solid` (vertices, unique face axes, unique edge directions), kBox/kConvex.
  std::vector<double> vx, vy, vz, fx, fy, fz, ex, ey, ez;
  /// kMesh: 9 coordinates per triangle, in tri_tree order.
  std::vector<double> triangles;
  BoxTree tri_tree;
  /// Scale of the coordinates (metres): the relative part of the SAT tolerance.
  double scale = 1.0;

  raw::ConvexView<double> convexView() const {
    return {vx.data(), vy.data(), vz.data(), static_cast<int>(vx.size()),
            fx.data(), fy.data(), fz.data(), static_cast<int>(fx.size()),
            ex.data(), ey.data(), ez.data(), static_cast<int>(ex.size())};
  }
  /// The SAT separation threshold for pairs with this obstacle (kSatTolerance + 1e-14 scale).
  double tolerance() const { return raw::kSatTolerance + 1e-14 * scale; }
  /// kMesh and closed: p_F lies inside the solid the mesh bounds (generalised winding number
  /// above 1/2); kBox/kConvex: p_F lies in the solid. False for an open mesh.
  bool containsPoint(const Vec3& p_F) const;
};

/// Builds the shape from an obstacle's solid, surface and convexity flag, all in frame F.
/// Throws Error naming `name` for a mesh without triangles.
ObstacleShape makeObstacleShape(const std::string& name, const Polyhedron& solid_F,
                                const PolygonMesh& surface_F, bool convex);
/// The same for a scene obstacle (F = W).
ObstacleShape makeObstacleShape(const Obstacle& obstacle);

}  // namespace manipcd::narrow

namespace manipcd::narrow {

template <typename Visit>
bool BoxTree::forLeaves(const raw::BoxW<double>& box_F, double grow, Visit&& visit) const {
  if (nodes_.empty()) return false;
  // The query box in the cells' frame: centre, axes, half extents and its AABB there.
  double c[3], axis[3][3], h[3], ext[3];
  raw::toBoxFrame(frame_, box_F.c[0], box_F.c[1], box_F.c[2], c);
  const double g = grow + slack_;
  for (int j = 0; j < 3; ++j) {
    h[j] = box_F.h[j] + g;
    for (int k = 0; k < 3; ++k)
      axis[j][k] = box_F.axis[j][0] * frame_.axis[k][0] + box_F.axis[j][1] * frame_.axis[k][1] +
                   box_F.axis[j][2] * frame_.axis[k][2];
  }
  for (int k = 0; k < 3; ++k)
    ext[k] = std::fabs(axis[0][k]) * h[0] + std::fabs(axis[1][k]) * h[1] +
             std::fabs(axis[2][k]) * h[2];
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    double nc[3], ne[3];
    bool apart = false;
    for (int k = 0; k < 3; ++k) {
      nc[k] = 0.5 * (n.lo[k] + n.hi[k]);
      ne[k] = 0.5 * (n.hi[k] - n.lo[k]);
      apart |= std::fabs(nc[k] - c[k]) > ne[k] + ext[k];
    }
    for (int j = 0; j < 3 && !apart; ++j) {
      const double d =
          axis[j][0] * (nc[0] - c[0]) + axis[j][1] * (nc[1] - c[1]) + axis[j][2] * (nc[2] - c[2]);
      const double r = std::fabs(axis[j][0]) * ne[0] + std::fabs(axis[j][1]) * ne[1] +
                       std::fabs(axis[j][2]) * ne[2];
      apart = std::fabs(d) > h[j] + r;
    }
    if (apart) continue;
    if (n.count >= 0) {
      if (visit(static_cast<std::size_t>(n.first), static_cast<std::size_t>(n.count))) return true;
      continue;
    }
    const int self = static_cast<int>(&n - nodes_.data());
    stack[top++] = n.first;
    stack[top++] = self + 1;
  }
  return false;
}

}  // namespace manipcd::narrow
