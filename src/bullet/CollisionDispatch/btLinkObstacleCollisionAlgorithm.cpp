#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <typeinfo>
#include <new>

#include "bullet/CollisionDispatch/link_box.h"
#include "bullet/CollisionDispatch/pool_check.h"
#include "bullet/CollisionShapes/narrow_data.h"
#include "bullet/convert.h"
#include "collision/narrow_phase/narrow_phase.h"
#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

namespace manipcd {

btLinkObstacleCollisionAlgorithm::btLinkObstacleCollisionAlgorithm(
    btPersistentManifold* manifold, const btCollisionAlgorithmConstructionInfo& ci,
    const btCollisionObjectWrapper* body0Wrap, const btCollisionObjectWrapper* body1Wrap,
    bool swapped, LinkObstacleTest test)
    : btActivatingCollisionAlgorithm(ci, body0Wrap, body1Wrap),
      m_manifoldPtr(manifold),
      m_swapped(swapped),
      m_test(test) {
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

namespace {

narrow::Mode narrowMode(LinkObstacleTest test) {
  return test == LinkObstacleTest::kExact    ? narrow::Mode::kExact
         : test == LinkObstacleTest::kPoints ? narrow::Mode::kPoints
                                             : narrow::Mode::kCertified;
}

// The pair's contacts in the obstacle frame O, from Checker's narrow phase: a link box against the
// obstacle's samples and exact shape in `mode`, a link without an OBB by the paper's point test
// against its half-spaces. `candidates`: the samples that may be in the box (a superset), when the
// GPU has already said so.
std::vector<Contact> contactsInObstacleFrame(const btLinkPolyhedronShape& link,
                                             const btSampledObstacleShape& obstacle,
                                             const Iso3& X_OL, narrow::Mode mode,
                                             const std::vector<std::int64_t>* candidates) {
  const int link_index = link.linkIndex(), obstacle_index = obstacle.obstacleIndex();
  std::vector<Contact> contacts;
  if (const std::optional<Obb>& obb_L = link.obb_L()) {
    const raw::BoxW<double> b = toRawBox(obb_L->transformed(X_OL));
    const btSampledObstacleShape::NarrowData& data = obstacle.narrow();
    narrow::Samples samples = data.samples();
    if (candidates) {
      samples.candidates = *candidates;
      samples.use_candidates = true;
    }
    Result r;
    narrow::decidePair(b, data.shape, samples, {mode, ContactMode::kAll, std::size_t(1) << 20},
                       link_index, obstacle_index, r);
    contacts = std::move(r.contacts);
  } else {
    narrow::polyhedronSampleContacts(link.polyhedron_L().transformed(X_OL), obstacle.points_O(),
                                     link_index, obstacle_index, contacts);
  }
  return contacts;
}

// Which contacts the result is handed, shallowest first, so that the deepest contact, added
// last, is never replaced or sorted out of the manifold's 4-point cache. A result of a subclass
// (contactPairTest's bridge to a user callback, a user's own result: `every`) gets every contact.
// The dispatcher's own btManifoldResult only feeds the manifold, whose every insertion beyond 4
// sorts its cache (about 0.1 us each: 10 us per colliding step of scene 2, whose pairs carry
// ~86 contacts), so it gets the candidates the cache's area rule picks from: the deepest
// contact and the extreme contacts along the world axes (at most 7). contacts() keeps all.
std::vector<std::size_t> contactsToReport(const std::vector<Contact>& contacts, bool every) {
  std::vector<std::size_t> pick;
  if (every) {
    pick.resize(contacts.size());
    std::iota(pick.begin(), pick.end(), std::size_t{0});
  } else if (!contacts.empty()) {
    std::size_t deepest = 0;
    std::array<std::size_t, 6> extreme{};
    for (std::size_t i = 1; i < contacts.size(); ++i) {
      const Contact& c = contacts[i];
      if (c.depth < contacts[deepest].depth) deepest = i;
      for (int k = 0; k < 3; ++k) {
        if (c.p_W[k] < contacts[extreme[2 * k]].p_W[k]) extreme[2 * k] = i;
        if (c.p_W[k] > contacts[extreme[2 * k + 1]].p_W[k]) extreme[2 * k + 1] = i;
      }
    }
    pick.push_back(deepest);
    for (std::size_t e : extreme)
      if (std::find(pick.begin(), pick.end(), e) == pick.end()) pick.push_back(e);
  }
  std::stable_sort(pick.begin(), pick.end(), [&](std::size_t a, std::size_t b) {
    return contacts[a].depth > contacts[b].depth;
  });
  return pick;
}

}  // namespace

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
  // With O = W (scene obstacles) this is X_WL itself, so the box equals Checker's.
  const Iso3 X_OL = detail::linkInObstacle(linkWrap->getWorldTransform(), X_WO_bt);
  // Inside btGpuCollisionDispatcher's step the GPU has already said which samples may be in the
  // box (a superset); the narrow phase scans only those, so the contacts are the same.
  const auto* gpu = dynamic_cast<const btGpuCollisionDispatcher*>(m_dispatcher);
  const std::vector<std::int64_t>* candidates =
      gpu ? gpu->stepCandidates(linkWrap->getCollisionObject(), obstacleWrap->getCollisionObject())
          : nullptr;
  m_contacts = contactsInObstacleFrame(*link, *obstacle, X_OL, narrowMode(m_test), candidates);
  if (!detail::isIdentity(X_WO_bt)) {
    const Iso3 X_WO = detail::toEigen(X_WO_bt);
    for (Contact& c : m_contacts) {
      c.p_W = X_WO * c.p_W;
      c.normal_W = X_WO.linear() * c.normal_W;
    }
  }

  for (std::size_t idx :
       contactsToReport(m_contacts, typeid(*resultOut) != typeid(btManifoldResult))) {
    const Contact& c = m_contacts[idx];
    const int sample = static_cast<int>(c.point);
    // Identifiers follow the wrapper order (body0Wrap = A); the obstacle side carries the sample.
    if (m_swapped) resultOut->setShapeIdentifiersA(-1, sample);
    else resultOut->setShapeIdentifiersB(-1, sample);
    resultOut->addContactPoint(detail::toBt(c.normal_W), detail::toBt(c.p_W), c.depth);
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
                                                    m_swapped, test);
}

void btLinkObstacleCollisionAlgorithm::registerAlgorithm(btCollisionDispatcher* dispatcher,
                                                         LinkObstacleTest test) {
  detail::requirePoolSlot(dispatcher, sizeof(btLinkObstacleCollisionAlgorithm),
                             "btLinkObstacleCollisionAlgorithm");
  // Live as long as any dispatcher that holds them: the program. One pair per test.
  static CreateFunc funcs[3][2];
  static const bool filled = [] {
    for (int t = 0; t < 3; ++t)
      for (int s = 0; s < 2; ++s) {
        funcs[t][s].test = static_cast<LinkObstacleTest>(t);
        funcs[t][s].m_swapped = s == 1;
      }
    return true;
  }();
  (void)filled;
  CreateFunc* normal = &funcs[static_cast<int>(test)][0];
  CreateFunc* swapped = &funcs[static_cast<int>(test)][1];
  const int L = kLinkPolyhedronShapeType, O = kSampledObstacleShapeType;
  dispatcher->registerCollisionCreateFunc(L, O, normal);
  dispatcher->registerCollisionCreateFunc(O, L, swapped);
  dispatcher->registerClosestPointsCreateFunc(L, O, normal);
  dispatcher->registerClosestPointsCreateFunc(O, L, swapped);
}

}  // namespace manipcd
