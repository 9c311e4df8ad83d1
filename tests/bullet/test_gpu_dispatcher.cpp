// btGpuCollisionDispatcher: the whole step's link–obstacle pairs in one GPU launch, and contacts,
// pairs and manifolds identical to the plain dispatcher's. Without a GPU the same tests check
// the fallback (every pair on the CPU path) and say so.
#include <gtest/gtest.h>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <iostream>

#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/bullet/CollisionDispatch/btGpuCollisionDispatcher.h"
#include "manipcd/bullet/CollisionDispatch/btLinkObstacleCollisionAlgorithm.h"
#include "manipcd/bullet/CollisionDispatch/btManipcdCollisionConfiguration.h"
#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/gpu/gpu_checker.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

void expectSameContacts(const std::vector<Contact>& a, const std::vector<Contact>& b, const std::string& where) {
  ASSERT_EQ(a.size(), b.size()) << where;
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_TRUE(a[i].link == b[i].link && a[i].obstacle == b[i].obstacle && a[i].other_link == b[i].other_link &&
                a[i].point == b[i].point && a[i].p_W == b[i].p_W && a[i].normal_W == b[i].normal_W &&
                a[i].depth == b[i].depth)
        << where << ": contact " << i;
}

/// Manifold contents, order-independent: (body pair, point count, deepest distance).
std::vector<std::tuple<const void*, const void*, int, double>> manifolds(btCollisionDispatcher& d,
                                                                         ManipulatorWorld& w) {
  std::vector<std::tuple<const void*, const void*, int, double>> out;
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    const btPersistentManifold* m = d.getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    double deepest = 0;
    for (int k = 0; k < m->getNumContacts(); ++k)
      deepest = std::min(deepest, static_cast<double>(m->getContactPoint(k).getDistance()));
    // Identify bodies by their link/obstacle index, not by address (two worlds).
    const auto* a = static_cast<const btCollisionObject*>(m->getBody0());
    const auto* b = static_cast<const btCollisionObject*>(m->getBody1());
    out.emplace_back(reinterpret_cast<const void*>(static_cast<std::intptr_t>(a->getUserIndex() * 4 + a->getUserIndex2())),
                     reinterpret_cast<const void*>(static_cast<std::intptr_t>(b->getUserIndex() * 4 + b->getUserIndex2())),
                     m->getNumContacts(), deepest);
  }
  (void)w;
  std::sort(out.begin(), out.end());
  return out;
}

class GpuDispatcherOnScene : public ::testing::TestWithParam<const char*> {};

TEST_P(GpuDispatcherOnScene, SameStepResultsAsThePlainDispatcher) {
  const test::LoadedScenario& s = test::loadBuiltinScenario(GetParam());
  ManipulatorWorld cpu(s.robot, s.scene);
  ManipulatorWorldOptions opts;
  opts.gpu_dispatch = true;
  ManipulatorWorld gpu(s.robot, s.scene, opts);
  ASSERT_NE(gpu.gpuDispatcher(), nullptr);
  EXPECT_EQ(cpu.gpuDispatcher(), nullptr);
  const bool on_gpu = gpu.gpuDispatcher()->usesGpu();
  EXPECT_EQ(on_gpu, gpu::gpuAvailable());
  std::cout << "[ dispatch ] " << (on_gpu ? "GPU: " : "CPU fallback: ") << gpu.gpuDispatcher()->status() << "\n";
  test::Random rng(test::testSeed());
  int colliding = 0, launched = 0;
  for (int n = 0; n < 150; ++n) {
    const std::vector<double> q = test::randomConfiguration(s.robot, rng);
    cpu.setConfiguration(q);
    gpu.setConfiguration(q);
    cpu.step();
    gpu.step();
    const std::string where = std::string(GetParam()) + " config " + std::to_string(n);
    const std::vector<PairHit> pa = cpu.collidingPairs(), pb = gpu.collidingPairs();
    ASSERT_EQ(pa.size(), pb.size()) << where;
    for (std::size_t i = 0; i < pa.size(); ++i)
      ASSERT_TRUE(pa[i].link == pb[i].link && pa[i].obstacle == pb[i].obstacle && pa[i].other_link == pb[i].other_link)
          << where;
    expectSameContacts(cpu.contacts(), gpu.contacts(), where);
    if (HasFatalFailure()) return;
    EXPECT_EQ(manifolds(cpu.dispatcher(), cpu), manifolds(gpu.dispatcher(), gpu)) << where;
    const btGpuCollisionDispatcher::StepStats& st = gpu.gpuDispatcher()->lastStep();
    if (on_gpu) {
      // One launch whenever the broadphase let any link–obstacle pair through.
      EXPECT_LE(st.launches, 1u);
      EXPECT_EQ(st.launches > 0, st.pairs > 0) << where;
      EXPECT_LE(st.candidates, st.tests);
    } else {
      EXPECT_EQ(st.launches, 0u);
    }
    launched += st.launches > 0;
    colliding += !pa.empty();
  }
  std::cout << "[ dispatch ] " << GetParam() << ": " << colliding << " colliding steps, " << launched
            << " steps with a launch, of 150\n";
  EXPECT_GT(colliding, 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuDispatcherOnScene,
                         ::testing::Values("scene1", "scene2", "scene3", "table_scan"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

struct ContactList : btCollisionWorld::ContactResultCallback {
  std::vector<std::pair<int, double>> points;  // (sample, distance)
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int index0,
                           const btCollisionObjectWrapper*, int, int index1) override {
    points.emplace_back(std::max(index0, index1), cp.getDistance());
    return 0;
  }
};

TEST(GpuDispatcher, MovedObstacleAndContactPairTestMatchThePlainDispatcher) {
  // A user's world (not ManipulatorWorld): an obstacle away from the origin, rotated, so the
  // link box is sent in the obstacle's frame; contactPairTest goes through the CPU path.
  btManipcdCollisionConfiguration config;
  btCollisionDispatcher plain(&config);
  btGpuCollisionDispatcher batched(&config);
  btDbvtBroadphase bp_plain, bp_batched;
  btCollisionWorld w_plain(&plain, &bp_plain, &config), w_batched(&batched, &bp_batched, &config);
  auto cube = btSampledObstacleShape::box(btVector3(0.2, 0.15, 0.1), 12, 0);
  const Obb box_L{Iso3::Identity(), Vec3(0.05, 0.2, 0.04)};
  btLinkPolyhedronShape link_shape(box_L, 0);
  test::Random rng(test::testSeed());
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  auto add = [&](btCollisionWorld& w, btCollisionShape* shape, const btTransform& X, bool kinematic) {
    auto o = std::make_unique<btCollisionObject>();
    o->setCollisionShape(shape);
    o->setWorldTransform(X);
    o->setCollisionFlags(kinematic ? btCollisionObject::CF_KINEMATIC_OBJECT : btCollisionObject::CF_STATIC_OBJECT);
    o->setActivationState(DISABLE_DEACTIVATION);
    w.addCollisionObject(o.get());
    objects.push_back(std::move(o));
    return objects.back().get();
  };
  btTransform X_WO(btQuaternion(btVector3(0.3, 1, 0.2).normalized(), 0.7), btVector3(0.4, -0.2, 0.3));
  btCollisionObject* obs_p = add(w_plain, cube.get(), X_WO, false);
  btCollisionObject* obs_b = add(w_batched, cube.get(), X_WO, false);
  btCollisionObject* link_p = add(w_plain, &link_shape, btTransform::getIdentity(), true);
  btCollisionObject* link_b = add(w_batched, &link_shape, btTransform::getIdentity(), true);
  int touching = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Quaterniond r = rng.rotation();
    const btTransform X_WL(btQuaternion(r.x(), r.y(), r.z(), r.w()),
                           X_WO.getOrigin() + btVector3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)));
    link_p->setWorldTransform(X_WL);
    link_b->setWorldTransform(X_WL);
    w_plain.performDiscreteCollisionDetection();
    w_batched.performDiscreteCollisionDetection();
    ASSERT_EQ(plain.getNumManifolds(), batched.getNumManifolds());
    for (int i = 0; i < plain.getNumManifolds(); ++i) {
      const btPersistentManifold* a = plain.getManifoldByIndexInternal(i);
      const btPersistentManifold* b = batched.getManifoldByIndexInternal(i);
      ASSERT_EQ(a->getNumContacts(), b->getNumContacts()) << "step " << n;
      for (int k = 0; k < a->getNumContacts(); ++k) {
        EXPECT_EQ(a->getContactPoint(k).getDistance(), b->getContactPoint(k).getDistance());
        EXPECT_EQ(a->getContactPoint(k).m_positionWorldOnB, b->getContactPoint(k).m_positionWorldOnB);
      }
      touching += a->getNumContacts() > 0;
    }
    ContactList cp, cb;
    w_plain.contactPairTest(link_p, obs_p, cp);
    w_batched.contactPairTest(link_b, obs_b, cb);
    EXPECT_EQ(cp.points, cb.points) << "step " << n;
  }
  std::cout << "[ dispatch ] moved obstacle: " << touching << " of 200 steps in contact\n";
  EXPECT_GT(touching, 10);
  EXPECT_LT(touching, 190);
  for (auto& o : objects) {
    if (o.get() == obs_p || o.get() == link_p) w_plain.removeCollisionObject(o.get());
    else w_batched.removeCollisionObject(o.get());
  }
}

}  // namespace
}  // namespace manipcd
