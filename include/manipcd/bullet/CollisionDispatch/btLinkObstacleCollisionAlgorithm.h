// Algorithm 1 of the paper as a Bullet narrow phase: a link polyhedron against a sampled obstacle.
#pragma once

#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <vector>

#include "manipcd/collision/checker.h"

class btPersistentManifold;

namespace manipcd {

/// How btLinkObstacleCollisionAlgorithm decides a pair: the Checker's modes (checker.h), through
/// the same narrow phase, so a Bullet world and a Checker give the same verdicts and contacts.
enum class LinkObstacleTest {
  kExact,      ///< the default: the exact geometry (Method::kExact)
  kPoints,     ///< the paper's Algorithm 1 (Method::kPoints)
  kCertified,  ///< Method::kPoints in certified mode (no miss, false alarms within ρ)
};

/// Collision algorithm for (btLinkPolyhedronShape, btSampledObstacleShape), either order.
///
/// processCollision decides the pair through the narrow phase that Checker uses (the link box
/// moved into the obstacle's frame, the obstacle's own sample index and exact shape), in the
/// mode of its CreateFunc (LinkObstacleTest), and reports Checker's contacts with every contact
/// mode kAll, in Bullet's convention with the manifold's body0 = link (A) and body1 = obstacle
/// (B): the point lies on the obstacle (world frame), the unit normal points from the obstacle
/// toward the link, depth <= 0 is the penetration; Bullet rebuilds the point on the link as p +
/// normal * depth. For a sample contact the shape identifier on the obstacle side carries the
/// sample index (-1 for the exact test's contact). A link that is a general polyhedron (no OBB)
/// gets the paper's point test against its half-spaces whatever the mode.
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
                                   const btCollisionObjectWrapper* body1Wrap, bool swapped,
                                   LinkObstacleTest test = LinkObstacleTest::kExact);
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

  /// The contacts of the last processCollision (Checker's, in its order). Contact::link and
  /// Contact::obstacle are the shapes' linkIndex()/obstacleIndex(); point is the sample index
  /// (-1 for the exact test's contact); p_W, normal_W, depth as described above.
  const std::vector<Contact>& contacts() const { return m_contacts; }
  bool colliding() const { return !m_contacts.empty(); }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0Wrap,
                                                   const btCollisionObjectWrapper* body1Wrap) override;
    LinkObstacleTest test = LinkObstacleTest::kExact;
  };

  /// Registers the algorithm on an existing dispatcher, for both pair orders, in the contact
  /// table (performDiscreteCollisionDetection) and the closest-points table (contactTest,
  /// contactPairTest). Call it after constructing the dispatcher and before the first step (the
  /// dispatcher copies its tables from the configuration at construction). Throws Error when the
  /// configuration's algorithm pool has slots smaller than this algorithm (Bullet only asserts
  /// that in debug builds and overflows the slot in release): use btManipcdCollisionConfiguration
  /// or set btDefaultCollisionConstructionInfo::m_customCollisionAlgorithmMaxElementSize.
  static void registerAlgorithm(btCollisionDispatcher* dispatcher,
                                LinkObstacleTest test = LinkObstacleTest::kExact);

 private:
  bool m_ownManifold = false;
  btPersistentManifold* m_manifoldPtr = nullptr;
  bool m_swapped = false;
  LinkObstacleTest m_test = LinkObstacleTest::kExact;
  std::vector<Contact> m_contacts;
};

}  // namespace manipcd
