// A robot link as a Bullet collision shape: the link's convex polyhedron {y : A_L y <= b_L}.
#pragma once

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>

#include <optional>

#include "manipcd/geometry/obb.h"
#include "manipcd/geometry/polyhedron.h"

namespace manipcd {

/// Shape type of btLinkPolyhedronShape. Bullet reserves CUSTOM_POLYHEDRAL_SHAPE_TYPE for
/// extensions and nothing in Bullet 3.24 reads it, so only the algorithms we register see it;
/// the default configuration treats it as a polyhedral convex shape (GJK) against any other
/// convex partner.
inline constexpr int kLinkPolyhedronShapeType = CUSTOM_POLYHEDRAL_SHAPE_TYPE;

/// The polyhedron P^(i) of one link, in the link frame L (the collision object's frame).
///
/// It is a btConvexHullShape of the polyhedron's vertices with margin 0 (so Bullet's own GJK,
/// e.g. btConvexConvexAlgorithm or btGjkPairDetector, sees exactly the solid A_L y <= b_L, not
/// a rounded or fattened one), plus our A_L, b_L kept as given: they are never re-derived by
/// Bullet (no optimizeConvexHull, no initializePolyhedralFeatures, whose btConvexHullComputer
/// snaps vertices to a grid). When built from an OBB, the box is kept too, and the narrow phase
/// runs the same point-in-box kernel as manipcd::Checker's method kPoints.
///
/// The margin must stay 0: our algorithms ignore it and the GJK reference refuses a shape with
/// a non-zero margin. Local scaling is not supported (must stay 1).
ATTRIBUTE_ALIGNED16(class)
btLinkPolyhedronShape : public btConvexHullShape {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();

  /// A box link: box_L is the OBB in the link frame (RobotModel's Link::obb_L). `link_index`
  /// is the caller's link id (RobotModel::links index), carried into contacts.
  explicit btLinkPolyhedronShape(const Obb& box_L, int link_index = -1);
  /// A general convex link; P_L must carry its vertices (Polyhedron::fromConvexHull does).
  /// Throws Error if it has none.
  explicit btLinkPolyhedronShape(const Polyhedron& P_L, int link_index = -1);

  const Polyhedron& polyhedron_L() const { return m_polyhedron_L; }
  /// The OBB when the link is a box (then polyhedron_L() == Polyhedron::fromObb(*obb_L())).
  const std::optional<Obb>& obb_L() const { return m_obb_L; }
  int linkIndex() const { return m_linkIndex; }

  const char* getName() const override { return "ManipcdLinkPolyhedron"; }

 private:
  void build();

  Polyhedron m_polyhedron_L;
  std::optional<Obb> m_obb_L;
  int m_linkIndex = -1;
};

}  // namespace manipcd
