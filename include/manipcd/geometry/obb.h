// Oriented bounding boxes: the paper's model of a robot link (and of box obstacles).
#pragma once

#include <array>
#include <span>

#include "manipcd/core/types.h"

namespace manipcd {

/// A box with centre and axes given by X_FB (box frame B in frame F) and half extents along
/// B's x, y, z axes, in metres. F is whatever frame the owner says (link frame L or world W).
struct Obb {
  Iso3 X_FB = Iso3::Identity();
  Vec3 half_extents = Vec3::Zero();

  double volume() const { return 8.0 * half_extents.prod(); }
  /// The eight corners in frame F.
  std::array<Vec3, 8> corners() const;
  /// True when p_F lies inside the box grown by `tolerance` on every face.
  bool contains(const Vec3& p_F, double tolerance = 0.0) const;
  /// The same box expressed in frame G, given X_GF.
  Obb transformed(const Iso3& X_GF) const;
};

/// Result of fitting an OBB around a point cloud.
struct ObbFit {
  Obb obb;  ///< in the frame of the input points
  /// obb.volume() / volume of the convex hull of the points (>= 1; 1 would be a perfect fit).
  double volume_ratio = 0.0;
};

/// Computes a tight OBB that encloses every input point (each point satisfies obb.contains(p, 0)).
/// Orientation candidates: the identity, the PCA axes, and for every hull facet normal n (and each
/// PCA axis and coordinate axis as n) the least-area rectangle of the hull projected along n,
/// whose sides lie on projected hull edges, so this covers every frame (n, e x n, n x (e x n))
/// built from a hull edge e. The box of least volume wins; it is then grown by a relative 1e-12
/// plus 1e-12 m, and further if contains() rounding would still leave an input point outside.
/// Exact on box-shaped clouds (volume_ratio = 1 within 1e-9). Cost about F (V log V + H^2) for F
/// hull facets, V hull vertices and H vertices on a projected hull. Throws Error naming `what` for
/// fewer than 4 points, a non-finite point, or a flat set (hull volume below 1e-12 diameter^3).
ObbFit fitEnclosingObb(std::span<const Vec3> points, const std::string& what);

/// Separating-axis test for two boxes given in the same frame: true when on every one of the 15
/// candidate axes (3 + 3 face normals, 9 edge cross products) the projected gap is at most
/// `tolerance` metres, so touching counts as overlap. Near-parallel edge pairs cannot produce a
/// spurious separation (1e-12 is added to |R|, which also makes the test conservative by about
/// 1e-12 times the box size). The independent oracle for method 1 on box pairs.
bool obbsOverlapSat(const Obb& a, const Obb& b, double tolerance = 0.0);

}  // namespace manipcd
