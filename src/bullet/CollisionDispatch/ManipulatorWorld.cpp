#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <algorithm>
#include <tuple>

#include "bullet/CollisionDispatch/algorithm_results.h"
#include "bullet/convert.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"

namespace manipcd {

struct ManipulatorWorld::Filter : public btOverlapFilterCallback {
  std::vector<std::vector<bool>> allowed;  // [link][link]: the set I

  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
    const bool masks = (p0->m_collisionFilterGroup & p1->m_collisionFilterMask) != 0 &&
                       (p1->m_collisionFilterGroup & p0->m_collisionFilterMask) != 0;
    if (!masks) return false;
    const auto* a = static_cast<const btCollisionObject*>(p0->m_clientObject);
    const auto* b = static_cast<const btCollisionObject*>(p1->m_clientObject);
    if (a->getUserIndex2() == kLinkTag && b->getUserIndex2() == kLinkTag)
      return allowed[a->getUserIndex()][b->getUserIndex()];
    return true;
  }
};

ManipulatorWorld::ManipulatorWorld(const RobotModel& robot, const Scene& scene,
                                   const ManipulatorWorldOptions& options)
    : m_robot(robot) {
  m_configuration = std::make_unique<btManipcdCollisionConfiguration>(
      btDefaultCollisionConstructionInfo(), options.self_test, options.obstacle_test);
  if (options.gpu_dispatch) {
    auto gpu = std::make_unique<btGpuCollisionDispatcher>(m_configuration.get());
    m_gpuDispatcher = gpu.get();
    m_dispatcher = std::move(gpu);
  } else {
    m_dispatcher = std::make_unique<btCollisionDispatcher>(m_configuration.get());
  }
  m_broadphase = std::make_unique<btDbvtBroadphase>();
  m_filter = std::make_unique<Filter>();
  const std::size_t nlinks = robot.links().size();
  m_filter->allowed.assign(nlinks, std::vector<bool>(nlinks, false));
  if (options.self_collision)
    for (const auto& [a, b] : robot.selfCollisionPairs())
      m_filter->allowed[a][b] = m_filter->allowed[b][a] = true;
  m_broadphase->getOverlappingPairCache()->setOverlapFilterCallback(m_filter.get());
  m_world = std::make_unique<btCollisionWorld>(m_dispatcher.get(), m_broadphase.get(),
                                               m_configuration.get());
  // Only active objects get their AABB recomputed each step. Obstacles are static and sleep (a
  // pair needs one active side, and links never deactivate); step() refreshes the AABB of any
  // obstacle moved by hand. Recomputing 30 unchanged obstacle AABBs cost about 2 us a step, half
  // of a free step on scene 2.
  m_world->setForceUpdateAllAabbs(false);

  m_linkObjects.resize(nlinks);
  const int link_mask = kObstacleGroup | (options.self_collision ? kLinkGroup : 0);
  for (int l : robot.collisionLinks()) {
    m_linkShapes.push_back(std::make_unique<btLinkPolyhedronShape>(*robot.links()[l].obb_L, l));
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(m_linkShapes.back().get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    obj->setActivationState(DISABLE_DEACTIVATION);
    obj->setUserIndex(l);
    obj->setUserIndex2(kLinkTag);
    m_world->addCollisionObject(obj.get(), kLinkGroup, link_mask);
    m_linkObjects[l] = std::move(obj);
  }
  for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
    m_obstacleShapes.push_back(
        btSampledObstacleShape::fromObstacle(scene.obstacles[o], static_cast<int>(o)));
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(m_obstacleShapes.back().get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    obj->setUserIndex(static_cast<int>(o));
    obj->setUserIndex2(kObstacleTag);
    obj->setActivationState(ISLAND_SLEEPING);
    m_world->addCollisionObject(obj.get(), kObstacleGroup, kLinkGroup);
    m_obstaclePoses.push_back(obj->getWorldTransform());
    m_obstacleObjects.push_back(std::move(obj));
  }
}

ManipulatorWorld::~ManipulatorWorld() {
  // Objects leave the world (and their pairs the cache) before shapes and Bullet's parts go.
  for (auto& obj : m_obstacleObjects) m_world->removeCollisionObject(obj.get());
  for (auto& obj : m_linkObjects)
    if (obj) m_world->removeCollisionObject(obj.get());
}

void ManipulatorWorld::setConfiguration(std::span<const double> q, bool teleport) {
  if (static_cast<int>(q.size()) != m_robot.numDof())
    fail("ManipulatorWorld::setConfiguration",
         "configuration has " + std::to_string(q.size()) + " values, robot has " +
             std::to_string(m_robot.numDof()) + " joints");
  m_X_WL = forwardKinematics(m_robot, q);
  for (std::size_t l = 0; l < m_linkObjects.size(); ++l)
    if (m_linkObjects[l]) m_linkObjects[l]->setWorldTransform(detail::toBt(m_X_WL[l]));
  if (teleport)
    for (int i = 0; i < m_dispatcher->getNumManifolds(); ++i)
      m_dispatcher->getManifoldByIndexInternal(i)->clearManifold();
}

void ManipulatorWorld::step() {
  for (std::size_t o = 0; o < m_obstacleObjects.size(); ++o) {
    btCollisionObject& obj = *m_obstacleObjects[o];
    if (obj.getWorldTransform() == m_obstaclePoses[o]) continue;
    m_world->updateSingleAabb(&obj);
    m_obstaclePoses[o] = obj.getWorldTransform();
  }
  m_world->performDiscreteCollisionDetection();
}

std::vector<PairHit> ManipulatorWorld::collidingPairs() const {
  return detail::collidingPairs(*m_world);
}

std::vector<Contact> ManipulatorWorld::contacts() const { return detail::contacts(*m_world); }

btCollisionObject* ManipulatorWorld::linkObject(int link) const {
  if (link < 0 || link >= static_cast<int>(m_linkObjects.size())) return nullptr;
  return m_linkObjects[link].get();
}

btCollisionObject* ManipulatorWorld::obstacleObject(int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(m_obstacleObjects.size())) return nullptr;
  return m_obstacleObjects[obstacle].get();
}

}  // namespace manipcd
