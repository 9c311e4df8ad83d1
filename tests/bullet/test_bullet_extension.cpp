// The Bullet extension: one test per Bullet pitfall (both pair orders, contactPairTest, margins,
// stale contacts, pool size, deepest contact, shape types) and the world against method 2.
#include <gtest/gtest.h>

#include <btBulletCollisionCommon.h>
#include <LinearMath/btPoolAllocator.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <type_traits>

#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"
#include "manipcd/bullet/CollisionDispatch/btManipcdCollisionConfiguration.h"
#include "manipcd/bullet/CollisionDispatch/btManipulatorWorld.h"  // the deprecated path
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/bullet/Dynamics/btManipulatorDynamicsWorld.h"  // the deprecated path
#include "manipcd/bullet/NarrowPhaseCollision/GjkReference.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/robot/kinematics.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

// The names before issue 14 stay for one release: the old header paths (included above) and the
// deprecated aliases, which must still name the renamed classes.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
static_assert(std::is_same_v<btManipulatorWorld, ManipulatorWorld>);
static_assert(std::is_same_v<btManipulatorWorldOptions, ManipulatorWorldOptions>);
static_assert(std::is_same_v<btManipulatorDynamicsWorld, ManipulatorDynamicsWorld>);
static_assert(std::is_same_v<btManipulatorDynamicsWorldOptions, ManipulatorDynamicsWorldOptions>);
#pragma GCC diagnostic pop

using PairKey = std::tuple<int, int, int>;

std::vector<PairKey> keys(std::vector<PairHit> pairs) {
  std::vector<PairKey> out;
  for (const PairHit& p : pairs) out.emplace_back(p.link, p.obstacle, p.other_link);
  std::sort(out.begin(), out.end());
  return out;
}

btTransform pose(const Iso3& X) {
  btTransform t;
  t.setIdentity();
  const Mat3 R = X.linear();
  t.setBasis(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                         R(2, 2)));
  t.setOrigin(btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
  return t;
}

// A plain user's world with our algorithm registered on the default configuration.
struct UserWorld {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  explicit UserWorld(LinkObstacleTest test = LinkObstacleTest::kExact) {
    btLinkObstacleCollisionAlgorithm::registerAlgorithm(&dispatcher, test);
  }
};

std::unique_ptr<btCollisionObject> makeObject(btCollisionShape* shape, const Iso3& X, bool kinematic) {
  auto obj = std::make_unique<btCollisionObject>();
  obj->setCollisionShape(shape);
  obj->setWorldTransform(pose(X));
  if (kinematic) {
    obj->setCollisionFlags(btCollisionObject::CF_KINEMATIC_OBJECT);
    obj->setActivationState(DISABLE_DEACTIVATION);
  } else {
    obj->setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT);
  }
  return obj;
}

// Brute force: samples of `obstacle` (at X_WO) inside the link box (at X_WL), and the deepest.
int samplesInside(const btSampledObstacleShape& obstacle, const Iso3& X_WO, const Obb& box_L,
                  const Iso3& X_WL, double* deepest) {
  const Obb box_W = box_L.transformed(X_WL);
  const Polyhedron P = Polyhedron::fromObb(box_W);
  int n = 0;
  *deepest = 0;
  for (std::size_t i = 0; i < obstacle.points_O().size(); ++i) {
    const Vec3 p_W = X_WO * obstacle.points_O()[i];
    if (!box_W.contains(p_W)) continue;
    ++n;
    *deepest = std::min(*deepest, P.maxSlack(p_W));
  }
  return n;
}

struct CountContacts : btCollisionWorld::ContactResultCallback {
  int count = 0;
  double deepest = 0;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    ++count;
    deepest = std::min(deepest, static_cast<double>(cp.getDistance()));
    return 0;
  }
};

int manifoldPoints(btCollisionDispatcher& d, double* deepest = nullptr) {
  int n = 0;
  double best = 0;
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    const btPersistentManifold* m = d.getManifoldByIndexInternal(i);
    for (int k = 0; k < m->getNumContacts(); ++k) {
      ++n;
      best = std::min(best, static_cast<double>(m->getContactPoint(k).getDistance()));
    }
  }
  if (deepest) *deepest = best;
  return n;
}

// ---------------------------------------------------------------------------------------------

class WorldOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(WorldOnScene, SameVerdictsAsTheCheckerRunDirectly) {
  const test::LoadedScenario& w = test::loadBuiltinScenario(GetParam());
  const Checker checker(w.robot, w.scene);
  ManipulatorWorld world(w.robot, w.scene);
  test::Random rng(test::testSeed());
  int colliding = 0, self_hits = 0;
  Request req;  // the default (exact), as the world's
  req.contacts = ContactMode::kPerPair;  // all pairs listed
  for (int n = 0; n < 150; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    world.setConfiguration(q, /*teleport=*/n % 2 == 0);
    world.step();
    const Result direct = checker.check(q, req);
    const std::vector<PairKey> got = keys(world.collidingPairs()), expect = keys(direct.pairs);
    ASSERT_EQ(got, expect) << "configuration " << n;
    // The world's full contact lists hold the same deepest contacts as the direct run.
    for (const Contact& c : direct.contacts) {
      if (c.obstacle < 0) continue;
      double best = 1;
      for (const Contact& b : world.contacts())
        if (b.link == c.link && b.obstacle == c.obstacle) best = std::min(best, b.depth);
      EXPECT_NEAR(best, c.depth, 1e-12);
    }
    colliding += direct.colliding;
    for (const PairHit& p : direct.pairs) self_hits += p.obstacle < 0;
  }
  EXPECT_GT(colliding, 5) << "the random set must contain collisions";
  EXPECT_GT(self_hits, 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, WorldOnScene,
                         ::testing::Values("scene1", "scene2", "scene3", "table_scan"));

// Obstacles sleep and Bullet does not recompute their AABBs; one moved by hand must still be
// seen where it is now (step() refreshes it), and no longer where it was.
TEST(BulletExtension, WorldSeesAnObstacleMovedByHand) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  ManipulatorWorld world(w.robot, w.scene);
  test::Random rng(test::testSeed());
  auto hits = [&](int obstacle) {
    int n = 0;
    for (const PairHit& p : world.collidingPairs()) n += p.obstacle == obstacle;
    return n;
  };
  int moved_away = 0, moved_onto = 0;
  for (int n = 0; n < 400 && (moved_away < 5 || moved_onto < 5); ++n) {
    world.setConfiguration(test::randomConfiguration(w.robot, rng));
    world.step();
    const std::vector<PairHit> pairs = world.collidingPairs();
    int o = rng.uniformInt(0, static_cast<int>(w.scene.obstacles.size()) - 1);
    for (const PairHit& p : pairs)
      if (p.obstacle >= 0 && n % 2 == 0) o = p.obstacle;
    btCollisionObject* obj = world.obstacleObject(o);
    const btTransform home = obj->getWorldTransform();
    btTransform T = home;
    if (hits(o) > 0) {
      T.setOrigin(home.getOrigin() + btVector3(10, 0, 0));
      obj->setWorldTransform(T);
      world.step();
      EXPECT_EQ(hits(o), 0) << "obstacle " << o << " moved 10 m away still collides";
      ++moved_away;
    } else {
      // Onto a link: the obstacle's AABB centre to the link's origin.
      const int l = w.robot.collisionLinks()[rng.uniformInt(0, 5)];
      const Obstacle& ob = w.scene.obstacles[o];
      const Vec3 to = world.linkTransforms()[l] * w.robot.links()[l].obb_L->X_FB.translation() -
                      0.5 * (ob.aabb_min_W + ob.aabb_max_W);
      T.setOrigin(home.getOrigin() + btVector3(to.x(), to.y(), to.z()));
      obj->setWorldTransform(T);
      world.step();
      EXPECT_GT(hits(o), 0) << "obstacle " << o << " moved onto link " << l << " is not seen";
      ++moved_onto;
    }
    obj->setWorldTransform(home);
    world.step();
    EXPECT_EQ(keys(world.collidingPairs()), keys(pairs)) << "back home, configuration " << n;
  }
  EXPECT_GE(moved_away, 5);
  EXPECT_GE(moved_onto, 5);
}

TEST(BulletExtension, WorldTestsOnlyLinkObstacleAndSetIPairs) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  ManipulatorWorld world(w.robot, w.scene);
  test::Random rng(test::testSeed());
  for (int n = 0; n < 20; ++n) {
    world.setConfiguration(test::randomConfiguration(w.robot, rng));
    world.step();
    btBroadphasePairArray& pairs = world.world().getPairCache()->getOverlappingPairArray();
    for (int i = 0; i < pairs.size(); ++i) {
      const auto* a = static_cast<btCollisionObject*>(pairs[i].m_pProxy0->m_clientObject);
      const auto* b = static_cast<btCollisionObject*>(pairs[i].m_pProxy1->m_clientObject);
      ASSERT_FALSE(a->getUserIndex2() == ManipulatorWorld::kObstacleTag &&
                   b->getUserIndex2() == ManipulatorWorld::kObstacleTag);
      if (a->getUserIndex2() == ManipulatorWorld::kLinkTag &&
          b->getUserIndex2() == ManipulatorWorld::kLinkTag) {
        const auto key = std::make_pair(std::min(a->getUserIndex(), b->getUserIndex()),
                                        std::max(a->getUserIndex(), b->getUserIndex()));
        const auto& I = w.robot.selfCollisionPairs();
        ASSERT_NE(std::find(I.begin(), I.end(), key), I.end()) << "link pair outside I";
      }
    }
  }
  // Links are kinematic and never sleep (a sleeping pair keeps stale contacts).
  for (int l : w.robot.collisionLinks()) {
    EXPECT_TRUE(world.linkObject(l)->isKinematicObject());
    EXPECT_EQ(world.linkObject(l)->getActivationState(), DISABLE_DEACTIVATION);
  }
}

TEST(BulletExtension, BothPairOrdersAndBothTablesReachOurAlgorithm) {
  UserWorld u;
  auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 10, 0);
  Obb box_L;
  box_L.half_extents = Vec3(0.15, 0.03, 0.03);
  btLinkPolyhedronShape link_shape(box_L, 3);
  const Iso3 X_WO = Iso3(Eigen::Translation3d(0.5, 0, 0.1));
  const Iso3 X_WL = Iso3(Eigen::Translation3d(0.62, 0.01, 0.1));
  auto obstacle = makeObject(cube.get(), X_WO, false);
  auto link = makeObject(&link_shape, X_WL, true);
  btCollisionObjectWrapper wl(nullptr, &link_shape, link.get(), link->getWorldTransform(), -1, -1);
  btCollisionObjectWrapper wo(nullptr, cube.get(), obstacle.get(), obstacle->getWorldTransform(),
                              -1, -1);
  for (ebtDispatcherQueryType table : {BT_CONTACT_POINT_ALGORITHMS, BT_CLOSEST_POINT_ALGORITHMS}) {
    for (bool link_first : {true, false}) {
      btCollisionAlgorithm* algo = link_first ? u.dispatcher.findAlgorithm(&wl, &wo, nullptr, table)
                                              : u.dispatcher.findAlgorithm(&wo, &wl, nullptr, table);
      auto* ours = dynamic_cast<btLinkObstacleCollisionAlgorithm*>(algo);
      ASSERT_NE(ours, nullptr) << "table " << table << " link_first " << link_first;
      // Run it in this order: same contacts, manifold always (link, obstacle).
      btManifoldResult result(link_first ? &wl : &wo, link_first ? &wo : &wl);
      ours->processCollision(link_first ? &wl : &wo, link_first ? &wo : &wl, btDispatcherInfo(),
                             &result);
      double deepest = 0;
      EXPECT_EQ(ours->contacts().size(),
                static_cast<std::size_t>(samplesInside(*cube, X_WO, box_L, X_WL, &deepest)));
      btManifoldArray manifolds;
      ours->getAllContactManifolds(manifolds);
      ASSERT_EQ(manifolds.size(), 1);
      EXPECT_EQ(manifolds[0]->getBody0(), link.get());
      EXPECT_EQ(manifolds[0]->getBody1(), obstacle.get());
      for (int k = 0; k < manifolds[0]->getNumContacts(); ++k) {
        const btManifoldPoint& cp = manifolds[0]->getContactPoint(k);
        // Point on B = a sample (on the obstacle); normal from obstacle toward link; depth < 0;
        // point on A = B + n * depth lies on the link's surface.
        EXPECT_LE(cp.getDistance(), 0);
        const Vec3 p_B(cp.m_positionWorldOnB.x(), cp.m_positionWorldOnB.y(),
                       cp.m_positionWorldOnB.z());
        const Vec3 p_A(cp.m_positionWorldOnA.x(), cp.m_positionWorldOnA.y(),
                       cp.m_positionWorldOnA.z());
        const Polyhedron P_W = Polyhedron::fromObb(box_L.transformed(X_WL));
        EXPECT_NEAR(P_W.maxSlack(p_A), 0.0, 1e-12);
        EXPECT_LE(P_W.maxSlack(p_B), 0.0);
        const Vec3 sample = X_WO * cube->points_O()[static_cast<std::size_t>(cp.m_index1)];
        EXPECT_NEAR((sample - p_B).norm(), 0.0, 1e-15) << "m_index1 carries the sample index";
      }
      // Through the base type: the algorithm was placement-new-ed into the dispatcher pool.
      static_cast<btCollisionAlgorithm*>(ours)->~btCollisionAlgorithm();
      u.dispatcher.freeCollisionAlgorithm(ours);
    }
  }
}

// contactPairTest and contactTest reach our algorithm in both argument orders. With the points
// test the contacts are the samples inside the box; with the exact test (the default) the pair
// collides exactly when method 1's LP says the two boxes meet, and carries the samples inside or,
// without any, one contact of the separating-axis test.
TEST(BulletExtension, ContactPairTestReachesOurAlgorithmInBothOrders) {
  for (LinkObstacleTest test : {LinkObstacleTest::kPoints, LinkObstacleTest::kExact}) {
    UserWorld u(test);
    auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 10, 0);
    Obb box_L;
    box_L.half_extents = Vec3(0.15, 0.03, 0.03);
    btLinkPolyhedronShape link_shape(box_L, 0);
    test::Random rng(test::testSeed());
    const Iso3 X_WO = rng.pose(0.5);
    Obb cube_W;
    cube_W.half_extents = Vec3::Constant(0.1);
    cube_W.X_FB = X_WO;
    auto obstacle = makeObject(cube.get(), X_WO, false);
    auto link = makeObject(&link_shape, X_WO, true);
    u.world.addCollisionObject(obstacle.get());
    u.world.addCollisionObject(link.get());
    int hits = 0, sat_only = 0;
    for (int n = 0; n < 60; ++n) {
      const Iso3 X_WL = X_WO * rng.pose(0.18);
      link->setWorldTransform(pose(X_WL));
      double deepest = 0;
      int expect = samplesInside(*cube, X_WO, box_L, X_WL, &deepest);
      if (test == LinkObstacleTest::kExact && expect == 0 &&
          intersectPolyhedra(Polyhedron::fromObb(box_L.transformed(X_WL)),
                             Polyhedron::fromObb(cube_W))
              .intersecting) {
        expect = 1;  // the separating-axis contact
        deepest = std::nan("");
        ++sat_only;
      }
      for (bool link_first : {true, false}) {
        CountContacts cb;
        if (link_first) u.world.contactPairTest(link.get(), obstacle.get(), cb);
        else u.world.contactPairTest(obstacle.get(), link.get(), cb);
        EXPECT_EQ(cb.count, expect) << "pose " << n;
        if (!std::isnan(deepest)) EXPECT_NEAR(cb.deepest, deepest, 1e-12);
        else EXPECT_LT(cb.deepest, 0.0);
      }
      CountContacts any;
      u.world.contactTest(link.get(), any);
      EXPECT_EQ(any.count, expect);
      hits += expect > 0;
    }
    EXPECT_GT(hits, 3);
    std::printf("%s: %d of 60 poses in contact, %d with no sample inside\n",
                test == LinkObstacleTest::kExact ? "exact" : "points", hits, sat_only);
  }
}

TEST(BulletExtension, NoStaleContactsAfterALinkMovesAway) {
  // Plain user world: move into contact, then away while the AABBs (grown by Bullet's contact
  // breaking threshold) still overlap, so the pair survives and processCollision must clear it.
  UserWorld u;
  auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 10, 0);
  Obb box_L;
  box_L.half_extents = Vec3(0.15, 0.03, 0.03);
  btLinkPolyhedronShape link_shape(box_L, 0);
  auto obstacle = makeObject(cube.get(), Iso3(Eigen::Translation3d(0.5, 0, 0.1)), false);
  auto link = makeObject(&link_shape, Iso3(Eigen::Translation3d(0.5, 0, 0.1)), true);
  u.world.addCollisionObject(obstacle.get());
  u.world.addCollisionObject(link.get());
  u.world.performDiscreteCollisionDetection();
  EXPECT_GT(manifoldPoints(u.dispatcher), 0);
  link->setWorldTransform(pose(Iso3(Eigen::Translation3d(0.5, 0, 0.235))));  // 5 mm above
  u.world.performDiscreteCollisionDetection();
  EXPECT_EQ(u.world.getPairCache()->getNumOverlappingPairs(), 1) << "pair must survive";
  EXPECT_EQ(manifoldPoints(u.dispatcher), 0);

  // The robot world, teleporting between random configurations.
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  ManipulatorWorld world(w.robot, w.scene);
  const Checker checker(w.robot, w.scene);
  test::Random rng(test::testSeed());
  for (int n = 0; n < 60; ++n) {
    const std::vector<double> q = test::randomConfiguration(w.robot, rng);
    world.setConfiguration(q);
    world.step();
    Request req;
    req.self_collision = false;
    req.contacts = ContactMode::kPerPair;
    const Result r = checker.check(q, req);
    // Every manifold with points belongs to a pair colliding now.
    for (int i = 0; i < world.dispatcher().getNumManifolds(); ++i) {
      const btPersistentManifold* m = world.dispatcher().getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;
      const int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
      if (m->getBody1()->getUserIndex2() != ManipulatorWorld::kObstacleTag) continue;
      bool found = false;
      for (const PairHit& p : r.pairs) found |= p.link == a && p.obstacle == b;
      EXPECT_TRUE(found) << "stale contact, configuration " << n;
    }
  }
}

TEST(BulletExtension, DeepestContactIsKeptInTheManifold) {
  UserWorld u;
  auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 20, 0);
  test::Random rng(test::testSeed());
  int tested = 0;
  for (int n = 0; n < 30; ++n) {
    Obb box_L;
    box_L.half_extents = rng.vec3(0.03, 0.15);
    btLinkPolyhedronShape link_shape(box_L, 0);
    auto obstacle = makeObject(cube.get(), Iso3::Identity(), false);
    const Iso3 X_WL = rng.pose(0.12);
    auto link = makeObject(&link_shape, X_WL, true);
    u.world.addCollisionObject(obstacle.get());
    u.world.addCollisionObject(link.get());
    u.world.performDiscreteCollisionDetection();
    double expect = 0;
    const int inside = samplesInside(*cube, Iso3::Identity(), box_L, X_WL, &expect);
    double got = 0;
    const int points = manifoldPoints(u.dispatcher, &got);
    if (inside > 0) {
      ++tested;
      EXPECT_LE(points, 4);
      EXPECT_NEAR(got, expect, 1e-12) << "pose " << n << ": " << inside << " samples inside";
    }
    u.world.removeCollisionObject(link.get());
    u.world.removeCollisionObject(obstacle.get());
  }
  EXPECT_GT(tested, 5);
}

TEST(BulletExtension, PoolIsSizedForOurAlgorithms) {
  btManipcdCollisionConfiguration ours;
  EXPECT_GE(ours.getCollisionAlgorithmPool()->getElementSize(),
            btManipcdCollisionConfiguration::algorithmSize());
  // A configuration whose pool slots are too small is refused in Release too (Bullet only
  // asserts in debug builds and overflows the slot otherwise).
  btPoolAllocator small(16, 8);
  btDefaultCollisionConstructionInfo info;
  info.m_collisionAlgorithmPool = &small;
  btDefaultCollisionConfiguration tiny(info);
  btCollisionDispatcher dispatcher(&tiny);
  EXPECT_THROW(btLinkObstacleCollisionAlgorithm::registerAlgorithm(&dispatcher), Error);
  EXPECT_THROW(btLinkPairCollisionAlgorithm::registerAlgorithm(&dispatcher), Error);
  // And the configuration raises a small custom size.
  btDefaultCollisionConstructionInfo sized = btManipcdCollisionConfiguration::sized({});
  EXPECT_GE(sized.m_customCollisionAlgorithmMaxElementSize,
            btManipcdCollisionConfiguration::algorithmSize());
}

TEST(BulletExtension, ShapeTypesAreOnesNoBuiltInAlgorithmReads) {
  EXPECT_NE(kSampledObstacleShapeType, static_cast<int>(SDF_SHAPE_PROXYTYPE));
  EXPECT_NE(kSampledObstacleShapeType, static_cast<int>(CUSTOM_CONCAVE_SHAPE_TYPE));
  EXPECT_TRUE(btBroadphaseProxy::isConcave(kSampledObstacleShapeType));
  EXPECT_TRUE(btBroadphaseProxy::isPolyhedral(kLinkPolyhedronShapeType));
  // An unregistered partner (a sphere) against the obstacle: no crash, no contacts.
  UserWorld u;
  auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1), 10, 0);
  btSphereShape sphere(0.05);
  auto obstacle = makeObject(cube.get(), Iso3::Identity(), false);
  auto ball = makeObject(&sphere, Iso3::Identity(), true);
  u.world.addCollisionObject(obstacle.get());
  u.world.addCollisionObject(ball.get());
  u.world.performDiscreteCollisionDetection();
  EXPECT_EQ(manifoldPoints(u.dispatcher), 0);
  u.world.removeCollisionObject(ball.get());
  u.world.removeCollisionObject(obstacle.get());
}

TEST(BulletExtension, ZeroMarginsAndTheGjkReference) {
  Obb box_L;
  box_L.half_extents = Vec3(0.1, 0.2, 0.3);
  btLinkPolyhedronShape link(box_L);
  EXPECT_EQ(link.getMargin(), 0);
  auto cube = btSampledObstacleShape::box(btVector3(0.1, 0.1, 0.1));
  EXPECT_EQ(cube->exactHull().getMargin(), 0);
  EXPECT_EQ(cube->exactHull().getNumPoints(), 8);
  // A default-margin shape is refused by the oracle.
  btBoxShape fat(btVector3(0.1, 0.1, 0.1));
  EXPECT_THROW(gjkSignedDistance(fat, Iso3::Identity(), link, Iso3::Identity()), Error);
  // Against exact box-box distances (face-face, separated and penetrating; corner-corner).
  test::Random rng(test::testSeed());
  for (int n = 0; n < 50; ++n) {
    const double gap = rng.uniform(-0.05, 0.3);
    const Iso3 X_WB(Eigen::Translation3d(0.1 + 0.1 + gap, 0.05, 0.0));
    const GjkDistance d = gjkSignedDistance(link, Iso3::Identity(), cube->exactHull(), X_WB);
    ASSERT_TRUE(d.valid);
    EXPECT_NEAR(d.distance, gap, 1e-9) << "gap " << gap;
  }
  const Iso3 corner(Eigen::Translation3d(0.3, 0.4, 0.5));
  const GjkDistance c = gjkSignedDistance(link, Iso3::Identity(), cube->exactHull(), corner);
  EXPECT_NEAR(c.distance, std::sqrt(3.0) * 0.1, 1e-12) << "sharp corners (no margin rounding)";
}

// Found by `manipcd validate --scene 2 --configs 100000` (seed 1, configurations 5555 and 37652):
// btGjkPairDetector reports a positive distance for a penetrating link/box pair in one argument
// order and a penetration in the other. validate therefore queries both orders and settles a
// conflict by a checked certificate; this test keeps the evidence.
TEST(BulletExtension, GjkCanMissAShallowPenetrationInOneArgumentOrder) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene2");
  const std::vector<std::vector<double>> qs = {
      {1.7497195851986298, 1.8404105556092776, 0.82741285729357006, 1.7763087002035136,
       -1.3115395125444564, -2.8535825211261194},
      {-1.7020093384065467, 1.0613345401300012, 1.5420666528641902, -0.78228968879812566,
       -1.1528242001380979, -5.4200606379213534}};
  const std::vector<std::string> obstacles = {"left_11", "stack_12"};
  const int link = w.robot.linkIndex("link4");
  ASSERT_GE(link, 0);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    int o = -1;
    for (std::size_t i = 0; i < w.scene.obstacles.size(); ++i)
      if (w.scene.obstacles[i].name == obstacles[k]) o = static_cast<int>(i);
    ASSERT_GE(o, 0);
    const Obstacle& obs = w.scene.obstacles[o];
    const Iso3 X_WL = forwardKinematics(w.robot, qs[k])[link];
    const Obb box_W = w.robot.links()[link].obb_L->transformed(X_WL);
    // The exact answer: a common point well inside both solids.
    const IntersectionResult lp = intersectPolyhedra(Polyhedron::fromObb(box_W), obs.polyhedron_W);
    ASSERT_TRUE(lp.intersecting);
    EXPECT_LT(Polyhedron::fromObb(box_W).maxSlack(lp.witness), -5e-4);
    EXPECT_LT(obs.polyhedron_W.maxSlack(lp.witness), -5e-4);
    // GJK in both orders: at least one sees the penetration (the reference validate uses).
    auto hull_L = makeReferenceHull(w.robot.links()[link].obb_L->corners());
    auto hull_O = makeReferenceHull(obs.polyhedron_W.vertices);
    const GjkDistance ab = gjkSignedDistance(*hull_L, X_WL, *hull_O, Iso3::Identity());
    const GjkDistance ba = gjkSignedDistance(*hull_O, Iso3::Identity(), *hull_L, X_WL);
    EXPECT_LT(std::min(ab.distance, ba.distance), 0.0);
    // The method-2 world sees it too (samples inside the link).
    ManipulatorWorld world(w.robot, w.scene);
    world.setConfiguration(qs[k]);
    world.step();
    const std::vector<PairKey> pairs = keys(world.collidingPairs());
    EXPECT_NE(std::find(pairs.begin(), pairs.end(), PairKey{link, o, -1}), pairs.end());
  }
}

// Found by `manipcd validate --scene 1 --configs 1000000` (configuration 557459): GJK reports
// +4.8 mm in both argument orders for link boxes 1 and 6 that share a point 0.7 mm inside both.
// validate accepts a separation only when the returned normal separates the vertices; here it
// does not.
TEST(BulletExtension, GjkSeparationIsAcceptedOnlyWithASeparatingPlane) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  const std::vector<double> q = {2.8599510551520968, 1.4910918198285601, 2.6873721156238206,
                                 0.16004163425561613, -1.7851983052426523, -2.8509062533791978};
  const int a = 1, b = 6;
  const std::vector<Iso3> X_WL = forwardKinematics(w.robot, q);
  const Obb A = w.robot.links()[a].obb_L->transformed(X_WL[a]);
  const Obb B = w.robot.links()[b].obb_L->transformed(X_WL[b]);
  const Polyhedron P_A = Polyhedron::fromObb(A), P_B = Polyhedron::fromObb(B);
  ASSERT_TRUE(obbsOverlapSat(A, B));
  const IntersectionResult lp = intersectPolyhedra(P_A, P_B);
  ASSERT_TRUE(lp.intersecting);
  EXPECT_LT(std::max(P_A.maxSlack(lp.witness), P_B.maxSlack(lp.witness)), -5e-4);
  auto hull_A = makeReferenceHull(w.robot.links()[a].obb_L->corners());
  auto hull_B = makeReferenceHull(w.robot.links()[b].obb_L->corners());
  for (bool swap : {false, true}) {
    const GjkDistance g = swap ? gjkSignedDistance(*hull_B, X_WL[b], *hull_A, X_WL[a])
                               : gjkSignedDistance(*hull_A, X_WL[a], *hull_B, X_WL[b]);
    if (g.distance <= 0) continue;  // a fixed Bullet would see the penetration
    const Polyhedron& first = swap ? P_B : P_A;
    const Polyhedron& second = swap ? P_A : P_B;
    double min_first = 1e300, max_second = -1e300;
    for (const Vec3& v : first.vertices) min_first = std::min(min_first, g.normal_on_b_W.dot(v));
    for (const Vec3& v : second.vertices) max_second = std::max(max_second, g.normal_on_b_W.dot(v));
    EXPECT_LE(min_first, max_second) << "the claimed separating plane must fail the check";
  }
}

TEST(BulletExtension, ExampleProgramOutput) {
  FILE* p = popen(MANIPCD_BULLET_EXAMPLE " 2>&1", "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ASSERT_EQ(pclose(p), 0) << out;
  const char* expect[] = {
      "obstacle: 602 samples, covering radius 0.0141 m",
      "step 0: link at (0.900, 0, 0.100): manifold 0 points, deepest 0.0000; contactPairTest 0 "
      "contacts, deepest 0.0000",
      "step 1: link at (0.620, 0, 0.100): manifold 4 points, deepest -0.0300; contactPairTest 9 "
      "contacts, deepest -0.0300",
      "step 2: link at (0.500, 0, 0.100): manifold 4 points, deepest -0.0300; contactPairTest 18 "
      "contacts, deepest -0.0300",
      "step 3: link at (0.500, 0, 0.235): manifold 0 points, deepest 0.0000; contactPairTest 0 "
      "contacts, deepest 0.0000",
      "step 4: link at (0.900, 0, 0.100): manifold 0 points, deepest 0.0000; contactPairTest 0 "
      "contacts, deepest 0.0000",
  };
  for (const char* line : expect) EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
}

}  // namespace
}  // namespace manipcd
