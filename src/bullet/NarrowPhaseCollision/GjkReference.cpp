#include "manipcd/bullet/NarrowPhaseCollision/GjkReference.h"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "bullet/convert.h"
#include "manipcd/core/error.h"

namespace manipcd {

GjkDistance gjkSignedDistance(const btConvexShape& a, const Iso3& X_WA, const btConvexShape& b,
                              const Iso3& X_WB) {
  if (a.getMargin() != 0 || b.getMargin() != 0)
    fail("gjkSignedDistance", "shape margins must be 0 for a reference query (got " +
                                  std::to_string(a.getMargin()) + " and " +
                                  std::to_string(b.getMargin()) + ")");
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  // btGjkPairDetector only reads the shapes (support functions).
  btGjkPairDetector gjk(const_cast<btConvexShape*>(&a), const_cast<btConvexShape*>(&b), &simplex,
                        &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = detail::toBt(X_WA);
  input.m_transformB = detail::toBt(X_WB);
  input.m_maximumDistanceSquared = BT_LARGE_FLOAT;
  btPointCollector out;
  gjk.getClosestPoints(input, out, nullptr);
  GjkDistance r;
  r.valid = out.m_hasResult;
  r.distance = out.m_distance;
  r.p_on_b_W = detail::toEigen(out.m_pointInWorld);
  r.normal_on_b_W = detail::toEigen(out.m_normalOnBInWorld);
  return r;
}

std::unique_ptr<btConvexHullShape> makeReferenceHull(std::span<const Vec3> vertices) {
  if (vertices.size() < 4) fail("makeReferenceHull", "needs at least 4 vertices");
  auto hull = std::make_unique<btConvexHullShape>();
  for (const Vec3& v : vertices) hull->addPoint(detail::toBt(v), false);
  hull->setMargin(0);
  hull->recalcLocalAabb();
  return hull;
}

}  // namespace manipcd
