// Baselines for `manipcd bench`: the collision pipelines a user would pick instead of ours, set up
// on the same link boxes and obstacles. Link-obstacle pairs only (no self-collision), verdict only.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/geometry/obb.h"
#include "manipcd/scene/scene.h"

namespace manipcd::sim {

/// One pipeline. collides() takes the world boxes of the collision links (robot.collisionLinks()
/// order), so forward kinematics is not part of a baseline's time.
class Baseline {
 public:
  virtual ~Baseline() = default;
  /// True when some link box meets some obstacle (penetration or touching, per the library).
  virtual bool collides(std::span<const Obb> link_boxes_W) = 0;
};

/// Bullet's default pipeline: btCollisionWorld (btDbvtBroadphase, default dispatcher and
/// collision configuration), obstacles as btConvexHullShape of their polyhedron vertices (margin
/// 0), links as btBoxShape (margin 0), collision groups so that only link-obstacle pairs meet.
/// A configuration collides when a manifold holds a point with distance < 0.
std::unique_ptr<Baseline> makeBulletBaseline(const Scene& scene, std::span<const Obb> link_boxes_L);

/// True when this build has FCL (0.7, optional dependency).
bool fclBuilt();

/// FCL 0.7: obstacles in a fcl::DynamicAABBTreeCollisionManager, each link box queried against
/// it. `meshes` false: primitives (fcl::Box for box obstacles, fcl::Convex of the surface for
/// the others); true: triangle meshes (fcl::BVHModel<OBBRSS>) of the obstacle surfaces, which
/// see no collision for a link wholly inside an obstacle. nullptr when !fclBuilt().
std::unique_ptr<Baseline> makeFclBaseline(const Scene& scene, std::span<const Obb> link_boxes_L,
                                          bool meshes);

/// A box against one obstacle's surface as a triangle mesh (FCL treats it as a surface: a box
/// wholly inside a closed mesh does not collide). `manipcd validate`'s reference for mesh
/// obstacles.
class SurfaceCollider {
 public:
  virtual ~SurfaceCollider() = default;
  virtual bool collides(const Obb& box_W) const = 0;
};

/// FCL 0.7's box against fcl::BVHModel<OBBRSS> of the surface (polygons fanned into triangles).
/// nullptr when !fclBuilt(). collides() is safe to call from several threads.
std::unique_ptr<SurfaceCollider> makeFclSurfaceCollider(const PolygonMesh& surface_W);

/// The obstacle as a box (pose and half extents) when its polyhedron is one, else nullopt-like
/// false.
bool obstacleAsBox(const Obstacle& obstacle, Obb* box_W);

}  // namespace manipcd::sim
