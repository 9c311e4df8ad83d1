// The two algorithms ManipulatorDynamicsWorld adds to btManipcdCollisionConfiguration's table for
// the physics of obstacles among themselves: a dynamic obstacle on the ground plane, and two
// obstacles against each other. Every contact that involves a link still comes from
// btLinkObstacleCollisionAlgorithm.
#pragma once

#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <new>
#include <unordered_map>

class btConvexHullShape;

namespace manipcd::detail {

/// What both algorithms share: one persistent manifold for the pair (when the dispatcher says the
/// pair needs collision), no time of impact.
class btSingleManifoldAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  btSingleManifoldAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                            const btCollisionObjectWrapper* body0Wrap,
                            const btCollisionObjectWrapper* body1Wrap, const btCollisionObject* a,
                            const btCollisionObject* b)
      : btActivatingCollisionAlgorithm(ci, body0Wrap, body1Wrap) {
    if (m_dispatcher->needsCollision(a, b)) m_manifold = m_dispatcher->getNewManifold(a, b);
  }
  ~btSingleManifoldAlgorithm() override {
    if (m_manifold) m_dispatcher->releaseManifold(m_manifold);
  }
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifoldArray) override {
    if (m_manifold) manifoldArray.push_back(m_manifold);
  }

 protected:
  btPersistentManifold* m_manifold = nullptr;
};

/// A dynamic obstacle's exact solid (btSampledObstacleShape::exact_O()) resting on a
/// btStaticPlaneShape: each vertex of the solid below the plane (or within the manifold's
/// breaking threshold above it) is one contact. The manifold is always (obstacle, plane): the
/// normal is the plane's, pointing from the plane toward the obstacle, and the point lies on the
/// plane. `swapped`: body0Wrap is the plane.
class btObstaclePlaneCollisionAlgorithm : public btSingleManifoldAlgorithm {
 public:
  btObstaclePlaneCollisionAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                                    const btCollisionObjectWrapper* body0Wrap,
                                    const btCollisionObjectWrapper* body1Wrap, bool swapped)
      : btSingleManifoldAlgorithm(ci, body0Wrap, body1Wrap,
                                  (swapped ? body1Wrap : body0Wrap)->getCollisionObject(),
                                  (swapped ? body0Wrap : body1Wrap)->getCollisionObject()),
        m_swapped(swapped) {}

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap, const btDispatcherInfo&,
                        btManifoldResult* resultOut) override;

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    btCollisionAlgorithm* CreateCollisionAlgorithm(
        btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0Wrap,
        const btCollisionObjectWrapper* body1Wrap) override {
      void* mem =
          ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btObstaclePlaneCollisionAlgorithm));
      return new (mem) btObstaclePlaneCollisionAlgorithm(ci, body0Wrap, body1Wrap, m_swapped);
    }
  };

 private:
  bool m_swapped = false;
};

/// Two obstacles, at least one dynamic (the world's filter groups never pair two static ones):
/// Bullet's own convex-convex algorithm (GJK, then clipping of the polyhedral faces, so a resting
/// face gets a full manifold) on each obstacle's exact solid. The solids are the physics hulls the
/// world keeps per shape (`hulls`), in the obstacle frame, which the wrappers place at the bodies'
/// transforms. A shape without a hull (an obstacle of another world) gets no contact.
class btObstacleObstacleCollisionAlgorithm : public btSingleManifoldAlgorithm {
 public:
  using HullOf = std::unordered_map<const btCollisionShape*, const btConvexHullShape*>;

  btObstacleObstacleCollisionAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                                       const btCollisionObjectWrapper* body0Wrap,
                                       const btCollisionObjectWrapper* body1Wrap,
                                       const HullOf* hulls)
      : btSingleManifoldAlgorithm(ci, body0Wrap, body1Wrap, body0Wrap->getCollisionObject(),
                                  body1Wrap->getCollisionObject()),
        m_hulls(hulls) {}
  ~btObstacleObstacleCollisionAlgorithm() override;

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap, const btDispatcherInfo& info,
                        btManifoldResult* resultOut) override;

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    const HullOf* hulls = nullptr;
    btCollisionAlgorithm* CreateCollisionAlgorithm(
        btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0Wrap,
        const btCollisionObjectWrapper* body1Wrap) override {
      void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(
          sizeof(btObstacleObstacleCollisionAlgorithm));
      return new (mem) btObstacleObstacleCollisionAlgorithm(ci, body0Wrap, body1Wrap, hulls);
    }
  };

 private:
  const btConvexHullShape* hullOf(const btCollisionObjectWrapper* w) const {
    const auto it = m_hulls->find(w->getCollisionShape());
    return it == m_hulls->end() ? nullptr : it->second;
  }
  const HullOf* m_hulls = nullptr;
  btCollisionAlgorithm* m_child = nullptr;
};

}  // namespace manipcd::detail
