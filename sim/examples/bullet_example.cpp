// A plain Bullet program that adds manipcd's narrow phase to its own collision world: one call to
// registerAlgorithm, then our two shapes are ordinary Bullet collision shapes.
#include <btBulletCollisionCommon.h>

#include <cstdio>

#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"

namespace {

struct CountContacts : btCollisionWorld::ContactResultCallback {
  int count = 0;
  btScalar deepest = 0;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    ++count;
    if (cp.getDistance() < deepest) deepest = cp.getDistance();
    return 0;
  }
};

}  // namespace

int main() {
  // The user's own world, built the usual way.
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btDbvtBroadphase broadphase;
  btCollisionWorld world(&dispatcher, &broadphase, &configuration);
  // The one manipcd line: link/obstacle pairs, both orders, contact and closest-point queries.
  manipcd::btLinkObstacleCollisionAlgorithm::registerAlgorithm(&dispatcher);

  // An obstacle: a 0.2 m cube sampled on the paper's 11 x 11 grid per face, at (0.5, 0, 0.1).
  auto cube = manipcd::btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 10, 0);
  btCollisionObject obstacle;
  obstacle.setCollisionShape(cube.get());
  obstacle.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0.5, 0, 0.1)));
  obstacle.setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT);
  world.addCollisionObject(&obstacle);

  // A link: a 0.3 x 0.06 x 0.06 m box, moved kinematically.
  manipcd::Obb box_L;
  box_L.half_extents = manipcd::Vec3(0.15, 0.03, 0.03);
  manipcd::btLinkPolyhedronShape link_shape(box_L, 0);
  btCollisionObject link;
  link.setCollisionShape(&link_shape);
  link.setCollisionFlags(btCollisionObject::CF_KINEMATIC_OBJECT);
  link.setActivationState(DISABLE_DEACTIVATION);
  world.addCollisionObject(&link);

  std::printf("obstacle: %zu samples, covering radius %.4f m\n", cube->points_O().size(),
              cube->coveringRadius());
  const double xs[] = {0.9, 0.62, 0.5, 0.5, 0.9};
  const double zs[] = {0.1, 0.1, 0.1, 0.235, 0.1};
  for (int step = 0; step < 5; ++step) {
    link.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(xs[step], 0, zs[step])));
    world.performDiscreteCollisionDetection();
    int manifold_points = 0;
    btScalar manifold_deepest = 0;
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      for (int k = 0; k < m->getNumContacts(); ++k) {
        ++manifold_points;
        if (m->getContactPoint(k).getDistance() < manifold_deepest)
          manifold_deepest = m->getContactPoint(k).getDistance();
      }
    }
    CountContacts pair_test;
    world.contactPairTest(&link, &obstacle, pair_test);
    std::printf("step %d: link at (%.3f, 0, %.3f): manifold %d points, deepest %.4f; "
                "contactPairTest %d contacts, deepest %.4f\n",
                step, xs[step], zs[step], manifold_points, manifold_deepest, pair_test.count,
                pair_test.deepest);
  }
  world.removeCollisionObject(&link);
  world.removeCollisionObject(&obstacle);
  return 0;
}
