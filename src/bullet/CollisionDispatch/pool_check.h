// The algorithm pool check Bullet only asserts in debug builds.
#pragma once

#include <BulletCollision/CollisionDispatch/btCollisionConfiguration.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <LinearMath/btPoolAllocator.h>

#include <cstddef>
#include <string>

#include "manipcd/core/error.h"

namespace manipcd::detail {

inline void requirePoolSlot(btCollisionDispatcher* dispatcher, std::size_t size,
                            const char* algorithm) {
  if (dispatcher == nullptr) fail(algorithm, "registerAlgorithm: dispatcher is null");
  btPoolAllocator* pool = dispatcher->getCollisionConfiguration()->getCollisionAlgorithmPool();
  if (pool != nullptr && static_cast<std::size_t>(pool->getElementSize()) < size)
    fail(algorithm, "registerAlgorithm: the collision algorithm pool has " +
                        std::to_string(pool->getElementSize()) + "-byte slots, the algorithm needs " +
                        std::to_string(size) +
                        " (use btManipcdCollisionConfiguration, or set "
                        "btDefaultCollisionConstructionInfo::m_customCollisionAlgorithmMaxElementSize)");
}

}  // namespace manipcd::detail
