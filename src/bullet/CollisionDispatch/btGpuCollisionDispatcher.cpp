#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>

#include "bullet/CollisionDispatch/link_box.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/gpu/point_set_query.h"

namespace manipcd {

btGpuCollisionDispatcher::btGpuCollisionDispatcher(btCollisionConfiguration* configuration)
    : btCollisionDispatcher(configuration), m_query(std::make_unique<gpu::PointSetQuery>()) {}

btGpuCollisionDispatcher::~btGpuCollisionDispatcher() = default;

bool btGpuCollisionDispatcher::usesGpu() const { return m_query->usesGpu(); }
const std::string& btGpuCollisionDispatcher::status() const { return m_query->status(); }

const std::vector<std::int64_t>* btGpuCollisionDispatcher::stepCandidates(
    const btCollisionObject* link, const btCollisionObject* obstacle) const {
  if (!m_inDispatch) return nullptr;
  const auto it = m_pairIndex.find({link, obstacle});
  return it == m_pairIndex.end() ? nullptr : &m_candidates[it->second];
}

void btGpuCollisionDispatcher::dispatchAllCollisionPairs(btOverlappingPairCache* pairCache,
                                                         const btDispatcherInfo& dispatchInfo,
                                                         btDispatcher* dispatcher) {
  m_pairIndex.clear();
  m_stats = {};
  if (m_query->usesGpu() && dispatchInfo.m_dispatchFunc == btDispatcherInfo::DISPATCH_DISCRETE) {
    std::vector<gpu::BoxQuery> queries;
    std::vector<PairKey> keys;
    const int n = pairCache->getNumOverlappingPairs();
    btBroadphasePair* pairs = n > 0 ? pairCache->getOverlappingPairArrayPtr() : nullptr;
    for (int i = 0; i < n; ++i) {
      const auto* a = static_cast<const btCollisionObject*>(pairs[i].m_pProxy0->m_clientObject);
      const auto* b = static_cast<const btCollisionObject*>(pairs[i].m_pProxy1->m_clientObject);
      if (b->getCollisionShape()->getShapeType() == kLinkPolyhedronShapeType) std::swap(a, b);
      if (a->getCollisionShape()->getShapeType() != kLinkPolyhedronShapeType ||
          b->getCollisionShape()->getShapeType() != kSampledObstacleShapeType)
        continue;
      if (!needsCollision(a, b)) continue;
      const auto* link = static_cast<const btLinkPolyhedronShape*>(a->getCollisionShape());
      const auto* obstacle = static_cast<const btSampledObstacleShape*>(b->getCollisionShape());
      if (!link->obb_L()) continue;  // general polyhedra stay on the CPU path
      auto set = m_sets.find(obstacle);
      if (set == m_sets.end()) set = m_sets.emplace(obstacle, m_query->addPointSet(obstacle->points_O())).first;
      const raw::BoxW<double> box =
          toRawBox(link->obb_L()->transformed(detail::linkInObstacle(a->getWorldTransform(), b->getWorldTransform())));
      gpu::BoxQuery q;
      for (int k = 0; k < 3; ++k) {
        q.c[k] = box.c[k];
        q.h[k] = box.h[k];
        for (int j = 0; j < 3; ++j) q.axis[k][j] = box.axis[k][j];
      }
      q.set = set->second;
      // A cloud's balls meet the box when their centres are within the radius of it.
      q.reach = obstacle->pointRadius();
      queries.push_back(q);
      keys.emplace_back(a, b);
    }
    if (!queries.empty()) {
      m_query->candidates(queries, m_candidates);
      // A device that failed inside candidates() answered with every sample: still correct,
      // and later steps skip the GPU (usesGpu() is false from now on).
      m_stats.launches = m_query->usesGpu() ? 1 : 0;
      m_stats.pairs = queries.size();
      m_stats.tests = m_query->lastTests();
      for (std::size_t k = 0; k < keys.size(); ++k) {
        m_pairIndex.emplace(keys[k], k);
        m_stats.candidates += m_candidates[k].size();
      }
    }
  }
  m_inDispatch = true;
  try {
    btCollisionDispatcher::dispatchAllCollisionPairs(pairCache, dispatchInfo, dispatcher);
  } catch (...) {
    m_inDispatch = false;
    throw;
  }
  m_inDispatch = false;
}

}  // namespace manipcd
