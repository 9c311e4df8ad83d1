// Private glue between the geometry stage and Qhull, shared by obb.cpp and polyhedron.cpp.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"

namespace manipcd::detail {

/// The convex hull of a point set in the points' frame, with coplanar facets merged (a box's
/// corners give 6 facets).
struct ConvexHull {
  std::vector<Vec3> vertices;  ///< the extreme points, copied from the input
  std::vector<Vec3> normals;   ///< unit outward facet normals
  double volume = 0.0;         ///< m^3
  double diameter = 0.0;       ///< length of the points' bounding-box diagonal, m
};

/// Throws Error naming `what` for fewer than 4 points, non-finite points, or a set that is flat
/// (Qhull cannot build a 3-d simplex, or the hull's volume is below 1e-12 diameter^3).
ConvexHull computeConvexHull(std::span<const Vec3> points, const std::string& what);

}  // namespace manipcd::detail
