// A ready btCollisionWorld for one robot in one static scene, on our collision configuration.
#pragma once

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>

#include <memory>
#include <span>
#include <vector>

#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"
#include "manipcd/bullet/CollisionDispatch/btManipcdCollisionConfiguration.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/collision/checker.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

struct ManipulatorWorldOptions {
  bool self_collision = true;  ///< test the pairs of the robot's set I
  SelfPairTest self_test = SelfPairTest::kExact;
  /// How link-obstacle pairs are decided (the Checker's modes): exact by default.
  LinkObstacleTest obstacle_test = LinkObstacleTest::kExact;
  /// Use btGpuCollisionDispatcher: the link–obstacle pairs of each step are evaluated in one GPU
  /// launch; same contacts as the CPU dispatcher. Without a usable GPU it is the CPU dispatcher
  /// (btGpuCollisionDispatcher::usesGpu() says which; see gpuDispatcher()).
  bool gpu_dispatch = false;
};

/// Robot links (those with an OBB) become kinematic collision objects (CF_KINEMATIC_OBJECT,
/// DISABLE_DEACTIVATION: an inactive pair would skip processCollision and keep stale contacts)
/// with btLinkPolyhedronShape in the link frame; obstacles become static (sleeping) objects with
/// btSampledObstacleShape at the identity (their data is in W). Broadphase filtering lets
/// through only link–obstacle pairs and, with self_collision, the link pairs of set I: links and
/// obstacles get their own filter groups (obstacles never pair with each other) and an overlap
/// filter callback rejects link pairs outside I. Objects the caller adds to world() with other
/// groups are filtered the usual way (group/mask).
///
/// Each object's user index is its link or obstacle index; user index 2 says which
/// (kLinkTag / kObstacleTag).
class ManipulatorWorld {
 public:
  static constexpr int kLinkTag = 1, kObstacleTag = 2;
  static constexpr int kLinkGroup = 1 << 6, kObstacleGroup = 1 << 7;

  ManipulatorWorld(const RobotModel& robot, const Scene& scene,
                   const ManipulatorWorldOptions& options = {});
  ~ManipulatorWorld();
  ManipulatorWorld(const ManipulatorWorld&) = delete;
  ManipulatorWorld& operator=(const ManipulatorWorld&) = delete;

  /// Sets every link pose from forward kinematics at q (size numDof(), validated by the caller).
  /// `teleport`: the links jumped rather than moved continuously (a replay, a random sample):
  /// every manifold is cleared, so no contact of the previous pose is reported.
  void setConfiguration(std::span<const double> q, bool teleport = true);
  /// The link poses of the last setConfiguration (RobotModel::links order; empty before it).
  const std::vector<Iso3>& linkTransforms() const { return X_WL_; }
  /// One collision step: AABBs, broadphase, our narrow phase (performDiscreteCollisionDetection).
  /// Obstacles are static, sleeping objects whose AABBs Bullet does not recompute; step() first
  /// refreshes the AABB of any obstacle whose world transform was changed by hand (through
  /// obstacleObject()). Calling world().performDiscreteCollisionDetection() directly skips that.
  void step();

  /// Colliding pairs after step(): link–obstacle pairs (obstacle >= 0) and self pairs
  /// (other_link >= 0, link < other_link), sorted by (link, obstacle, other_link). Taken from the
  /// algorithms' own full results, not from the manifolds.
  std::vector<PairHit> collidingPairs() const;
  /// All contacts of the last step (link–obstacle: every sample inside a link; self: one per
  /// pair), in the conventions of btLinkObstacleCollisionAlgorithm / btLinkPairCollisionAlgorithm.
  std::vector<Contact> contacts() const;

  btCollisionWorld& world() { return *world_; }
  btCollisionDispatcher& dispatcher() { return *dispatcher_; }
  /// The dispatcher as btGpuCollisionDispatcher when options.gpu_dispatch, else nullptr.
  btGpuCollisionDispatcher* gpuDispatcher() const { return gpuDispatcher_; }
  btManipcdCollisionConfiguration& configuration() { return *configuration_; }
  /// The object of a robot link (RobotModel::links index), or nullptr for a link without OBB.
  btCollisionObject* linkObject(int link) const;
  btCollisionObject* obstacleObject(int obstacle) const;

 private:
  struct Filter;
  RobotModel robot_;
  std::unique_ptr<btManipcdCollisionConfiguration> configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  btGpuCollisionDispatcher* gpuDispatcher_ = nullptr;  // dispatcher_, when it is one
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<Filter> filter_;
  std::unique_ptr<btCollisionWorld> world_;
  std::vector<std::unique_ptr<btLinkPolyhedronShape>> linkShapes_;
  std::vector<std::unique_ptr<btSampledObstacleShape>> obstacleShapes_;
  std::vector<std::unique_ptr<btCollisionObject>> linkObjects_;      // indexed by link
  std::vector<std::unique_ptr<btCollisionObject>> obstacleObjects_;  // indexed by obstacle
  std::vector<btTransform> obstaclePoses_;                           // at their last AABB update
  std::vector<Iso3> X_WL_;
};

/// The names before issue 14 (the class owns a Bullet world rather than extending a Bullet class,
/// so CONTRIBUTING.md's naming rule gives it no bt prefix): kept for one release, then removed.
using btManipulatorWorldOptions [[deprecated("use manipcd::ManipulatorWorldOptions")]] =
    ManipulatorWorldOptions;
using btManipulatorWorld [[deprecated("use manipcd::ManipulatorWorld")]] = ManipulatorWorld;

}  // namespace manipcd
