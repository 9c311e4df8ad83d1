#include "manipcd/bullet/CollisionDispatch/btManipcdCollisionConfiguration.h"

#include <algorithm>

#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

namespace manipcd {

int btManipcdCollisionConfiguration::algorithmSize() {
  return static_cast<int>(
      std::max(sizeof(btLinkObstacleCollisionAlgorithm), sizeof(btLinkPairCollisionAlgorithm)));
}

btDefaultCollisionConstructionInfo btManipcdCollisionConfiguration::sized(
    btDefaultCollisionConstructionInfo info) {
  info.m_customCollisionAlgorithmMaxElementSize =
      std::max(info.m_customCollisionAlgorithmMaxElementSize, algorithmSize());
  return info;
}

btManipcdCollisionConfiguration::btManipcdCollisionConfiguration(
    const btDefaultCollisionConstructionInfo& info, SelfPairTest self_test,
    LinkObstacleTest obstacle_test)
    : btDefaultCollisionConfiguration(sized(info)) {
  m_linkObstacle.test = m_obstacleLink.test = obstacle_test;
  m_obstacleLink.m_swapped = true;
  m_linkLink.test = self_test;
}

btManipcdCollisionConfiguration::~btManipcdCollisionConfiguration() = default;

btCollisionAlgorithmCreateFunc* btManipcdCollisionConfiguration::ours(int t0, int t1) {
  const int L = kLinkPolyhedronShapeType, O = kSampledObstacleShapeType;
  if (t0 == L && t1 == O) return &m_linkObstacle;
  if (t0 == O && t1 == L) return &m_obstacleLink;
  if (t0 == L && t1 == L) return &m_linkLink;
  return nullptr;
}

btCollisionAlgorithmCreateFunc* btManipcdCollisionConfiguration::getCollisionAlgorithmCreateFunc(
    int t0, int t1) {
  if (btCollisionAlgorithmCreateFunc* f = ours(t0, t1)) return f;
  return btDefaultCollisionConfiguration::getCollisionAlgorithmCreateFunc(t0, t1);
}

btCollisionAlgorithmCreateFunc*
btManipcdCollisionConfiguration::getClosestPointsAlgorithmCreateFunc(int t0, int t1) {
  if (btCollisionAlgorithmCreateFunc* f = ours(t0, t1)) return f;
  return btDefaultCollisionConfiguration::getClosestPointsAlgorithmCreateFunc(t0, t1);
}

}  // namespace manipcd
