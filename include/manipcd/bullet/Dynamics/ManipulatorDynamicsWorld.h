// A physics world for one robot in one scene: the robot as a btMultiBody with joint motors, the
// obstacles as rigid bodies, every link–obstacle contact from our narrow phase.
#pragma once

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <memory>
#include <span>
#include <vector>

#include "manipcd/bullet/CollisionDispatch/btManipcdCollisionConfiguration.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/collision/checker.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

class btStaticPlaneShape;
class btRigidBody;
class btConvexHullShape;

namespace manipcd {

/// Units: SI (kg, m, s, N·m).
struct ManipulatorDynamicsWorldOptions {
  double time_step = 1.0 / 240.0;  ///< fixed physics step (s)
  double gravity_z = -9.81;        ///< along W's z (m/s²)
  /// Link mass = density × OBB volume, inertia = the solid box's, about the box centre and axes.
  /// Links without an OBB get 0.01 kg and a tiny inertia (Featherstone needs positive mass).
  double link_density = 1000.0;  ///< kg/m³ (the RV-2F-Q model then weighs about 12 kg)
  /// Motors (btMultiBodyJointMotor, one per revolute joint) track a position and velocity target.
  /// Each step they ask for joint velocity qd + kd·(qd* − qd) + kp·(q* − q)/dt, with at most
  /// max_joint_torque·dt of impulse: a finite torque, so that contacts, which are unbounded,
  /// win against the motor and the arm stops at an obstacle instead of pushing through it.
  double max_joint_torque = 200.0;  ///< N·m
  double position_gain = 0.3;       ///< kp (dimensionless: share of the error removed per step)
  double velocity_gain = 1.0;       ///< kd (dimensionless)
  /// A static plane z = 0 under dynamic obstacles (only they touch it; the robot's base sits on
  /// it and links never pair with it). Added only when the scene has a dynamic obstacle.
  bool ground_plane = true;
  double friction = 0.5;
};

/// The robot is a fixed-base btMultiBody built from the RobotModel (revolute and fixed joints in
/// tree order, prismatic joints rejected), one btMultiBodyLinkCollider per link with an OBB whose
/// shape is a btLinkPolyhedronShape of that box in the collider frame (the box's own frame, which
/// Featherstone uses as the link's centre-of-mass frame). Obstacles are btRigidBody: static
/// (mass 0, the scene's world-frame samples at the identity) unless Obstacle::mass is set; a
/// dynamic obstacle's samples and exact solid are re-expressed in its body frame (centre of mass,
/// principal axes of the solid), where btLinkObstacleCollisionAlgorithm reads them through the
/// body's world transform. The world runs on a btManipcdCollisionConfiguration extended with a
/// (sampled obstacle, static plane) algorithm that uses the obstacle's exact vertices.
///
/// Filter groups: links pair only with obstacles (no self-collision: links pass through each
/// other, and adjacent links overlap at their joints by design), static obstacles with links and
/// dynamic obstacles, dynamic obstacles with links, the ground and every other obstacle. Contacts
/// the constraint solver resolves between links and obstacles all come from our narrow phase;
/// between two obstacles, from Bullet's convex-convex algorithm on their exact solids (with a
/// margin of kObstacleHullMargin), so a pushed box stops at a wall and boxes stack.
///
/// Each collision object's user index is its link or obstacle index; user index 2 is
/// ManipulatorWorld::kLinkTag / kObstacleTag.
class ManipulatorDynamicsWorld {
 public:
  static constexpr int kLinkGroup = 1 << 6, kObstacleGroup = 1 << 7, kGroundGroup = 1 << 8,
                       kDynamicObstacleGroup = 1 << 9;
  /// Collision margin of the obstacles' hulls against one another (m): resting obstacles keep up
  /// to twice this apart.
  static constexpr double kObstacleHullMargin = 0.001;

  /// Throws Error for a prismatic joint, a robot with several roots, or a dynamic obstacle whose
  /// surface encloses no volume.
  ManipulatorDynamicsWorld(const RobotModel& robot, const Scene& scene,
                           const ManipulatorDynamicsWorldOptions& options = {});
  ~ManipulatorDynamicsWorld();
  ManipulatorDynamicsWorld(const ManipulatorDynamicsWorld&) = delete;
  ManipulatorDynamicsWorld& operator=(const ManipulatorDynamicsWorld&) = delete;

  /// Puts the joints at q with zero velocity and the motor targets there (a start, not a motion).
  void resetConfiguration(std::span<const double> q);
  /// Motor targets: joint positions q (rad) and velocities qd (rad/s; empty = 0), size numDof().
  void setJointTargets(std::span<const double> q, std::span<const double> qd = {});
  /// One fixed step of options.time_step (collision detection, constraint solve, integration).
  void stepSimulation();

  /// Collision detection alone (no solve, no motion): refreshes contacts() at the current state.
  void detectCollisions();

  /// Measured joint positions (rad), in RobotModel configuration order.
  std::vector<double> jointPositions() const;
  /// How obstacle o has moved since the start, as a world-frame motion: its world-frame scene
  /// geometry is now at obstacleMotion(o) * geometry. Identity for static obstacles.
  Iso3 obstacleMotion(int obstacle) const;
  /// Link–obstacle pairs in contact after the last step (obstacle >= 0), sorted.
  std::vector<PairHit> collidingPairs() const;
  /// Every contact of the last step's narrow phase, in btLinkObstacleCollisionAlgorithm's
  /// convention (world frame: point on the obstacle, normal from the obstacle toward the link,
  /// depth < 0), sorted by (link, obstacle, sample).
  std::vector<Contact> contacts() const;

  btMultiBodyDynamicsWorld& world() { return *world_; }
  btMultiBody& multiBody() { return *multiBody_; }
  /// The rigid body of obstacle o.
  btRigidBody* obstacleBody(int obstacle) const;
  /// The collider of robot link l, or nullptr for a link without OBB.
  btMultiBodyLinkCollider* linkCollider(int link) const;
  const ManipulatorDynamicsWorldOptions& options() const { return options_; }

 private:
  struct Configuration;
  // The constructor's stages, in this order (each one uses what the ones before built).
  void createBulletWorld();
  void buildMultiBody();
  void addLinkColliders();
  void addJointMotors();
  void addObstacles(const Scene& scene);
  void addObstacle(const Obstacle& obstacle, int index);
  void addGroundPlane();

  RobotModel robot_;
  ManipulatorDynamicsWorldOptions options_;
  std::unique_ptr<Configuration> configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btMultiBody> multiBody_;
  std::vector<int> linkOfMb_;  // multibody link index -> robot link
  std::vector<int> mbOfDof_;   // configuration entry -> multibody link index
  std::vector<std::unique_ptr<btLinkPolyhedronShape>> linkShapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;  // indexed by robot link
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors_;       // indexed by dof
  std::vector<std::unique_ptr<btSampledObstacleShape>> obstacleShapes_;
  std::vector<std::unique_ptr<btConvexHullShape>> obstacleHulls_;  // obstacle-obstacle physics
  std::vector<std::unique_ptr<btRigidBody>> obstacleBodies_;
  std::vector<btTransform> obstacleStart_;  // X_WO at the start (body frame O)
  std::unique_ptr<btStaticPlaneShape> groundShape_;
  std::unique_ptr<btRigidBody> ground_;
};

/// The names before issue 14 (the class owns a Bullet world rather than extending a Bullet class,
/// so CONTRIBUTING.md's naming rule gives it no bt prefix): kept for one release, then removed.
using btManipulatorDynamicsWorldOptions
    [[deprecated("use manipcd::ManipulatorDynamicsWorldOptions")]] =
        ManipulatorDynamicsWorldOptions;
using btManipulatorDynamicsWorld [[deprecated("use manipcd::ManipulatorDynamicsWorld")]] =
    ManipulatorDynamicsWorld;

}  // namespace manipcd
