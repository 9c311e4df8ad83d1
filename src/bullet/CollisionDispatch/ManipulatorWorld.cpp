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
    : robot_(robot) {
  configuration_ = std::make_unique<btManipcdCollisionConfiguration>(
      btDefaultCollisionConstructionInfo(), options.self_test, options.obstacle_test);
  if (options.gpu_dispatch) {
    auto gpu = std::make_unique<btGpuCollisionDispatcher>(configuration_.get());
    gpuDispatcher_ = gpu.get();
    dispatcher_ = std::move(gpu);
  } else {
    dispatcher_ = std::make_unique<btCollisionDispatcher>(configuration_.get());
  }
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  filter_ = std::make_unique<Filter>();
  const std::size_t nlinks = robot.links().size();
  filter_->allowed.assign(nlinks, std::vector<bool>(nlinks, false));
  if (options.self_collision)
    for (const auto& [a, b] : robot.selfCollisionPairs())
      filter_->allowed[a][b] = filter_->allowed[b][a] = true;
  broadphase_->getOverlappingPairCache()->setOverlapFilterCallback(filter_.get());
  world_ = std::make_unique<btCollisionWorld>(dispatcher_.get(), broadphase_.get(),
                                              configuration_.get());
  // Only active objects get their AABB recomputed each step. Obstacles are static and sleep (a
  // pair needs one active side, and links never deactivate); step() refreshes the AABB of any
  // obstacle moved by hand. Recomputing 30 unchanged obstacle AABBs cost about 2 us a step, half
  // of a free step on scene 2.
  world_->setForceUpdateAllAabbs(false);

  linkObjects_.resize(nlinks);
  const int link_mask = kObstacleGroup | (options.self_collision ? kLinkGroup : 0);
  for (int l : robot.collisionLinks()) {
    linkShapes_.push_back(std::make_unique<btLinkPolyhedronShape>(*robot.links()[l].obb_L, l));
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(linkShapes_.back().get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    obj->setActivationState(DISABLE_DEACTIVATION);
    obj->setUserIndex(l);
    obj->setUserIndex2(kLinkTag);
    world_->addCollisionObject(obj.get(), kLinkGroup, link_mask);
    linkObjects_[l] = std::move(obj);
  }
  for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
    obstacleShapes_.push_back(
        btSampledObstacleShape::fromObstacle(scene.obstacles[o], static_cast<int>(o)));
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(obstacleShapes_.back().get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    obj->setUserIndex(static_cast<int>(o));
    obj->setUserIndex2(kObstacleTag);
    obj->setActivationState(ISLAND_SLEEPING);
    world_->addCollisionObject(obj.get(), kObstacleGroup, kLinkGroup);
    obstaclePoses_.push_back(obj->getWorldTransform());
    obstacleObjects_.push_back(std::move(obj));
  }
}

ManipulatorWorld::~ManipulatorWorld() {
  // Objects leave the world (and their pairs the cache) before shapes and Bullet's parts go.
  for (auto& obj : obstacleObjects_) world_->removeCollisionObject(obj.get());
  for (auto& obj : linkObjects_)
    if (obj) world_->removeCollisionObject(obj.get());
}

void ManipulatorWorld::setConfiguration(std::span<const double> q, bool teleport) {
  if (static_cast<int>(q.size()) != robot_.numDof())
    fail("ManipulatorWorld::setConfiguration", "configuration has " + std::to_string(q.size()) +
                                                   " values, robot has " +
                                                   std::to_string(robot_.numDof()) + " joints");
  X_WL_ = forwardKinematics(robot_, q);
  for (std::size_t l = 0; l < linkObjects_.size(); ++l)
    if (linkObjects_[l]) linkObjects_[l]->setWorldTransform(detail::toBt(X_WL_[l]));
  if (teleport)
    for (int i = 0; i < dispatcher_->getNumManifolds(); ++i)
      dispatcher_->getManifoldByIndexInternal(i)->clearManifold();
}

void ManipulatorWorld::step() {
  for (std::size_t o = 0; o < obstacleObjects_.size(); ++o) {
    btCollisionObject& obj = *obstacleObjects_[o];
    if (obj.getWorldTransform() == obstaclePoses_[o]) continue;
    world_->updateSingleAabb(&obj);
    obstaclePoses_[o] = obj.getWorldTransform();
  }
  world_->performDiscreteCollisionDetection();
}

std::vector<PairHit> ManipulatorWorld::collidingPairs() const {
  return detail::collidingPairs(*world_);
}

std::vector<Contact> ManipulatorWorld::contacts() const { return detail::contacts(*world_); }

btCollisionObject* ManipulatorWorld::linkObject(int link) const {
  if (link < 0 || link >= static_cast<int>(linkObjects_.size())) return nullptr;
  return linkObjects_[link].get();
}

btCollisionObject* ManipulatorWorld::obstacleObject(int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(obstacleObjects_.size())) return nullptr;
  return obstacleObjects_[obstacle].get();
}

}  // namespace manipcd
