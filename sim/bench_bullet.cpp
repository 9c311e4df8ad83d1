// Bullet's own pipeline as a baseline (not the manipcd extension): convex hulls, GJK/EPA.
#include <btBulletCollisionCommon.h>

#include "manipcd/geometry/obb.h"
#include "sim/bench_baselines.h"

namespace manipcd::sim {

namespace {

btTransform toBt(const Iso3& X) {
  const Mat3 R = X.linear();
  const Vec3 t = X.translation();
  return btTransform(
      btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      btVector3(t.x(), t.y(), t.z()));
}

constexpr int kLinkGroup = 1 << 6, kObstacleGroup = 1 << 7;

class BulletBaseline final : public Baseline {
 public:
  BulletBaseline(const Scene& scene, std::span<const Obb> link_boxes_L)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &config_) {
    for (const Obstacle& o : scene.obstacles) {
      auto hull = std::make_unique<btConvexHullShape>();
      const std::vector<Vec3>& v =
          o.polyhedron_W.vertices.empty() ? o.surface_W.vertices : o.polyhedron_W.vertices;
      for (const Vec3& p : v) hull->addPoint(btVector3(p.x(), p.y(), p.z()), false);
      hull->recalcLocalAabb();
      hull->setMargin(0);
      auto obj = std::make_unique<btCollisionObject>();
      obj->setCollisionShape(hull.get());
      obj->setWorldTransform(btTransform::getIdentity());
      world_.addCollisionObject(obj.get(), kObstacleGroup, kLinkGroup);
      shapes_.push_back(std::move(hull));
      objects_.push_back(std::move(obj));
    }
    for (const Obb& b : link_boxes_L) {
      const Vec3& h = b.half_extents;
      auto box = std::make_unique<btBoxShape>(btVector3(h.x(), h.y(), h.z()));
      box->setMargin(0);
      auto obj = std::make_unique<btCollisionObject>();
      obj->setCollisionShape(box.get());
      obj->setActivationState(DISABLE_DEACTIVATION);
      world_.addCollisionObject(obj.get(), kLinkGroup, kObstacleGroup);
      links_.push_back(obj.get());
      shapes_.push_back(std::move(box));
      objects_.push_back(std::move(obj));
    }
  }

  bool collides(std::span<const Obb> link_boxes_W) override {
    for (std::size_t i = 0; i < links_.size(); ++i)
      links_[i]->setWorldTransform(toBt(link_boxes_W[i].X_FB));
    world_.performDiscreteCollisionDetection();
    bool hit = false;
    const int n = dispatcher_.getNumManifolds();
    for (int m = 0; m < n; ++m) {
      btPersistentManifold* manifold = dispatcher_.getManifoldByIndexInternal(m);
      for (int k = 0; k < manifold->getNumContacts() && !hit; ++k)
        hit = manifold->getContactPoint(k).getDistance() < 0;
      // Configurations teleport the links: no point may survive into the next query.
      manifold->clearManifold();
    }
    return hit;
  }

 private:
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btCollisionWorld world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btCollisionObject>> objects_;
  std::vector<btCollisionObject*> links_;

 public:
  ~BulletBaseline() override {
    for (auto& o : objects_) world_.removeCollisionObject(o.get());
  }
};

}  // namespace

std::unique_ptr<Baseline> makeBulletBaseline(const Scene& scene,
                                             std::span<const Obb> link_boxes_L) {
  return std::make_unique<BulletBaseline>(scene, link_boxes_L);
}

}  // namespace manipcd::sim
