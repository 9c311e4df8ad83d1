#include "manipcd/bullet/Dynamics/ManipulatorDynamicsWorld.h"

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "bullet/CollisionDispatch/algorithm_results.h"
#include "bullet/CollisionDispatch/obstacle_algorithms.h"
#include "bullet/CollisionDispatch/pool_check.h"
#include "bullet/Dynamics/mass_properties.h"
#include "bullet/convert.h"
#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/core/error.h"

namespace manipcd {

namespace {

constexpr const char* kWhere = "ManipulatorDynamicsWorld";

void checkOptions(const ManipulatorDynamicsWorldOptions& options) {
  if (!(options.time_step > 0.0) || !(options.link_density > 0.0) ||
      !(options.max_joint_torque >= 0.0) || !std::isfinite(options.gravity_z))
    fail(kWhere, "time step and link density must be positive, the joint torque not negative");
}

// The multibody's links follow the robot's (multibody link m = robot link m + 1), which needs
// one root and that root first: links are depth-first from the root, so parents come first.
void checkSingleRootFirst(const RobotModel& robot) {
  int root = -1;
  for (std::size_t l = 0; l < robot.links().size(); ++l)
    if (robot.links()[l].parent_joint < 0) {
      if (root >= 0) fail(kWhere, "robot '" + robot.name() + "' has more than one root link");
      root = static_cast<int>(l);
    }
  if (root != 0) fail(kWhere, "robot '" + robot.name() + "' must have its root link first");
}

// A link's Featherstone frame I (centre of mass, principal axes) is the OBB's frame, and its mass
// and inertia the solid box's; links without an OBB (and the fixed root) keep the defaults.
struct LinkInertia {
  Iso3 X_LI = Iso3::Identity();
  double mass = 0.01;
  Vec3 inertia = Vec3::Constant(1e-6);
};

std::vector<LinkInertia> linkInertias(const std::vector<Link>& links, double density) {
  std::vector<LinkInertia> out(links.size());
  for (std::size_t l = 1; l < links.size(); ++l)
    if (const std::optional<Obb>& obb = links[l].obb_L) {
      LinkInertia& li = out[l];
      li.X_LI = obb->X_FB;
      const Vec3 h = obb->half_extents;
      li.mass = density * 8.0 * h.x() * h.y() * h.z();
      li.inertia = li.mass / 3.0 *
                   Vec3(h.y() * h.y() + h.z() * h.z(), h.x() * h.x() + h.z() * h.z(),
                        h.x() * h.x() + h.y() * h.y());
    }
  return out;
}

// Multibody link m for the joint into it, between the centre-of-mass frames of parent and child.
void setupLink(btMultiBody& mb, int m, const Joint& j, int parent_mb, const LinkInertia& parent,
               const LinkInertia& child) {
  // As Bullet's URDF importer does: the joint frame seen from the parent's and the child's
  // centre-of-mass frames (the child link frame is the joint frame at q = 0).
  const btTransform offset_A = detail::toBt(Iso3(parent.X_LI.inverse() * j.X_PJ));
  const btTransform offset_B = detail::toBt(Iso3(child.X_LI.inverse()));
  const btQuaternion rot_parent_to_this = offset_B.getRotation() * offset_A.inverse().getRotation();
  const btVector3 I(child.inertia.x(), child.inertia.y(), child.inertia.z());
  switch (j.type) {
    case JointType::kRevolute:
      mb.setupRevolute(m, child.mass, I, parent_mb, rot_parent_to_this,
                       quatRotate(offset_B.getRotation(), detail::toBt(j.axis_J)),
                       offset_A.getOrigin(), -offset_B.getOrigin(), true);
      break;
    case JointType::kFixed:
      mb.setupFixed(m, child.mass, I, parent_mb, rot_parent_to_this, offset_A.getOrigin(),
                    -offset_B.getOrigin());
      break;
    case JointType::kPrismatic:
      fail(kWhere, "joint '" + j.name + "' is prismatic: only revolute and fixed joints");
  }
}

// An obstacle's shape and the start of its rigid body (mass 0: static).
struct ObstacleBodyData {
  std::unique_ptr<btSampledObstacleShape> shape;
  btTransform X_WO = btTransform::getIdentity();
  btScalar mass = 0.0;
  btVector3 inertia = btVector3(0, 0, 0);
};

// Static: the scene's world-frame samples and solid, at the identity.
ObstacleBodyData staticObstacle(const Obstacle& ob, int index) {
  ObstacleBodyData data;
  data.shape = btSampledObstacleShape::fromObstacle(ob, index);
  return data;
}

// Dynamic: samples and exact solid re-expressed in the body frame O (centre of mass, principal
// axes of the solid), where btLinkObstacleCollisionAlgorithm reads them through the body's
// world transform.
ObstacleBodyData dynamicObstacle(const Obstacle& ob, int index) {
  const detail::MassProperties mp = detail::solidMassProperties(ob.surface_W);
  if (!(mp.volume > 1e-12))
    fail(kWhere, "obstacle '" + ob.name + "' has a mass but its surface encloses no volume");
  const detail::PrincipalFrame frame = detail::principalFrame(mp, *ob.mass);
  const Iso3 X_OW = frame.X_WO.inverse();
  PointsSoA points_O;
  points_O.reserve(ob.samples.points.size());
  for (std::size_t i = 0; i < ob.samples.points.size(); ++i)
    points_O.push_back(X_OW * ob.samples.points[i]);
  ObstacleBodyData data;
  data.shape = std::make_unique<btSampledObstacleShape>(
      std::move(points_O), ob.samples.covering_radius, ob.samples.covering_radius_is_bound,
      ob.polyhedron_W.transformed(X_OW), index, ob.name, ob.surface_W.transformed(X_OW), ob.convex);
  data.X_WO = detail::toBt(frame.X_WO);
  data.mass = *ob.mass;
  data.inertia = btVector3(frame.inertia_O.x(), frame.inertia_O.y(), frame.inertia_O.z());
  return data;
}

// The exact solid once more, for Bullet's convex-convex algorithm against other obstacles:
// polyhedral features for face clipping, and a 1 mm margin so that GJK meets resting faces
// without EPA at every step (the exactHull() reference shape keeps margin 0).
std::unique_ptr<btConvexHullShape> physicsHull(const btSampledObstacleShape& shape) {
  auto hull = std::make_unique<btConvexHullShape>();
  for (const Vec3& v : shape.exact_O().vertices) hull->addPoint(detail::toBt(v), false);
  hull->recalcLocalAabb();
  hull->setMargin(ManipulatorDynamicsWorld::kObstacleHullMargin);
  hull->initializePolyhedralFeatures();
  return hull;
}

}  // namespace

struct ManipulatorDynamicsWorld::Configuration : public btManipcdCollisionConfiguration {
  detail::btObstaclePlaneCollisionAlgorithm::CreateFunc obstacle_plane, plane_obstacle;
  detail::btObstacleObstacleCollisionAlgorithm::CreateFunc obstacle_obstacle;
  detail::btObstacleObstacleCollisionAlgorithm::HullOf hulls;  // obstacle shape -> physics hull

  Configuration() {
    plane_obstacle.m_swapped = true;
    obstacle_obstacle.hulls = &hulls;
  }

  // The pairs this world adds to btManipcdCollisionConfiguration's: obstacle-plane,
  // obstacle-obstacle.
  btCollisionAlgorithmCreateFunc* added(int t0, int t1) {
    if (t0 == kSampledObstacleShapeType && t1 == STATIC_PLANE_PROXYTYPE) return &obstacle_plane;
    if (t0 == STATIC_PLANE_PROXYTYPE && t1 == kSampledObstacleShapeType) return &plane_obstacle;
    if (t0 == kSampledObstacleShapeType && t1 == kSampledObstacleShapeType)
      return &obstacle_obstacle;
    return nullptr;
  }
  btCollisionAlgorithmCreateFunc* getCollisionAlgorithmCreateFunc(int t0, int t1) override {
    if (btCollisionAlgorithmCreateFunc* f = added(t0, t1)) return f;
    return btManipcdCollisionConfiguration::getCollisionAlgorithmCreateFunc(t0, t1);
  }
  btCollisionAlgorithmCreateFunc* getClosestPointsAlgorithmCreateFunc(int t0, int t1) override {
    if (btCollisionAlgorithmCreateFunc* f = added(t0, t1)) return f;
    return btManipcdCollisionConfiguration::getClosestPointsAlgorithmCreateFunc(t0, t1);
  }
};

ManipulatorDynamicsWorld::ManipulatorDynamicsWorld(const RobotModel& robot, const Scene& scene,
                                                   const ManipulatorDynamicsWorldOptions& options)
    : robot_(robot), options_(options) {
  checkOptions(options);
  createBulletWorld();
  buildMultiBody();
  addLinkColliders();
  addJointMotors();
  addObstacles(scene);
  resetConfiguration(std::vector<double>(robot.numDof(), 0.0));
}

void ManipulatorDynamicsWorld::createBulletWorld() {
  configuration_ = std::make_unique<Configuration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(configuration_.get());
  detail::requirePoolSlot(dispatcher_.get(),
                          std::max(sizeof(detail::btObstaclePlaneCollisionAlgorithm),
                                   sizeof(detail::btObstacleObstacleCollisionAlgorithm)),
                          kWhere);
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                      solver_.get(), configuration_.get());
  world_->setGravity(btVector3(0, 0, options_.gravity_z));
  world_->getSolverInfo().m_numIterations = 50;
}

void ManipulatorDynamicsWorld::buildMultiBody() {
  checkSingleRootFirst(robot_);
  const std::vector<Link>& links = robot_.links();
  const std::vector<LinkInertia> inertia = linkInertias(links, options_.link_density);
  const int n = static_cast<int>(links.size()) - 1;  // multibody link m = robot link m + 1
  multiBody_ = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                             /*canSleep=*/false);
  multiBody_->setBaseWorldTransform(btTransform::getIdentity());
  linkOfMb_.resize(n);
  mbOfDof_.assign(robot_.numDof(), -1);
  for (int m = 0; m < n; ++m) {
    const int l = m + 1;
    linkOfMb_[m] = l;
    const Joint& j = robot_.joints()[links[l].parent_joint];
    const int p = j.parent_link;
    setupLink(*multiBody_, m, j, p == 0 ? -1 : p - 1, inertia[p], inertia[l]);
    if (j.type == JointType::kRevolute) mbOfDof_[j.dof] = m;
  }
  multiBody_->finalizeMultiDof();
  world_->addMultiBody(multiBody_.get());
}

void ManipulatorDynamicsWorld::addLinkColliders() {
  const std::vector<Link>& links = robot_.links();
  colliders_.resize(links.size());
  for (int m = 0; m < static_cast<int>(linkOfMb_.size()); ++m) {
    const int l = linkOfMb_[m];
    if (!links[l].obb_L) continue;
    Obb box_I;  // the OBB in its own frame
    box_I.half_extents = links[l].obb_L->half_extents;
    linkShapes_.push_back(std::make_unique<btLinkPolyhedronShape>(box_I, l));
    auto col = std::make_unique<btMultiBodyLinkCollider>(multiBody_.get(), m);
    col->setCollisionShape(linkShapes_.back().get());
    col->setFriction(options_.friction);
    col->setUserIndex(l);
    col->setUserIndex2(ManipulatorWorld::kLinkTag);
    world_->addCollisionObject(col.get(), kLinkGroup, kObstacleGroup);
    multiBody_->getLink(m).m_collider = col.get();
    colliders_[l] = std::move(col);
  }
}

void ManipulatorDynamicsWorld::addJointMotors() {
  const btScalar max_impulse = options_.max_joint_torque * options_.time_step;
  for (int d = 0; d < robot_.numDof(); ++d) {
    if (mbOfDof_[d] < 0) fail(kWhere, "configuration entry " + std::to_string(d) + " has no joint");
    motors_.push_back(
        std::make_unique<btMultiBodyJointMotor>(multiBody_.get(), mbOfDof_[d], 0.0, max_impulse));
    world_->addMultiBodyConstraint(motors_.back().get());
  }
}

void ManipulatorDynamicsWorld::addObstacles(const Scene& scene) {
  bool any_dynamic = false;
  for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
    addObstacle(scene.obstacles[o], static_cast<int>(o));
    any_dynamic = any_dynamic || scene.obstacles[o].mass.has_value();
  }
  if (any_dynamic && options_.ground_plane) addGroundPlane();
}

void ManipulatorDynamicsWorld::addObstacle(const Obstacle& ob, int index) {
  // Contacts for physics need solids (obstacle hulls, resting on the floor plane).
  if (ob.cloud_radius)
    fail(kWhere, "obstacle '" + ob.name + "' is a point cloud; physics needs solid obstacles");
  ObstacleBodyData data = ob.mass ? dynamicObstacle(ob, index) : staticObstacle(ob, index);
  obstacleShapes_.push_back(std::move(data.shape));
  std::unique_ptr<btConvexHullShape> hull = physicsHull(*obstacleShapes_.back());
  configuration_->hulls[obstacleShapes_.back().get()] = hull.get();
  obstacleHulls_.push_back(std::move(hull));

  btRigidBody::btRigidBodyConstructionInfo info(data.mass, nullptr, obstacleShapes_.back().get(),
                                                data.inertia);
  info.m_startWorldTransform = data.X_WO;
  info.m_friction = options_.friction;
  auto body = std::make_unique<btRigidBody>(info);
  body->setUserIndex(index);
  body->setUserIndex2(ManipulatorWorld::kObstacleTag);
  if (ob.mass) {
    body->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(body.get(), kObstacleGroup | kDynamicObstacleGroup,
                         kLinkGroup | kGroundGroup | kObstacleGroup);
  } else {
    world_->addRigidBody(body.get(), kObstacleGroup, kLinkGroup | kDynamicObstacleGroup);
  }
  obstacleStart_.push_back(data.X_WO);
  obstacleBodies_.push_back(std::move(body));
}

void ManipulatorDynamicsWorld::addGroundPlane() {
  groundShape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, groundShape_.get());
  info.m_friction = options_.friction;
  ground_ = std::make_unique<btRigidBody>(info);
  world_->addRigidBody(ground_.get(), kGroundGroup, kObstacleGroup);
}

ManipulatorDynamicsWorld::~ManipulatorDynamicsWorld() {
  // Constraints, bodies and colliders leave the world before their shapes and Bullet's parts go.
  for (auto& motor : motors_) world_->removeMultiBodyConstraint(motor.get());
  if (ground_) world_->removeRigidBody(ground_.get());
  for (auto& body : obstacleBodies_) world_->removeRigidBody(body.get());
  for (auto& col : colliders_)
    if (col) world_->removeCollisionObject(col.get());
  world_->removeMultiBody(multiBody_.get());
}

void ManipulatorDynamicsWorld::resetConfiguration(std::span<const double> q) {
  if (static_cast<int>(q.size()) != robot_.numDof())
    fail("ManipulatorDynamicsWorld::resetConfiguration",
         "configuration has " + std::to_string(q.size()) + " values, robot has " +
             std::to_string(robot_.numDof()) + " joints");
  for (std::size_t d = 0; d < q.size(); ++d) {
    multiBody_->setJointPos(mbOfDof_[d], q[d]);
    multiBody_->setJointVel(mbOfDof_[d], 0.0);
  }
  setJointTargets(q);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  multiBody_->forwardKinematics(scratch_q, scratch_m);
  multiBody_->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void ManipulatorDynamicsWorld::setJointTargets(std::span<const double> q,
                                               std::span<const double> qd) {
  if (static_cast<int>(q.size()) != robot_.numDof() || (!qd.empty() && qd.size() != q.size()))
    fail("ManipulatorDynamicsWorld::setJointTargets",
         "targets must have one value per joint (" + std::to_string(robot_.numDof()) + ")");
  for (std::size_t d = 0; d < q.size(); ++d) {
    motors_[d]->setPositionTarget(q[d], options_.position_gain);
    motors_[d]->setVelocityTarget(qd.empty() ? 0.0 : qd[d], options_.velocity_gain);
  }
}

void ManipulatorDynamicsWorld::stepSimulation() {
  world_->stepSimulation(options_.time_step, 1, options_.time_step);
}

void ManipulatorDynamicsWorld::detectCollisions() { world_->performDiscreteCollisionDetection(); }

std::vector<double> ManipulatorDynamicsWorld::jointPositions() const {
  std::vector<double> q(mbOfDof_.size());
  for (std::size_t d = 0; d < q.size(); ++d) q[d] = multiBody_->getJointPos(mbOfDof_[d]);
  return q;
}

Iso3 ManipulatorDynamicsWorld::obstacleMotion(int obstacle) const {
  const btRigidBody* body = obstacleBody(obstacle);
  if (!body)
    fail("ManipulatorDynamicsWorld::obstacleMotion", "no obstacle " + std::to_string(obstacle));
  if (body->getInvMass() == 0.0) return Iso3::Identity();
  return detail::toEigen(body->getWorldTransform() * obstacleStart_[obstacle].inverse());
}

std::vector<PairHit> ManipulatorDynamicsWorld::collidingPairs() const {
  return detail::collidingPairs(*world_);
}

std::vector<Contact> ManipulatorDynamicsWorld::contacts() const {
  std::vector<Contact> out = detail::contacts(*world_);
  std::sort(out.begin(), out.end(), [](const Contact& a, const Contact& b) {
    return std::tie(a.link, a.obstacle, a.point) < std::tie(b.link, b.obstacle, b.point);
  });
  return out;
}

btRigidBody* ManipulatorDynamicsWorld::obstacleBody(int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(obstacleBodies_.size())) return nullptr;
  return obstacleBodies_[obstacle].get();
}

btMultiBodyLinkCollider* ManipulatorDynamicsWorld::linkCollider(int link) const {
  if (link < 0 || link >= static_cast<int>(colliders_.size())) return nullptr;
  return colliders_[link].get();
}

}  // namespace manipcd
