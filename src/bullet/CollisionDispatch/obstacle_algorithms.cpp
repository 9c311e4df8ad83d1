#include "bullet/CollisionDispatch/obstacle_algorithms.h"

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include "bullet/convert.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

namespace manipcd::detail {

void btObstaclePlaneCollisionAlgorithm::processCollision(const btCollisionObjectWrapper* body0Wrap,
                                                         const btCollisionObjectWrapper* body1Wrap,
                                                         const btDispatcherInfo&,
                                                         btManifoldResult* resultOut) {
  if (!m_manifold) return;
  const btCollisionObjectWrapper* obstacleWrap = m_swapped ? body1Wrap : body0Wrap;
  const btCollisionObjectWrapper* planeWrap = m_swapped ? body0Wrap : body1Wrap;
  const auto* obstacle =
      static_cast<const btSampledObstacleShape*>(obstacleWrap->getCollisionShape());
  const auto* plane = static_cast<const btStaticPlaneShape*>(planeWrap->getCollisionShape());
  resultOut->setPersistentManifold(m_manifold);
  const btTransform& X_WP = planeWrap->getWorldTransform();
  const btVector3 n_W = X_WP.getBasis() * plane->getPlaneNormal();
  const btVector3 p0_W = X_WP * (plane->getPlaneNormal() * plane->getPlaneConstant());
  const btTransform& X_WO = obstacleWrap->getWorldTransform();
  const btScalar threshold = m_manifold->getContactBreakingThreshold();
  for (const Vec3& v_O : obstacle->exact_O().vertices) {
    const btVector3 v_W = X_WO * toBt(v_O);
    const btScalar d = n_W.dot(v_W - p0_W);
    if (d < threshold) resultOut->addContactPoint(n_W, v_W - n_W * d, d);
  }
  resultOut->refreshContactPoints();
}

btObstacleObstacleCollisionAlgorithm::~btObstacleObstacleCollisionAlgorithm() {
  // The child shares our manifold: it goes first, the manifold with the base.
  if (m_child) {
    m_child->~btCollisionAlgorithm();
    m_dispatcher->freeCollisionAlgorithm(m_child);
  }
}

void btObstacleObstacleCollisionAlgorithm::processCollision(
    const btCollisionObjectWrapper* body0Wrap, const btCollisionObjectWrapper* body1Wrap,
    const btDispatcherInfo& info, btManifoldResult* resultOut) {
  if (!m_manifold || !m_hulls) return;
  const btConvexHullShape* h0 = hullOf(body0Wrap);
  const btConvexHullShape* h1 = hullOf(body1Wrap);
  if (!h0 || !h1) return;  // an obstacle of another world: no physics hull, no contact
  const btCollisionObjectWrapper w0(body0Wrap, h0, body0Wrap->getCollisionObject(),
                                    body0Wrap->getWorldTransform(), -1, -1);
  const btCollisionObjectWrapper w1(body1Wrap, h1, body1Wrap->getCollisionObject(),
                                    body1Wrap->getWorldTransform(), -1, -1);
  if (!m_child)
    m_child = m_dispatcher->findAlgorithm(&w0, &w1, m_manifold, BT_CONTACT_POINT_ALGORITHMS);
  if (!m_child) return;
  resultOut->setPersistentManifold(m_manifold);
  const btCollisionObjectWrapper* saved0 = resultOut->getBody0Wrap();
  const btCollisionObjectWrapper* saved1 = resultOut->getBody1Wrap();
  resultOut->setBody0Wrap(&w0);
  resultOut->setBody1Wrap(&w1);
  m_child->processCollision(&w0, &w1, info, resultOut);
  resultOut->setBody0Wrap(saved0);
  resultOut->setBody1Wrap(saved1);
  resultOut->refreshContactPoints();
}

}  // namespace manipcd::detail
