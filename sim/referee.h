// Exact referees for a box against a triangulated surface: plain, brute-force code that shares
// nothing with the narrow phase it judges (src/collision/narrow_phase), used by `manipcd
// validate` to settle disagreements on mesh obstacles and by the narrow-phase tests.
#pragma once

#include "manipcd/geometry/obb.h"
#include "manipcd/scene/scene.h"

namespace manipcd::sim {

/// Sutherland-Hodgman: the triangle (a, b, c) clipped by the box's six planes is not empty, i.e.
/// the closed box and the closed triangle share a point (up to the rounding of the clipping).
bool triangleMeetsBox(const Obb& box, const Vec3& a, const Vec3& b, const Vec3& c);

/// Ray parity from p along dir (Moller-Trumbore against every face, polygons fanned): an odd
/// number of crossings. A ray through an edge or vertex can miscount; insideClosedMesh votes.
bool rayParityInside(const PolygonMesh& mesh, const Vec3& p, const Vec3& dir);

/// p inside the solid a closed mesh bounds: the majority of ray parities along three fixed
/// directions that no axis-aligned or simply-rational geometry contains.
bool insideClosedMesh(const PolygonMesh& mesh, const Vec3& p);

/// Every edge is used by exactly two faces, once in each direction: the mesh bounds a solid.
/// Computed here from the faces, independently of the narrow phase's own test.
bool meshIsClosed(const PolygonMesh& mesh);

/// The exact verdict of a box against an obstacle's surface: some face meets the box, or (closed
/// meshes, which are solids) the box lies wholly inside. `contained` (optional) tells that only
/// containment decided it.
bool boxMeetsSurface(const Obb& box, const PolygonMesh& mesh, bool closed, bool* contained = nullptr);

/// The box-growth distance of a box to an obstacle surface, by bisection on boxMeetsSurface to
/// 1e-13 m or better: for a free pair the least g with the box grown by g (every half extent)
/// meeting the surface (capped at `cap`), for a colliding pair minus the largest s with the
/// box shrunk by s still meeting it (capped by the smallest half extent). This is the distance in
/// which manipcd's band is stated (the link's box grown by the margin).
double boxGrowthDistance(const Obb& box, const PolygonMesh& mesh, bool closed, double cap);

}  // namespace manipcd::sim
