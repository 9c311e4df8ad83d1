// Self-collision of two robot links in Bullet: method 1 (LP) or the separating-axis test.
#pragma once

#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <optional>

#include "manipcd/collision/checker.h"

class btPersistentManifold;

namespace manipcd {

/// How a link pair is decided.
enum class SelfPairTest {
  kLp,   ///< method 1 (intersectPolyhedra, Farkas certificate when separated): any polyhedra
  kSat,  ///< obbsOverlapSat when both links are boxes (falls back to kLp otherwise)
  /// Checker's Method::kExact through the narrow phase when both links are boxes (falls back to
  /// kLp otherwise): the 15-axis SAT, and its least-overlap contact (normal from B toward A,
  /// depth = -overlap, the point on B below A's deepest corner).
  kExact,
};

/// Collision algorithm for (btLinkPolyhedronShape, btLinkPolyhedronShape): self-collision.
/// Which pairs are tested at all is the broadphase filter's business (ManipulatorWorld passes
/// only the set I). When the pair intersects, one contact is written (manifold body0 = link A,
/// body1 = link B): the point is the LP witness (a point inside both solids), depth = t* <= 0
/// (minus the radius of the largest ball inside both, not a penetration depth), and the normal is
/// the unit direction from B's centre toward A's (the LP gives no direction). The manifold is
/// cleared at every call.
class btLinkPairCollisionAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  btLinkPairCollisionAlgorithm(btPersistentManifold* manifold,
                               const btCollisionAlgorithmConstructionInfo& ci,
                               const btCollisionObjectWrapper* body0Wrap,
                               const btCollisionObjectWrapper* body1Wrap, SelfPairTest test);
  ~btLinkPairCollisionAlgorithm() override;

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap,
                        const btDispatcherInfo& dispatchInfo, btManifoldResult* resultOut) override;
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifoldArray) override;

  /// The contact of the last call (Contact::link = body0's link, other_link = body1's), if any.
  const std::optional<Contact>& contact() const { return m_contact; }
  bool colliding() const { return m_contact.has_value(); }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    SelfPairTest test = SelfPairTest::kLp;
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0Wrap,
                                                   const btCollisionObjectWrapper* body1Wrap) override;
  };

  /// Registers (link, link) in the contact and closest-points tables (see
  /// btLinkObstacleCollisionAlgorithm::registerAlgorithm for when to call it and the pool check).
  static void registerAlgorithm(btCollisionDispatcher* dispatcher,
                                SelfPairTest test = SelfPairTest::kLp);

 private:
  bool m_ownManifold = false;
  btPersistentManifold* m_manifoldPtr = nullptr;
  SelfPairTest m_test = SelfPairTest::kLp;
  std::optional<Contact> m_contact;
};

}  // namespace manipcd
