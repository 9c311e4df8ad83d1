#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

#include <LinearMath/btAabbUtil2.h>

#include <cmath>
#include <new>

#include "bullet/CollisionShapes/narrow_data.h"
#include "bullet/convert.h"
#include "manipcd/core/error.h"

namespace manipcd {

btSampledObstacleShape::btSampledObstacleShape(PointsSoA points_O, double covering_radius,
                                               bool covering_radius_is_bound, Polyhedron exact_O,
                                               int obstacle_index, const std::string& name,
                                               const PolygonMesh& surface_O, bool convex)
    : m_points_O(std::move(points_O)),
      m_coveringRadius(covering_radius),
      m_coveringRadiusIsBound(covering_radius_is_bound),
      m_exact_O(std::move(exact_O)),
      m_obstacleIndex(obstacle_index) {
  const std::string what = "btSampledObstacleShape '" + name + "'";
  if (m_points_O.empty()) fail(what, "no sample points");
  if (m_exact_O.vertices.empty()) fail(what, "exact polyhedron has no vertices");
  if (!std::isfinite(covering_radius) || covering_radius < 0)
    fail(what, "covering radius must be finite and >= 0");
  m_shapeType = kSampledObstacleShapeType;
  // The reference hull: original vertices, margin 0, never optimised.
  m_exactHull = new btConvexHullShape();
  for (const Vec3& v : m_exact_O.vertices) m_exactHull->addPoint(detail::toBt(v), false);
  m_exactHull->setMargin(0);
  m_exactHull->recalcLocalAabb();

  Vec3 lo = m_exact_O.vertices.front(), hi = lo;
  for (const Vec3& v : m_exact_O.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (std::size_t i = 0; i < m_points_O.size(); ++i) {
    lo = lo.cwiseMin(m_points_O[i]);
    hi = hi.cwiseMax(m_points_O[i]);
  }
  m_localAabbMin = detail::toBt(lo);
  m_localAabbMax = detail::toBt(hi);

  m_narrow = std::make_unique<NarrowData>();
  Obstacle o;
  o.name = name;
  o.polyhedron_W = m_exact_O;
  o.convex = convex;
  o.surface_W = surface_O;
  o.samples.points = m_points_O;
  o.samples.covering_radius = covering_radius;
  o.samples.covering_radius_is_bound = covering_radius_is_bound;
  o.aabb_min_W = lo;
  o.aabb_max_W = hi;
  m_narrow->scene.obstacles.push_back(std::move(o));
  m_narrow->index = PointIndex(m_narrow->scene);
  m_narrow->shape = narrow::makeObstacleShape(m_narrow->scene.obstacles[0]);
}

btSampledObstacleShape::~btSampledObstacleShape() { delete m_exactHull; }

btSampledObstacleShape::btSampledObstacleShape(CloudTag, const Obstacle& cloud, int obstacle_index)
    : m_points_O(cloud.samples.points),
      m_coveringRadius(0.0),
      m_coveringRadiusIsBound(true),
      m_obstacleIndex(obstacle_index),
      m_isPointCloud(true),
      m_pointRadius(*cloud.cloud_radius) {
  const std::string what = "btSampledObstacleShape '" + cloud.name + "'";
  if (m_points_O.empty()) fail(what, "no points");
  m_shapeType = kSampledObstacleShapeType;
  m_exactHull = new btConvexHullShape();
  for (std::size_t i = 0; i < m_points_O.size(); ++i)
    m_exactHull->addPoint(detail::toBt(m_points_O[i]), false);
  m_exactHull->setMargin(0);
  m_exactHull->recalcLocalAabb();
  m_localAabbMin = detail::toBt(cloud.aabb_min_W);  // the balls' AABB
  m_localAabbMax = detail::toBt(cloud.aabb_max_W);
  m_narrow = std::make_unique<NarrowData>();
  m_narrow->scene.obstacles.push_back(cloud);
  m_narrow->index = PointIndex(m_narrow->scene);
  m_narrow->shape = narrow::makeObstacleShape(m_narrow->scene.obstacles[0]);
}

std::unique_ptr<btSampledObstacleShape> btSampledObstacleShape::fromObstacle(
    const Obstacle& obstacle, int obstacle_index) {
  if (obstacle.cloud_radius)
    return std::unique_ptr<btSampledObstacleShape>(
        new btSampledObstacleShape(CloudTag{}, obstacle, obstacle_index));
  return std::make_unique<btSampledObstacleShape>(
      obstacle.samples.points, obstacle.samples.covering_radius,
      obstacle.samples.covering_radius_is_bound, obstacle.polyhedron_W, obstacle_index,
      obstacle.name, obstacle.surface_W, obstacle.convex);
}

std::unique_ptr<btSampledObstacleShape> btSampledObstacleShape::box(const btVector3& half_extents,
                                                                    int subdivisions,
                                                                    int obstacle_index) {
  Obb box;
  box.half_extents = detail::toEigen(half_extents);
  PolygonMesh mesh;
  mesh.vertices.resize(8);
  // Corner i takes the sign given by bit k of i along axis k; faces are CCW seen from outside.
  for (int i = 0; i < 8; ++i) {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = ((i >> k) & 1 ? 1.0 : -1.0) * box.half_extents[k];
    mesh.vertices[i] = v;
  }
  mesh.faces = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3}, {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  SamplingOptions opts;
  opts.subdivisions = subdivisions;
  SurfaceSamples s = sampleSurface(mesh, opts, "btSampledObstacleShape::box");
  Polyhedron exact = Polyhedron::fromObb(box);
  exact.vertices = mesh.vertices;
  return std::make_unique<btSampledObstacleShape>(std::move(s.points), s.covering_radius,
                                                  s.covering_radius_is_bound, std::move(exact),
                                                  obstacle_index, "box", mesh, true);
}

void btSampledObstacleShape::getAabb(const btTransform& t, btVector3& aabbMin,
                                     btVector3& aabbMax) const {
  btTransformAabb(m_localAabbMin, m_localAabbMax, getMargin(), t, aabbMin, aabbMax);
}

void btSampledObstacleShape::calculateLocalInertia(btScalar, btVector3& inertia) const {
  inertia.setValue(0, 0, 0);
}

}  // namespace manipcd
