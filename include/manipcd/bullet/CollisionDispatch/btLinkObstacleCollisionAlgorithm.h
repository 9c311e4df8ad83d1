// Algorithm 1 of the paper as a Bullet narrow phase: a link polyhedron against a sampled obstacle.
#pragma once

#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <vector>

#include "manipcd/collision/checker.h"

class btPersistentManifold;

namespace manipcd {

/// Collision algorithm for (btLinkPolyhedronShape, btSampledObstacleShape), either order.
///
/// processCollision tests every obstacle sample against the link's half-spaces (for a box link,
/// the same point-in-box kernel as Checker's method kPoints, so verdicts match bit for bit) and
/// reports each sample inside the closed link as a contact in Bullet's convention, with the
/// manifold's body0 = link (A) and body1 = obstacle (B): the point lies on the obstacle (the
/// sample, world frame), the unit normal points from the obstacle toward the link (minus the
/// outward normal of the link face nearest to the sample), and depth = -(that face's slack)
/// <= 0 (penetration). Bullet rebuilds the point on the link as p + normal * depth. The contact's
/// shape identifier on the obstacle side carries the sample index.
///
/// The full contact list of the last call is kept in contacts() (a manifold holds 4 points and
/// drops or merges the rest). The manifold is a summary: it is cleared at every call (each call
/// recomputes everything, so no contact of an earlier pose survives) and receives the contacts
/// shallowest first, so the deepest one, added last, is always kept.
///
/// Margins of both shapes are ignored (they must be 0 anyway). Obstacle local scaling must be 1.
class btLinkObstacleCollisionAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  /// `swapped`: body0Wrap is the obstacle and body1Wrap the link.
  btLinkObstacleCollisionAlgorithm(btPersistentManifold* manifold,
                                   const btCollisionAlgorithmConstructionInfo& ci,
                                   const btCollisionObjectWrapper* body0Wrap,
                                   const btCollisionObjectWrapper* body1Wrap, bool swapped);
  ~btLinkObstacleCollisionAlgorithm() override;

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap,
                        const btDispatcherInfo& dispatchInfo, btManifoldResult* resultOut) override;
  /// Not used by anything in Bullet 3.24: always 1 (no time of impact).
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifoldArray) override;

  /// Every sample inside the link at the last processCollision, in sample order. Contact::link
  /// and Contact::obstacle are the shapes' linkIndex()/obstacleIndex(); point is the sample
  /// index; p_W, normal_W, depth as described above (Checker's kPoints convention).
  const std::vector<Contact>& contacts() const { return m_contacts; }
  bool colliding() const { return !m_contacts.empty(); }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0Wrap,
                                                   const btCollisionObjectWrapper* body1Wrap) override;
  };

  /// Registers the algorithm on an existing dispatcher, for both pair orders, in the contact
  /// table (performDiscreteCollisionDetection) and the closest-points table (contactTest,
  /// contactPairTest). Call it after constructing the dispatcher and before the first step (the
  /// dispatcher copies its tables from the configuration at construction). Throws Error when the
  /// configuration's algorithm pool has slots smaller than this algorithm (Bullet only asserts
  /// that in debug builds and overflows the slot in release): use btManipcdCollisionConfiguration
  /// or set btDefaultCollisionConstructionInfo::m_customCollisionAlgorithmMaxElementSize.
  static void registerAlgorithm(btCollisionDispatcher* dispatcher);

 private:
  bool m_ownManifold = false;
  btPersistentManifold* m_manifoldPtr = nullptr;
  bool m_swapped = false;
  std::vector<Contact> m_contacts;
};

}  // namespace manipcd
