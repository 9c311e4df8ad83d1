#include "manipcd/bullet/CollisionDispatch/btLinkPairCollisionAlgorithm.h"

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <new>

#include "bullet/CollisionDispatch/pool_check.h"
#include "bullet/convert.h"
#include "collision/link_box_chain.h"
#include "collision/narrow_phase/narrow_phase.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/geometry/lp_intersection.h"

namespace manipcd {

btLinkPairCollisionAlgorithm::btLinkPairCollisionAlgorithm(
    btPersistentManifold* manifold, const btCollisionAlgorithmConstructionInfo& ci,
    const btCollisionObjectWrapper* body0Wrap, const btCollisionObjectWrapper* body1Wrap,
    SelfPairTest test)
    : btActivatingCollisionAlgorithm(ci, body0Wrap, body1Wrap),
      m_manifoldPtr(manifold),
      m_test(test) {
  const btCollisionObject* a = body0Wrap->getCollisionObject();
  const btCollisionObject* b = body1Wrap->getCollisionObject();
  if (!m_manifoldPtr && m_dispatcher->needsCollision(a, b)) {
    m_manifoldPtr = m_dispatcher->getNewManifold(a, b);
    m_ownManifold = true;
  }
}

btLinkPairCollisionAlgorithm::~btLinkPairCollisionAlgorithm() {
  if (m_ownManifold && m_manifoldPtr) m_dispatcher->releaseManifold(m_manifoldPtr);
}

void btLinkPairCollisionAlgorithm::processCollision(const btCollisionObjectWrapper* body0Wrap,
                                                    const btCollisionObjectWrapper* body1Wrap,
                                                    const btDispatcherInfo&,
                                                    btManifoldResult* resultOut) {
  m_contact.reset();
  if (!m_manifoldPtr) return;
  const auto* a = static_cast<const btLinkPolyhedronShape*>(body0Wrap->getCollisionShape());
  const auto* b = static_cast<const btLinkPolyhedronShape*>(body1Wrap->getCollisionShape());
  resultOut->setPersistentManifold(m_manifoldPtr);
  m_manifoldPtr->clearManifold();

  const Iso3 X_WA = detail::toEigen(body0Wrap->getWorldTransform());
  const Iso3 X_WB = detail::toEigen(body1Wrap->getWorldTransform());
  // Boxes are moved as Obbs first, exactly as Checker does, so the LP sees the same planes.
  const bool boxes = a->obb_L() && b->obb_L();
  std::optional<Obb> box_A, box_B;
  if (boxes) {
    box_A = a->obb_L()->transformed(X_WA);
    box_B = b->obb_L()->transformed(X_WB);
  }
  const Polyhedron P_A = boxes ? Polyhedron::fromObb(*box_A) : a->polyhedron_L().transformed(X_WA);
  const Polyhedron P_B = boxes ? Polyhedron::fromObb(*box_B) : b->polyhedron_L().transformed(X_WB);
  if (m_test == SelfPairTest::kExact && boxes) {
    Result r;
    if (!narrow::decideSelfPair(toRawBox(*box_A), toRawBox(*box_B), narrow::Mode::kExact, false,
                                ContactMode::kPerPair, a->linkIndex(), b->linkIndex(), r))
      return;
    m_contact = r.contacts.front();
    const Contact& c = *m_contact;
    resultOut->addContactPoint(detail::toBt(c.normal_W), detail::toBt(c.p_W), c.depth);
    if (m_ownManifold) resultOut->refreshContactPoints();
    return;
  }
  const bool use_sat = m_test == SelfPairTest::kSat && boxes;
  if (use_sat && !obbsOverlapSat(*box_A, *box_B)) return;
  const IntersectionResult r = intersectPolyhedra(P_A, P_B);
  if (!use_sat && !r.intersecting) return;

  Vec3 c_A = Vec3::Zero(), c_B = Vec3::Zero();
  for (const Vec3& v : P_A.vertices) c_A += v;
  for (const Vec3& v : P_B.vertices) c_B += v;
  c_A /= static_cast<double>(P_A.vertices.size());
  c_B /= static_cast<double>(P_B.vertices.size());
  Vec3 normal = c_A - c_B;
  normal = normal.norm() > 0 ? Vec3(normal.normalized()) : Vec3::UnitZ();
  Contact c;
  c.link = a->linkIndex();
  c.other_link = b->linkIndex();
  c.p_W = r.witness;
  c.normal_W = normal;
  c.depth = std::min(r.depth, 0.0);
  m_contact = c;
  resultOut->addContactPoint(detail::toBt(c.normal_W), detail::toBt(c.p_W), c.depth);
  if (m_ownManifold) resultOut->refreshContactPoints();
}

void btLinkPairCollisionAlgorithm::getAllContactManifolds(btManifoldArray& manifoldArray) {
  if (m_manifoldPtr && m_ownManifold) manifoldArray.push_back(m_manifoldPtr);
}

btCollisionAlgorithm* btLinkPairCollisionAlgorithm::CreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0Wrap,
    const btCollisionObjectWrapper* body1Wrap) {
  void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btLinkPairCollisionAlgorithm));
  return new (mem) btLinkPairCollisionAlgorithm(ci.m_manifold, ci, body0Wrap, body1Wrap, test);
}

void btLinkPairCollisionAlgorithm::registerAlgorithm(btCollisionDispatcher* dispatcher,
                                                     SelfPairTest test) {
  detail::requirePoolSlot(dispatcher, sizeof(btLinkPairCollisionAlgorithm),
                             "btLinkPairCollisionAlgorithm");
  static CreateFunc funcs[3];
  static const bool filled = [] {
    for (int t = 0; t < 3; ++t) funcs[t].test = static_cast<SelfPairTest>(t);
    return true;
  }();
  (void)filled;
  CreateFunc* f = &funcs[static_cast<int>(test)];
  const int L = kLinkPolyhedronShapeType;
  dispatcher->registerCollisionCreateFunc(L, L, f);
  dispatcher->registerClosestPointsCreateFunc(L, L, f);
}

}  // namespace manipcd
