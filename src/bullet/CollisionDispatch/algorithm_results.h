// What the manipcd algorithms in a world's pair cache hold after a step: one reading for
// ManipulatorWorld and ManipulatorDynamicsWorld.
#pragma once

#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>

#include <vector>

#include "manipcd/collision/checker.h"

namespace manipcd::detail {

/// Colliding pairs: link–obstacle (obstacle >= 0) and self pairs (other_link >= 0, link <
/// other_link) of btLinkObstacleCollisionAlgorithm / btLinkPairCollisionAlgorithm, sorted by
/// (link, obstacle, other_link). From the algorithms' full results, not the manifolds.
std::vector<PairHit> collidingPairs(btCollisionWorld& world);

/// Every contact those algorithms hold, in pair-cache order (sorting is the caller's: a replay
/// sorts outside its timed step).
std::vector<Contact> contacts(btCollisionWorld& world);

}  // namespace manipcd::detail
