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
/// Orientation candidates come from the convex hull's face normals and edge directions and from
/// PCA; the box of least volume wins, then it is grown by a relative 1e-12 so rounding cannot put
/// a vertex outside. Throws Error naming `what` for fewer than 4 points or a flat/degenerate set.
ObbFit fitEnclosingObb(std::span<const Vec3> points, const std::string& what);

/// Separating-axis test for two boxes given in the same frame: true when they overlap or touch
/// within `tolerance` (metres). The independent oracle for method 1 on box pairs.
bool obbsOverlapSat(const Obb& a, const Obb& b, double tolerance = 0.0);

}  // namespace manipcd
