// A static obstacle as a Bullet collision shape: its surface sample points (the paper's mesh
// points M^(j)), their covering radius, and the exact convex solid for reference queries.
#pragma once

#include <BulletCollision/CollisionShapes/btConcaveShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>

#include <memory>

#include "manipcd/core/types.h"
#include "manipcd/geometry/polyhedron.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

/// Shape type of btSampledObstacleShape: FAST_CONCAVE_MESH_PROXYTYPE, a concave-range type that
/// nothing in Bullet 3.24 reads (it was kept for a long-gone demo integration). Not
/// CUSTOM_CONCAVE_SHAPE_TYPE: in 3.24 that equals SDF_SHAPE_PROXYTYPE, and unregistered pairs
/// with it get cast to btSdfCollisionShape (bullet3 #3104, #4420). Because the type is concave,
/// a partner we do not register (a user's sphere, say) gets btConvexConcaveCollisionAlgorithm,
/// which calls our no-op processAllTriangles: no contacts, nothing read out of bounds.
inline constexpr int kSampledObstacleShapeType = FAST_CONCAVE_MESH_PROXYTYPE;

/// Everything is in the obstacle frame O (the collision object's frame; for scene obstacles
/// O = W and the object transform is the identity). Units: metres.
///
/// The narrow phase (btLinkObstacleCollisionAlgorithm) reads the samples through an index kept
/// in O and decides exact verdicts on the exact solid {A_O y <= b_O} (convex) or on the surface
/// triangles (not convex); a margin-0 btConvexHullShape of the solid's vertices serves reference
/// queries (GJK validation). Local scaling is not supported (must stay 1).
ATTRIBUTE_ALIGNED16(class)
btSampledObstacleShape : public btConcaveShape {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();

  /// `covering_radius` is ρ: every point of the true surface has a sample within ρ (a bound when
  /// `covering_radius_is_bound`). `exact_O` must have vertices: the solid when `convex`, else the
  /// hull of `surface_O`, the triangle surface that is then the obstacle. Throws Error (naming
  /// `name`) for no points, no vertices, a non-finite ρ, or a non-convex obstacle without faces.
  btSampledObstacleShape(PointsSoA points_O, double covering_radius, bool covering_radius_is_bound,
                         Polyhedron exact_O, int obstacle_index = -1, const std::string& name = {},
                         const PolygonMesh& surface_O = {}, bool convex = true);
  ~btSampledObstacleShape() override;

  /// A scene obstacle (world frame: put it in a collision object with the identity transform).
  /// A point cloud (Obstacle::cloud_radius) becomes a cloud shape: its points, or balls of the
  /// radius, are the geometry for the narrow phase; it has no solid, so exact_O() is empty and
  /// exactHull() is the hull of the points (a superset, for queries that need a convex shape).
  static std::unique_ptr<btSampledObstacleShape> fromObstacle(const Obstacle& obstacle,
                                                              int obstacle_index);
  /// Whether this shape is a point cloud (fromObstacle of a cloud obstacle).
  bool isPointCloud() const { return m_isPointCloud; }
  /// A cloud's ball radius (Obstacle::cloud_radius); 0 for bare points and for other shapes.
  double pointRadius() const { return m_pointRadius; }
  /// A box of the given half extents centred at O's origin, sampled with the paper's face
  /// subdivision (n = `subdivisions`: an (n+1) x (n+1) grid per face).
  static std::unique_ptr<btSampledObstacleShape> box(const btVector3& half_extents,
                                                     int subdivisions = 10,
                                                     int obstacle_index = -1);

  const PointsSoA& points_O() const { return m_points_O; }
  double coveringRadius() const { return m_coveringRadius; }
  bool coveringRadiusIsBound() const { return m_coveringRadiusIsBound; }
  const Polyhedron& exact_O() const { return m_exact_O; }
  /// The exact solid as a btConvexHullShape of the original vertices, margin 0.
  const btConvexHullShape& exactHull() const { return *m_exactHull; }
  int obstacleIndex() const { return m_obstacleIndex; }

  /// O(1): the cached local AABB (points and vertices) moved by `t`.
  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override;
  void setLocalScaling(const btVector3& scaling) override { m_localScaling = scaling; }
  const btVector3& getLocalScaling() const override { return m_localScaling; }
  /// Static geometry: zero inertia.
  void calculateLocalInertia(btScalar mass, btVector3& inertia) const override;
  /// No triangles: a partner we did not register sees an empty concave shape.
  void processAllTriangles(btTriangleCallback*, const btVector3&, const btVector3&) const override {}
  const char* getName() const override { return "ManipcdSampledObstacle"; }

  /// The narrow phase's view of this obstacle (private types, src/bullet/CollisionShapes).
  struct NarrowData;
  const NarrowData& narrow() const { return *m_narrow; }

 private:
  struct CloudTag {};
  btSampledObstacleShape(CloudTag, const Obstacle& cloud, int obstacle_index);
  std::unique_ptr<NarrowData> m_narrow;
  PointsSoA m_points_O;
  double m_coveringRadius = 0.0;
  bool m_coveringRadiusIsBound = false;
  Polyhedron m_exact_O;
  btConvexHullShape* m_exactHull = nullptr;  // owned (Bullet's aligned allocator)
  int m_obstacleIndex = -1;
  bool m_isPointCloud = false;
  double m_pointRadius = 0.0;
  btVector3 m_localAabbMin, m_localAabbMax;
  btVector3 m_localScaling{1, 1, 1};
};

}  // namespace manipcd
