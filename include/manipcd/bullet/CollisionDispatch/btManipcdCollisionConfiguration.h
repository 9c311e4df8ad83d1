// A collision configuration that knows our shapes and falls back to Bullet's default one.
#pragma once

#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>

#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"
#include "manipcd/bullet/CollisionDispatch/btLinkPairCollisionAlgorithm.h"

namespace manipcd {

/// btDefaultCollisionConfiguration plus (link, obstacle) in both orders and (link, link), in the
/// contact and the closest-points tables; every other pair gets the default algorithms. The
/// algorithm pool is sized for our algorithms (m_customCollisionAlgorithmMaxElementSize is raised
/// to at least their size), so Release builds cannot overflow a slot. A dispatcher built on it
/// needs no registerAlgorithm call.
class btManipcdCollisionConfiguration : public btDefaultCollisionConfiguration {
 public:
  explicit btManipcdCollisionConfiguration(
      const btDefaultCollisionConstructionInfo& info = btDefaultCollisionConstructionInfo(),
      SelfPairTest self_test = SelfPairTest::kExact,
      LinkObstacleTest obstacle_test = LinkObstacleTest::kExact);
  ~btManipcdCollisionConfiguration() override;

  btCollisionAlgorithmCreateFunc* getCollisionAlgorithmCreateFunc(int proxyType0,
                                                                  int proxyType1) override;
  btCollisionAlgorithmCreateFunc* getClosestPointsAlgorithmCreateFunc(int proxyType0,
                                                                      int proxyType1) override;

  /// `info` with m_customCollisionAlgorithmMaxElementSize raised to fit our algorithms.
  static btDefaultCollisionConstructionInfo sized(btDefaultCollisionConstructionInfo info);
  /// The largest of our algorithms' sizes (bytes).
  static int algorithmSize();

 private:
  btCollisionAlgorithmCreateFunc* ours(int proxyType0, int proxyType1);

  btLinkObstacleCollisionAlgorithm::CreateFunc m_linkObstacle;
  btLinkObstacleCollisionAlgorithm::CreateFunc m_obstacleLink;  // swapped
  btLinkPairCollisionAlgorithm::CreateFunc m_linkLink;
};

}  // namespace manipcd
