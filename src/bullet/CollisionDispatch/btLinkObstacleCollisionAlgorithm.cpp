#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <algorithm>
#include <new>
#include <numeric>

#include "bullet/CollisionDispatch/link_box.h"
#include "bullet/CollisionDispatch/pool_check.h"
#include "bullet/convert.h"
#include "collision/point_box_kernel.h"
#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

namespace manipcd {

btLinkObstacleCollisionAlgorithm::btLinkObstacleCollisionAlgorithm(
    btPersistentManifold* manifold, const btCollisionAlgorithmConstructionInfo& ci,
    const btCollisionObjectWrapper* body0Wrap, const btCollisionObjectWrapper* body1Wrap,
    bool swapped)
    : btActivatingCollisionAlgorithm(ci, body0Wrap, body1Wrap),
      m_manifoldPtr(manifold),
      m_swapped(swapped) {
  const btCollisionObject* link = (swapped ? body1Wrap : body0Wrap)->getCollisionObject();
  const btCollisionObject* obstacle = (swapped ? body0Wrap : body1Wrap)->getCollisionObject();
  // Our manifold is always (link, obstacle), whatever order the broadphase paired them in.
  if (!m_manifoldPtr && m_dispatcher->needsCollision(link, obstacle)) {
    m_manifoldPtr = m_dispatcher->getNewManifold(link, obstacle);
    m_ownManifold = true;
  }
}

btLinkObstacleCollisionAlgorithm::~btLinkObstacleCollisionAlgorithm() {
  if (m_ownManifold && m_manifoldPtr) m_dispatcher->releaseManifold(m_manifoldPtr);
}

void btLinkObstacleCollisionAlgorithm::processCollision(const btCollisionObjectWrapper* body0Wrap,
                                                        const btCollisionObjectWrapper* body1Wrap,
                                                        const btDispatcherInfo&,
                                                        btManifoldResult* resultOut) {
  m_contacts.clear();
  if (!m_manifoldPtr) return;
  const btCollisionObjectWrapper* linkWrap = m_swapped ? body1Wrap : body0Wrap;
  const btCollisionObjectWrapper* obstacleWrap = m_swapped ? body0Wrap : body1Wrap;
  const auto* link = static_cast<const btLinkPolyhedronShape*>(linkWrap->getCollisionShape());
  const auto* obstacle =
      static_cast<const btSampledObstacleShape*>(obstacleWrap->getCollisionShape());
  btAssert(link->getShapeType() == kLinkPolyhedronShapeType);
  btAssert(obstacle->getShapeType() == kSampledObstacleShapeType);

  // Needed before addContactPoint, and by contactPairTest's bridged result.
  resultOut->setPersistentManifold(m_manifoldPtr);
  m_manifoldPtr->clearManifold();

  const btTransform& X_WO_bt = obstacleWrap->getWorldTransform();
  const bool obstacle_at_origin = bt_convert::isIdentity(X_WO_bt);
  const Iso3 X_WO = bt_convert::toEigen(X_WO_bt);
  // With O = W (scene obstacles) this is X_WL itself, so the box equals Checker's.
  const Iso3 X_OL = bt_detail::linkInObstacle(linkWrap->getWorldTransform(), X_WO_bt);
  const Mat3 R_WO = X_WO.linear();
  const PointsSoA& pts = obstacle->points_O();
  const std::size_t n = pts.size();
  auto world = [&](const Vec3& v_O) { return obstacle_at_origin ? v_O : Vec3(X_WO * v_O); };
  auto worldDir = [&](const Vec3& v_O) { return obstacle_at_origin ? v_O : Vec3(R_WO * v_O); };

  if (const std::optional<Obb>& obb_L = link->obb_L()) {
    const raw::BoxW<double> b = toRawBox(obb_L->transformed(X_OL));
    // Inside btGpuCollisionDispatcher's step the GPU has already said which samples may be in
    // the box (a superset); the exact test below decides, so the contacts are the same.
    const auto* gpu = dynamic_cast<const btGpuCollisionDispatcher*>(m_dispatcher);
    const std::vector<std::int64_t>* cand =
        gpu ? gpu->stepCandidates(linkWrap->getCollisionObject(), obstacleWrap->getCollisionObject()) : nullptr;
    const std::size_t m = cand ? cand->size() : n;
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t i = cand ? static_cast<std::size_t>((*cand)[j]) : j;
      if (!raw::pointInBox(b, pts.x[i], pts.y[i], pts.z[i])) continue;
      int face = 0;
      const double slack = raw::smallestSlack(b, pts.x[i], pts.y[i], pts.z[i], &face);
      const int k = face / 2;
      const double sign = (face % 2 == 0) ? 1.0 : -1.0;
      Contact c;
      c.link = link->linkIndex();
      c.obstacle = obstacle->obstacleIndex();
      c.point = static_cast<std::int64_t>(i);
      c.p_W = world(pts[i]);
      c.normal_W = worldDir(-sign * Vec3(b.axis[k][0], b.axis[k][1], b.axis[k][2]));
      c.depth = -slack;
      m_contacts.push_back(c);
    }
  } else {
    const Polyhedron P_O = link->polyhedron_L().transformed(X_OL);
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Index face = 0;
      const double slack = (P_O.A * pts[i] - P_O.b).maxCoeff(&face);
      if (slack > 0) continue;
      Contact c;
      c.link = link->linkIndex();
      c.obstacle = obstacle->obstacleIndex();
      c.point = static_cast<std::int64_t>(i);
      c.p_W = world(pts[i]);
      c.normal_W = worldDir(-P_O.A.row(face).transpose());
      c.depth = slack;
      m_contacts.push_back(c);
    }
  }

  // The manifold summary: shallowest first, so the deepest contact, added last, is never
  // replaced or sorted out of the 4-point cache.
  std::vector<std::size_t> order(m_contacts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return m_contacts[a].depth > m_contacts[b].depth;
  });
  for (std::size_t idx : order) {
    const Contact& c = m_contacts[idx];
    const int sample = static_cast<int>(c.point);
    // Identifiers follow the wrapper order (body0Wrap = A); the obstacle side carries the sample.
    if (m_swapped) resultOut->setShapeIdentifiersA(-1, sample);
    else resultOut->setShapeIdentifiersB(-1, sample);
    resultOut->addContactPoint(bt_convert::toBt(c.normal_W), bt_convert::toBt(c.p_W), c.depth);
  }
  if (m_ownManifold) resultOut->refreshContactPoints();
}

void btLinkObstacleCollisionAlgorithm::getAllContactManifolds(btManifoldArray& manifoldArray) {
  if (m_manifoldPtr && m_ownManifold) manifoldArray.push_back(m_manifoldPtr);
}

btCollisionAlgorithm* btLinkObstacleCollisionAlgorithm::CreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0Wrap,
    const btCollisionObjectWrapper* body1Wrap) {
  void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btLinkObstacleCollisionAlgorithm));
  return new (mem) btLinkObstacleCollisionAlgorithm(ci.m_manifold, ci, body0Wrap, body1Wrap,
                                                    m_swapped);
}

void btLinkObstacleCollisionAlgorithm::registerAlgorithm(btCollisionDispatcher* dispatcher) {
  bt_detail::requirePoolSlot(dispatcher, sizeof(btLinkObstacleCollisionAlgorithm),
                             "btLinkObstacleCollisionAlgorithm");
  // Live as long as any dispatcher that holds them: the program.
  static CreateFunc normal;
  static CreateFunc swapped = [] {
    CreateFunc f;
    f.m_swapped = true;
    return f;
  }();
  const int L = kLinkPolyhedronShapeType, O = kSampledObstacleShapeType;
  dispatcher->registerCollisionCreateFunc(L, O, &normal);
  dispatcher->registerCollisionCreateFunc(O, L, &swapped);
  dispatcher->registerClosestPointsCreateFunc(L, O, &normal);
  dispatcher->registerClosestPointsCreateFunc(O, L, &swapped);
}

}  // namespace manipcd
