#include "bullet/CollisionDispatch/algorithm_results.h"

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>

#include <algorithm>
#include <tuple>

#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"
#include "manipcd/bullet/CollisionDispatch/btLinkPairCollisionAlgorithm.h"

namespace manipcd::detail {

namespace {
template <typename F>
void forEachAlgorithm(btCollisionWorld& world, F&& f) {
  btBroadphasePairArray& pairs = world.getPairCache()->getOverlappingPairArray();
  for (int i = 0; i < pairs.size(); ++i)
    if (pairs[i].m_algorithm) f(pairs[i].m_algorithm);
}
}  // namespace

std::vector<PairHit> collidingPairs(btCollisionWorld& world) {
  std::vector<PairHit> out;
  forEachAlgorithm(world, [&](btCollisionAlgorithm* algo) {
    if (auto* lo = dynamic_cast<btLinkObstacleCollisionAlgorithm*>(algo)) {
      if (lo->colliding())
        out.push_back({lo->contacts().front().link, lo->contacts().front().obstacle, -1});
    } else if (auto* ll = dynamic_cast<btLinkPairCollisionAlgorithm*>(algo)) {
      if (ll->colliding()) {
        const Contact& c = *ll->contact();
        out.push_back({std::min(c.link, c.other_link), -1, std::max(c.link, c.other_link)});
      }
    }
  });
  std::sort(out.begin(), out.end(), [](const PairHit& a, const PairHit& b) {
    return std::tie(a.link, a.obstacle, a.other_link) < std::tie(b.link, b.obstacle, b.other_link);
  });
  return out;
}

std::vector<Contact> contacts(btCollisionWorld& world) {
  std::vector<Contact> out;
  forEachAlgorithm(world, [&](btCollisionAlgorithm* algo) {
    if (auto* lo = dynamic_cast<btLinkObstacleCollisionAlgorithm*>(algo))
      out.insert(out.end(), lo->contacts().begin(), lo->contacts().end());
    else if (auto* ll = dynamic_cast<btLinkPairCollisionAlgorithm*>(algo); ll && ll->colliding())
      out.push_back(*ll->contact());
  });
  return out;
}

}  // namespace manipcd::detail
