#include "manipcd/bullet/Dynamics/ManipulatorDynamicsWorld.h"

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <new>
#include <tuple>
#include <unordered_map>

#include "bullet/CollisionDispatch/algorithm_results.h"
#include "bullet/CollisionDispatch/pool_check.h"
#include "bullet/convert.h"
#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/core/error.h"

namespace manipcd {

namespace {

// What both algorithms below share: one persistent manifold for the pair (when the dispatcher
// says the pair needs collision), no time of impact.
class ManifoldAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  ManifoldAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0Wrap,
                    const btCollisionObjectWrapper* body1Wrap, const btCollisionObject* a,
                    const btCollisionObject* b)
      : btActivatingCollisionAlgorithm(ci, body0Wrap, body1Wrap) {
    if (m_dispatcher->needsCollision(a, b)) m_manifold = m_dispatcher->getNewManifold(a, b);
  }
  ~ManifoldAlgorithm() override {
    if (m_manifold) m_dispatcher->releaseManifold(m_manifold);
  }
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;
  }
  void getAllContactManifolds(btManifoldArray& manifoldArray) override {
    if (m_manifold) manifoldArray.push_back(m_manifold);
  }

 protected:
  btPersistentManifold* m_manifold = nullptr;
};

// A dynamic obstacle's exact solid resting on a static plane: each vertex of the solid below
// the plane (or within the manifold's breaking threshold above it) is one contact. The manifold
// is always (obstacle, plane): the normal is the plane's, pointing from the plane toward the
// obstacle, and the point lies on the plane.
class ObstaclePlaneAlgorithm : public ManifoldAlgorithm {
 public:
  ObstaclePlaneAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                         const btCollisionObjectWrapper* body0Wrap,
                         const btCollisionObjectWrapper* body1Wrap, bool swapped)
      : ManifoldAlgorithm(ci, body0Wrap, body1Wrap,
                          (swapped ? body1Wrap : body0Wrap)->getCollisionObject(),
                          (swapped ? body0Wrap : body1Wrap)->getCollisionObject()),
        m_swapped(swapped) {}

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap, const btDispatcherInfo&,
                        btManifoldResult* resultOut) override {
    if (!m_manifold) return;
    const btCollisionObjectWrapper* obstacleWrap = m_swapped ? body1Wrap : body0Wrap;
    const btCollisionObjectWrapper* planeWrap = m_swapped ? body0Wrap : body1Wrap;
    const auto* obstacle =
        static_cast<const btSampledObstacleShape*>(obstacleWrap->getCollisionShape());
    const auto* plane = static_cast<const btStaticPlaneShape*>(planeWrap->getCollisionShape());
    resultOut->setPersistentManifold(m_manifold);
    const btTransform& X_WP = planeWrap->getWorldTransform();
    const btVector3 n_W = X_WP.getBasis() * plane->getPlaneNormal();
    const btVector3 p0_W = X_WP * (plane->getPlaneNormal() * plane->getPlaneConstant());
    const btTransform& X_WO = obstacleWrap->getWorldTransform();
    const btScalar threshold = m_manifold->getContactBreakingThreshold();
    for (const Vec3& v_O : obstacle->exact_O().vertices) {
      const btVector3 v_W = X_WO * detail::toBt(v_O);
      const btScalar d = n_W.dot(v_W - p0_W);
      if (d < threshold) resultOut->addContactPoint(n_W, v_W - n_W * d, d);
    }
    resultOut->refreshContactPoints();
  }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0Wrap,
                                                   const btCollisionObjectWrapper* body1Wrap) override {
      void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(ObstaclePlaneAlgorithm));
      return new (mem) ObstaclePlaneAlgorithm(ci, body0Wrap, body1Wrap, m_swapped);
    }
  };

 private:
  bool m_swapped = false;
};

// Two obstacles, at least one dynamic (the filter groups never pair two static ones): Bullet's own
// convex-convex algorithm (GJK, then clipping of the polyhedral faces, so a resting face gets a
// full manifold) on each obstacle's exact solid. The solids are the physics hulls the world
// keeps per shape, in the obstacle frame, which the wrappers place at the bodies' transforms.
// Only the physics of obstacle against obstacle comes from Bullet here: every contact that
// involves a link is still ours.
class ObstacleObstacleAlgorithm : public ManifoldAlgorithm {
 public:
  using HullOf = std::unordered_map<const btCollisionShape*, const btConvexHullShape*>;

  ObstacleObstacleAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                            const btCollisionObjectWrapper* body0Wrap,
                            const btCollisionObjectWrapper* body1Wrap, const HullOf* hulls)
      : ManifoldAlgorithm(ci, body0Wrap, body1Wrap, body0Wrap->getCollisionObject(),
                          body1Wrap->getCollisionObject()),
        m_hulls(hulls) {}
  ~ObstacleObstacleAlgorithm() override {
    // The child shares our manifold: it goes first, the manifold with the base.
    if (m_child) {
      m_child->~btCollisionAlgorithm();
      m_dispatcher->freeCollisionAlgorithm(m_child);
    }
  }

  void processCollision(const btCollisionObjectWrapper* body0Wrap,
                        const btCollisionObjectWrapper* body1Wrap, const btDispatcherInfo& info,
                        btManifoldResult* resultOut) override {
    if (!m_manifold || !m_hulls) return;
    const btConvexHullShape* h0 = hullOf(body0Wrap);
    const btConvexHullShape* h1 = hullOf(body1Wrap);
    if (!h0 || !h1) return;  // an obstacle of another world: no physics hull, no contact
    const btCollisionObjectWrapper w0(body0Wrap, h0, body0Wrap->getCollisionObject(),
                                      body0Wrap->getWorldTransform(), -1, -1);
    const btCollisionObjectWrapper w1(body1Wrap, h1, body1Wrap->getCollisionObject(),
                                      body1Wrap->getWorldTransform(), -1, -1);
    if (!m_child) m_child = m_dispatcher->findAlgorithm(&w0, &w1, m_manifold, BT_CONTACT_POINT_ALGORITHMS);
    if (!m_child) return;
    resultOut->setPersistentManifold(m_manifold);
    const btCollisionObjectWrapper* saved0 = resultOut->getBody0Wrap();
    const btCollisionObjectWrapper* saved1 = resultOut->getBody1Wrap();
    resultOut->setBody0Wrap(&w0);
    resultOut->setBody1Wrap(&w1);
    m_child->processCollision(&w0, &w1, info, resultOut);
    resultOut->setBody0Wrap(saved0);
    resultOut->setBody1Wrap(saved1);
    resultOut->refreshContactPoints();
  }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    const HullOf* hulls = nullptr;
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0Wrap,
                                                   const btCollisionObjectWrapper* body1Wrap) override {
      void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(ObstacleObstacleAlgorithm));
      return new (mem) ObstacleObstacleAlgorithm(ci, body0Wrap, body1Wrap, hulls);
    }
  };

 private:
  const btConvexHullShape* hullOf(const btCollisionObjectWrapper* w) const {
    const auto it = m_hulls->find(w->getCollisionShape());
    return it == m_hulls->end() ? nullptr : it->second;
  }
  const HullOf* m_hulls = nullptr;
  btCollisionAlgorithm* m_child = nullptr;
};

// Volume, centre of mass and inertia (unit density, about the centre) of the solid a closed
// surface bounds, faces counter-clockwise from outside: signed tetrahedra from the origin.
struct MassProperties {
  double volume = 0.0;
  Vec3 c_W = Vec3::Zero();
  Mat3 inertia_W = Mat3::Zero();
};

MassProperties solidMassProperties(const PolygonMesh& surface_W) {
  MassProperties mp;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // ∫ x xᵀ dV
  for (const std::vector<int>& f : surface_W.faces)
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3& a = surface_W.vertices[f[0]];
      const Vec3& b = surface_W.vertices[f[k]];
      const Vec3& c = surface_W.vertices[f[k + 1]];
      const double v = a.dot(b.cross(c)) / 6.0;
      mp.volume += v;
      first += v * (a + b + c) / 4.0;
      const Vec3 s = a + b + c;
      second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() +
                            s * s.transpose());
    }
  if (!(mp.volume > 0.0)) return mp;
  mp.c_W = first / mp.volume;
  const Mat3 C = second - mp.volume * mp.c_W * mp.c_W.transpose();
  mp.inertia_W = C.trace() * Mat3::Identity() - C;
  return mp;
}

}  // namespace

struct ManipulatorDynamicsWorld::Configuration : public btManipcdCollisionConfiguration {
  ObstaclePlaneAlgorithm::CreateFunc obstacle_plane, plane_obstacle;
  ObstacleObstacleAlgorithm::CreateFunc obstacle_obstacle;
  ObstacleObstacleAlgorithm::HullOf hulls;  // obstacle shape -> its physics hull

  Configuration() {
    plane_obstacle.m_swapped = true;
    obstacle_obstacle.hulls = &hulls;
  }

  // The pairs this world adds to btManipcdCollisionConfiguration's: obstacle-plane, obstacle-obstacle.
  btCollisionAlgorithmCreateFunc* added(int t0, int t1) {
    if (t0 == kSampledObstacleShapeType && t1 == STATIC_PLANE_PROXYTYPE) return &obstacle_plane;
    if (t0 == STATIC_PLANE_PROXYTYPE && t1 == kSampledObstacleShapeType) return &plane_obstacle;
    if (t0 == kSampledObstacleShapeType && t1 == kSampledObstacleShapeType) return &obstacle_obstacle;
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
    : m_robot(robot), m_options(options) {
  const char* where = "ManipulatorDynamicsWorld";
  if (!(options.time_step > 0.0) || !(options.link_density > 0.0) ||
      !(options.max_joint_torque >= 0.0) || !std::isfinite(options.gravity_z))
    fail(where, "time step and link density must be positive, the joint torque not negative");
  m_configuration = std::make_unique<Configuration>();
  m_dispatcher = std::make_unique<btCollisionDispatcher>(m_configuration.get());
  detail::requirePoolSlot(m_dispatcher.get(),
                             std::max(sizeof(ObstaclePlaneAlgorithm), sizeof(ObstacleObstacleAlgorithm)), where);
  m_broadphase = std::make_unique<btDbvtBroadphase>();
  m_solver = std::make_unique<btMultiBodyConstraintSolver>();
  m_world = std::make_unique<btMultiBodyDynamicsWorld>(m_dispatcher.get(), m_broadphase.get(),
                                                       m_solver.get(), m_configuration.get());
  m_world->setGravity(btVector3(0, 0, options.gravity_z));
  m_world->getSolverInfo().m_numIterations = 50;

  // --- The robot. Links are depth-first from the root, so parents come first.
  const std::vector<Link>& links = robot.links();
  const std::vector<Joint>& joints = robot.joints();
  int root = -1;
  for (std::size_t l = 0; l < links.size(); ++l)
    if (links[l].parent_joint < 0) {
      if (root >= 0) fail(where, "robot '" + robot.name() + "' has more than one root link");
      root = static_cast<int>(l);
    }
  if (root != 0) fail(where, "robot '" + robot.name() + "' must have its root link first");

  // Each link's Featherstone frame I (centre of mass, principal axes): the OBB's frame.
  std::vector<Iso3> X_LI(links.size(), Iso3::Identity());
  std::vector<double> mass(links.size(), 0.01);
  std::vector<Vec3> inertia(links.size(), Vec3::Constant(1e-6));
  for (std::size_t l = 1; l < links.size(); ++l)
    if (const std::optional<Obb>& obb = links[l].obb_L) {
      X_LI[l] = obb->X_FB;
      const Vec3 h = obb->half_extents;
      mass[l] = options.link_density * 8.0 * h.x() * h.y() * h.z();
      inertia[l] = mass[l] / 3.0 *
                   Vec3(h.y() * h.y() + h.z() * h.z(), h.x() * h.x() + h.z() * h.z(),
                        h.x() * h.x() + h.y() * h.y());
    }

  const int n = static_cast<int>(links.size()) - 1;  // multibody link m = robot link m + 1
  m_multiBody = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                              /*canSleep=*/false);
  m_multiBody->setBaseWorldTransform(btTransform::getIdentity());
  m_linkOfMb.resize(n);
  m_mbOfDof.assign(robot.numDof(), -1);
  for (int m = 0; m < n; ++m) {
    const int l = m + 1;
    m_linkOfMb[m] = l;
    const Joint& j = joints[links[l].parent_joint];
    const int p = j.parent_link;
    const int parent_mb = p == root ? -1 : p - 1;
    // As Bullet's URDF importer does: the joint frame seen from the parent's and the child's
    // centre-of-mass frames (the child link frame is the joint frame at q = 0).
    const btTransform offset_A = detail::toBt(Iso3(X_LI[p].inverse() * j.X_PJ));
    const btTransform offset_B = detail::toBt(Iso3(X_LI[l].inverse()));
    const btQuaternion rot_parent_to_this =
        offset_B.getRotation() * offset_A.inverse().getRotation();
    const btVector3 I(inertia[l].x(), inertia[l].y(), inertia[l].z());
    switch (j.type) {
      case JointType::kRevolute:
        m_multiBody->setupRevolute(m, mass[l], I, parent_mb, rot_parent_to_this,
                                   quatRotate(offset_B.getRotation(), detail::toBt(j.axis_J)),
                                   offset_A.getOrigin(), -offset_B.getOrigin(), true);
        m_mbOfDof[j.dof] = m;
        break;
      case JointType::kFixed:
        m_multiBody->setupFixed(m, mass[l], I, parent_mb, rot_parent_to_this, offset_A.getOrigin(),
                                -offset_B.getOrigin());
        break;
      case JointType::kPrismatic:
        fail(where, "joint '" + j.name + "' is prismatic: only revolute and fixed joints");
    }
  }
  m_multiBody->finalizeMultiDof();
  m_world->addMultiBody(m_multiBody.get());

  m_colliders.resize(links.size());
  for (int m = 0; m < n; ++m) {
    const int l = m_linkOfMb[m];
    if (!links[l].obb_L) continue;
    Obb box_I;  // the OBB in its own frame
    box_I.half_extents = links[l].obb_L->half_extents;
    m_linkShapes.push_back(std::make_unique<btLinkPolyhedronShape>(box_I, l));
    auto col = std::make_unique<btMultiBodyLinkCollider>(m_multiBody.get(), m);
    col->setCollisionShape(m_linkShapes.back().get());
    col->setFriction(options.friction);
    col->setUserIndex(l);
    col->setUserIndex2(ManipulatorWorld::kLinkTag);
    m_world->addCollisionObject(col.get(), kLinkGroup, kObstacleGroup);
    m_multiBody->getLink(m).m_collider = col.get();
    m_colliders[l] = std::move(col);
  }

  const btScalar max_impulse = options.max_joint_torque * options.time_step;
  for (int d = 0; d < robot.numDof(); ++d) {
    if (m_mbOfDof[d] < 0) fail(where, "configuration entry " + std::to_string(d) + " has no joint");
    m_motors.push_back(
        std::make_unique<btMultiBodyJointMotor>(m_multiBody.get(), m_mbOfDof[d], 0.0, max_impulse));
    m_world->addMultiBodyConstraint(m_motors.back().get());
  }

  // --- Obstacles.
  bool any_dynamic = false;
  for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
    const Obstacle& ob = scene.obstacles[o];
    // Contacts for physics need solids (obstacle hulls, resting on the floor plane).
    if (ob.cloud_radius)
      fail(where, "obstacle '" + ob.name + "' is a point cloud; physics needs solid obstacles");
    const int index = static_cast<int>(o);
    btTransform X_WO = btTransform::getIdentity();
    btScalar body_mass = 0.0;
    btVector3 body_inertia(0, 0, 0);
    if (!ob.mass) {
      m_obstacleShapes.push_back(btSampledObstacleShape::fromObstacle(ob, index));
    } else {
      const MassProperties mp = solidMassProperties(ob.surface_W);
      if (!(mp.volume > 1e-12))
        fail(where, "obstacle '" + ob.name + "' has a mass but its surface encloses no volume");
      Eigen::SelfAdjointEigenSolver<Mat3> eig(mp.inertia_W);
      Mat3 R = eig.eigenvectors();
      if (R.determinant() < 0) R.col(2) = -R.col(2);
      Iso3 X_WO_e = Iso3::Identity();
      X_WO_e.linear() = R;
      X_WO_e.translation() = mp.c_W;
      const Iso3 X_OW = X_WO_e.inverse();
      PointsSoA points_O;
      points_O.reserve(ob.samples.points.size());
      for (std::size_t i = 0; i < ob.samples.points.size(); ++i)
        points_O.push_back(X_OW * ob.samples.points[i]);
      m_obstacleShapes.push_back(std::make_unique<btSampledObstacleShape>(
          std::move(points_O), ob.samples.covering_radius, ob.samples.covering_radius_is_bound,
          ob.polyhedron_W.transformed(X_OW), index, ob.name, ob.surface_W.transformed(X_OW),
          ob.convex));
      X_WO = detail::toBt(X_WO_e);
      body_mass = *ob.mass;
      const Vec3 I = eig.eigenvalues() * (*ob.mass / mp.volume);
      body_inertia = btVector3(I.x(), I.y(), I.z());
      any_dynamic = true;
    }
    // The exact solid once more, for Bullet's convex-convex algorithm against other obstacles:
    // polyhedral features for face clipping, and a 1 mm margin so that GJK meets resting faces
    // without EPA at every step (the exactHull() reference shape keeps margin 0).
    {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Vec3& v : m_obstacleShapes.back()->exact_O().vertices)
        hull->addPoint(detail::toBt(v), false);
      hull->recalcLocalAabb();
      hull->setMargin(kObstacleHullMargin);
      hull->initializePolyhedralFeatures();
      m_configuration->hulls[m_obstacleShapes.back().get()] = hull.get();
      m_obstacleHulls.push_back(std::move(hull));
    }
    btRigidBody::btRigidBodyConstructionInfo info(body_mass, nullptr,
                                                  m_obstacleShapes.back().get(), body_inertia);
    info.m_startWorldTransform = X_WO;
    info.m_friction = options.friction;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(index);
    body->setUserIndex2(ManipulatorWorld::kObstacleTag);
    if (ob.mass) {
      body->setActivationState(DISABLE_DEACTIVATION);
      m_world->addRigidBody(body.get(), kObstacleGroup | kDynamicObstacleGroup,
                            kLinkGroup | kGroundGroup | kObstacleGroup);
    } else {
      m_world->addRigidBody(body.get(), kObstacleGroup, kLinkGroup | kDynamicObstacleGroup);
    }
    m_obstacleStart.push_back(X_WO);
    m_obstacleBodies.push_back(std::move(body));
  }
  if (any_dynamic && options.ground_plane) {
    m_groundShape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, m_groundShape.get());
    info.m_friction = options.friction;
    m_ground = std::make_unique<btRigidBody>(info);
    m_world->addRigidBody(m_ground.get(), kGroundGroup, kObstacleGroup);
  }
  resetConfiguration(std::vector<double>(robot.numDof(), 0.0));
}

ManipulatorDynamicsWorld::~ManipulatorDynamicsWorld() {
  // Constraints, bodies and colliders leave the world before their shapes and Bullet's parts go.
  for (auto& motor : m_motors) m_world->removeMultiBodyConstraint(motor.get());
  if (m_ground) m_world->removeRigidBody(m_ground.get());
  for (auto& body : m_obstacleBodies) m_world->removeRigidBody(body.get());
  for (auto& col : m_colliders)
    if (col) m_world->removeCollisionObject(col.get());
  m_world->removeMultiBody(m_multiBody.get());
}

void ManipulatorDynamicsWorld::resetConfiguration(std::span<const double> q) {
  if (static_cast<int>(q.size()) != m_robot.numDof())
    fail("ManipulatorDynamicsWorld::resetConfiguration",
         "configuration has " + std::to_string(q.size()) + " values, robot has " +
             std::to_string(m_robot.numDof()) + " joints");
  for (std::size_t d = 0; d < q.size(); ++d) {
    m_multiBody->setJointPos(m_mbOfDof[d], q[d]);
    m_multiBody->setJointVel(m_mbOfDof[d], 0.0);
  }
  setJointTargets(q);
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  m_multiBody->forwardKinematics(scratch_q, scratch_m);
  m_multiBody->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

void ManipulatorDynamicsWorld::setJointTargets(std::span<const double> q,
                                               std::span<const double> qd) {
  if (static_cast<int>(q.size()) != m_robot.numDof() || (!qd.empty() && qd.size() != q.size()))
    fail("ManipulatorDynamicsWorld::setJointTargets",
         "targets must have one value per joint (" + std::to_string(m_robot.numDof()) + ")");
  for (std::size_t d = 0; d < q.size(); ++d) {
    m_motors[d]->setPositionTarget(q[d], m_options.position_gain);
    m_motors[d]->setVelocityTarget(qd.empty() ? 0.0 : qd[d], m_options.velocity_gain);
  }
}

void ManipulatorDynamicsWorld::stepSimulation() {
  m_world->stepSimulation(m_options.time_step, 1, m_options.time_step);
}

void ManipulatorDynamicsWorld::detectCollisions() { m_world->performDiscreteCollisionDetection(); }

std::vector<double> ManipulatorDynamicsWorld::jointPositions() const {
  std::vector<double> q(m_mbOfDof.size());
  for (std::size_t d = 0; d < q.size(); ++d) q[d] = m_multiBody->getJointPos(m_mbOfDof[d]);
  return q;
}

Iso3 ManipulatorDynamicsWorld::obstacleMotion(int obstacle) const {
  const btRigidBody* body = obstacleBody(obstacle);
  if (!body)
    fail("ManipulatorDynamicsWorld::obstacleMotion", "no obstacle " + std::to_string(obstacle));
  if (body->getInvMass() == 0.0) return Iso3::Identity();
  return detail::toEigen(body->getWorldTransform() * m_obstacleStart[obstacle].inverse());
}

std::vector<PairHit> ManipulatorDynamicsWorld::collidingPairs() const {
  return detail::collidingPairs(*m_world);
}

std::vector<Contact> ManipulatorDynamicsWorld::contacts() const {
  std::vector<Contact> out = detail::contacts(*m_world);
  std::sort(out.begin(), out.end(), [](const Contact& a, const Contact& b) {
    return std::tie(a.link, a.obstacle, a.point) < std::tie(b.link, b.obstacle, b.point);
  });
  return out;
}

btRigidBody* ManipulatorDynamicsWorld::obstacleBody(int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(m_obstacleBodies.size())) return nullptr;
  return m_obstacleBodies[obstacle].get();
}

btMultiBodyLinkCollider* ManipulatorDynamicsWorld::linkCollider(int link) const {
  if (link < 0 || link >= static_cast<int>(m_colliders.size())) return nullptr;
  return m_colliders[link].get();
}

}  // namespace manipcd
