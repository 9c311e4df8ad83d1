// The physics replay: the RV-2F-Q as a btMultiBody whose contacts with obstacles come from our
// narrow phase. Checks that the multibody matches forward kinematics, that a pushed light box
// moves away from the link (normal and depth signs), that a static obstacle stops the arm within
// a stated penetration tolerance while the free arm reaches its target, and that bad masses fail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/bullet/Dynamics/ManipulatorDynamicsWorld.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "sim/dynamics.h"
#include "sim/trajectory.h"
#include "util/random_geometry.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

// The stated tolerance (docs and README say the same): the deepest link–obstacle penetration
// while a static obstacle blocks the arm, at 240 Hz with motors of at most 200 N·m.
constexpr double kPenetrationTolerance = 0.01;  // metres

const RobotModel& robot() { return test::loadBuiltinScenario("scene1").robot; }

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("manipcd_dyn_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A box obstacle: centre, edge, and a mass ("" for a static one).
struct BoxSpec {
  Vec3 c;
  double size;
  std::string mass;
};

// A scene of box obstacles (named box0, box1, ...), loaded through the YAML loader like any user
// scene.
Scene boxesScene(const std::string& name, const std::vector<BoxSpec>& boxes) {
  const fs::path file = tempDir() / (name + ".yaml");
  std::ofstream out(file);
  out << "name: " << name << "\nrobot: " << MANIPCD_TEST_ASSETS_DIR
      << "/robots/rv2fq/rv2fq.urdf\nsrdf: " << MANIPCD_TEST_ASSETS_DIR
      << "/robots/rv2fq/rv2fq.srdf\nobstacles:\n";
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const BoxSpec& b = boxes[i];
    out << "  - name: box" << i << "\n    pose: {xyz: [" << b.c.x() << ", " << b.c.y() << ", " << b.c.z()
        << "]}\n    box: {size: [" << b.size << ", " << b.size << ", " << b.size << "]}\n";
    if (!b.mass.empty()) out << "    mass: " << b.mass << "\n";
  }
  out.close();
  return loadScene(file);
}

// A scene with one box obstacle (centre c, edge `size`), optionally dynamic.
Scene boxScene(const std::string& name, const Vec3& c, double size, const std::string& mass) {
  return boxesScene(name, {{c, size, mass}});
}

// The forearm (link4) box centre in W at q.
Vec3 forearmCentre(const std::vector<double>& q) {
  const int l = robot().linkIndex("link4");
  return forwardKinematics(robot(), q)[l] * robot().links()[l].obb_L->X_FB.translation();
}

// A J1 sweep from 0 to `j1_end` over `seconds` with the other joints fixed, sampled at 10 Hz,
// then held for a second.
struct Sweep {
  std::vector<std::vector<double>> q;
  std::vector<double> t;
};
Sweep sweep(std::vector<double> pose, double j1_end, double seconds) {
  Sweep s;
  const int n = static_cast<int>(std::lround(seconds * 10));
  for (int k = 0; k <= n + 10; ++k) {
    pose[0] = j1_end * std::min(1.0, double(k) / n);
    s.q.push_back(pose);
    s.t.push_back(0.1 * k);
  }
  return s;
}

TEST(Dynamics, MultiBodyMatchesForwardKinematicsAndUsesOurShapes) {
  const Scene scene = boxScene("fk", Vec3(2, 2, 0.5), 0.1, "");
  ManipulatorDynamicsWorld world(robot(), scene);
  test::Random rng(test::testSeed());
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<double> q = test::randomConfiguration(robot(), rng);
    world.resetConfiguration(q);
    const std::vector<double> got = world.jointPositions();
    for (std::size_t j = 0; j < q.size(); ++j) EXPECT_DOUBLE_EQ(got[j], q[j]);
    const std::vector<Iso3> X_WL = forwardKinematics(robot(), q);
    int colliders = 0;
    for (int l : robot().collisionLinks()) {
      btMultiBodyLinkCollider* col = world.linkCollider(l);
      ASSERT_NE(col, nullptr);
      ++colliders;
      // Our shape, so link–obstacle pairs reach btLinkObstacleCollisionAlgorithm.
      ASSERT_EQ(col->getCollisionShape()->getShapeType(), kLinkPolyhedronShapeType);
      const auto* shape = dynamic_cast<const btLinkPolyhedronShape*>(col->getCollisionShape());
      ASSERT_NE(shape, nullptr);
      EXPECT_EQ(shape->linkIndex(), l);
      // The collider frame is the OBB's frame at FK.
      const Iso3 X_WI = X_WL[l] * robot().links()[l].obb_L->X_FB;
      const btTransform& T = col->getWorldTransform();
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(T.getOrigin()[r], X_WI.translation()[r], 1e-9) << "link " << l;
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(T.getBasis()[r][c], X_WI.linear()(r, c), 1e-9) << "link " << l;
      }
    }
    EXPECT_EQ(colliders, 6);
  }
}

TEST(Dynamics, HoldsAPoseAgainstGravity) {
  const Scene scene = boxScene("hold", Vec3(2, 2, 0.5), 0.1, "");
  ManipulatorDynamicsWorld world(robot(), scene);
  const std::vector<double> q = {0.3, 0.9, 1.2, 0.0, 0.6, 0.0};
  world.resetConfiguration(q);
  for (int k = 0; k < 480; ++k) world.stepSimulation();
  const std::vector<double> got = world.jointPositions();
  for (std::size_t j = 0; j < q.size(); ++j) EXPECT_NEAR(got[j], q[j], 0.01) << "joint " << j;
}

// The pose the sweeps use: arm bent forward so that the forearm passes low over the floor.
std::vector<double> lowPose() {
  std::vector<double> best;
  double best_err = 1e9;
  for (double j2 = 0.0; j2 <= 2.0; j2 += 0.05)
    for (double j3 = 0.0; j3 <= 2.7; j3 += 0.05) {
      const std::vector<double> q = {0.0, j2, j3, 0.0, 0.0, 0.0};
      const Vec3 c = forearmCentre(q);
      bool above = true;  // every link box above the floor
      const std::vector<Iso3> X = forwardKinematics(robot(), q);
      for (int l : robot().collisionLinks())
        for (const Vec3& p : robot().links()[l].obb_L->transformed(X[l]).corners())
          above &= p.z() > 0.01;
      const double err = std::abs(c.z() - 0.08);
      if (above && c.head<2>().norm() > 0.3 && err < best_err) {
        best_err = err;
        best = q;
      }
    }
  return best;
}

TEST(Dynamics, ArmPushesALightBoxAwayFromTheLink) {
  const std::vector<double> pose = lowPose();
  ASSERT_FALSE(pose.empty());
  std::vector<double> hit = pose;
  hit[0] = 0.8;
  const Vec3 c_hit = forearmCentre(hit);
  const double size = 0.1;
  const Vec3 box_c(c_hit.x(), c_hit.y(), size / 2);  // on the floor, where the forearm passes
  const Scene scene = boxScene("push", box_c, size, "0.2");
  ASSERT_TRUE(scene.obstacles[0].mass.has_value());
  sim::DynamicsStepEngine engine(robot(), scene);
  const Sweep s = sweep(pose, 1.6, 2.0);
  Vec3 towards_box = Vec3::Zero();
  Vec3 box_at_contact = Vec3::Zero();
  int contact_steps = 0;
  Iso3 motion = Iso3::Identity();
  for (std::size_t k = 0; k < s.q.size(); ++k) {
    const sim::StepOutcome o = engine.step(s.q[k], s.t[k]);
    ASSERT_EQ(o.obstacle_poses.size(), 1u);
    motion = o.obstacle_poses[0];
    if (k == 5) {  // resting on the ground plane before the arm arrives
      EXPECT_NEAR((motion * box_c).z(), box_c.z(), 0.005);
      EXPECT_LT((motion * box_c - box_c).norm(), 0.005);
    }
    if (o.result.colliding) {
      for (const Contact& c : o.result.contacts) {
        EXPECT_LE(c.depth, 0.0);
        EXPECT_NEAR(c.normal_W.norm(), 1.0, 1e-9);
      }
      if (contact_steps++ == 0) {
        const int l = o.result.contacts.front().link;
        const Vec3 link_c = o.X_WL[l] * robot().links()[l].obb_L->X_FB.translation();
        box_at_contact = motion * box_c;
        towards_box = box_at_contact - link_c;
        towards_box.z() = 0.0;
        towards_box.normalize();
      }
    }
  }
  ASSERT_GT(contact_steps, 0) << "the arm never touched the box";
  const Vec3 displacement = motion * box_c - box_at_contact;
  std::cout << "box displaced by " << displacement.transpose() << " m, along link->box "
            << displacement.dot(towards_box) << " m; deepest contact "
            << engine.deepestPenetration() << " m\n";
  EXPECT_GT(displacement.dot(towards_box), 0.05);
  // It slid on the floor, it did not sink or fly.
  EXPECT_NEAR((motion * box_c).z(), box_c.z(), 0.02);
}

// Depth of the deepest link box corner inside the obstacle's exact solid (0 if none): a measure
// of penetration that does not depend on the obstacle's samples.
double deepestCorner(const sim::StepOutcome& o, const Polyhedron& obstacle_W) {
  double deepest = 0.0;
  for (int l : robot().collisionLinks())
    for (const Vec3& p : robot().links()[l].obb_L->transformed(o.X_WL[l]).corners())
      deepest = std::min(deepest, obstacle_W.maxSlack(p));
  return deepest;
}

TEST(Dynamics, StaticObstacleStopsTheArmWithinTolerance) {
  const std::vector<double> pose = {0.0, 0.6, 1.3, 0.0, 0.0, 0.0};
  std::vector<double> hit = pose;
  hit[0] = 0.8;
  const Vec3 c_hit = forearmCentre(hit);
  const Sweep s = sweep(pose, 1.6, 2.0);

  // Without the obstacle (it is far away) the arm reaches the end of the sweep.
  {
    const Scene free_scene = boxScene("free", Vec3(2, 2, 0.5), 0.1, "");
    sim::DynamicsStepEngine engine(robot(), free_scene);
    sim::StepOutcome last;
    for (std::size_t k = 0; k < s.q.size(); ++k) last = engine.step(s.q[k], s.t[k]);
    EXPECT_FALSE(last.result.colliding);
    EXPECT_NEAR(last.q_measured[0], 1.6, 0.01);
    for (std::size_t j = 1; j < pose.size(); ++j) EXPECT_NEAR(last.q_measured[j], pose[j], 0.02);
  }

  const Scene scene = boxScene("wall", c_hit, 0.12, "");
  ASSERT_FALSE(scene.obstacles[0].mass.has_value());
  sim::DynamicsStepEngine engine(robot(), scene);
  double max_j1 = 0.0, deepest_corner = 0.0;
  int contact_steps = 0;
  for (std::size_t k = 0; k < s.q.size(); ++k) {
    const sim::StepOutcome o = engine.step(s.q[k], s.t[k]);
    max_j1 = std::max(max_j1, o.q_measured[0]);
    deepest_corner = std::min(deepest_corner, deepestCorner(o, scene.obstacles[0].polyhedron_W));
    contact_steps += o.result.colliding ? 1 : 0;
  }
  std::cout << "blocked: J1 reached " << max_j1 << " rad (commanded 1.6), deepest contact "
            << engine.deepestPenetration() << " m over " << engine.substeps()
            << " substeps, deepest link corner " << deepest_corner << " m\n";
  EXPECT_GT(contact_steps, 0);
  EXPECT_LT(max_j1, 0.8);
  EXPECT_GT(engine.deepestPenetration(), -kPenetrationTolerance);
  EXPECT_GT(deepest_corner, -kPenetrationTolerance);
}

TEST(Dynamics, BadMassIsAOneLineError) {
  for (const char* bad : {"-1", ".nan", "heavy", "0", "[1, 2]", ".inf"}) {
    try {
      boxScene("badmass", Vec3(0.5, 0, 0.05), 0.1, bad);
      ADD_FAILURE() << "mass " << bad << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_NE(msg.find("badmass.yaml"), std::string::npos) << msg;
      EXPECT_NE(msg.find("mass"), std::string::npos) << msg;
    }
  }
  EXPECT_DOUBLE_EQ(*boxScene("goodmass", Vec3(0.5, 0, 0.05), 0.1, "2.5").obstacles[0].mass, 2.5);
}

}  // namespace
}  // namespace manipcd

namespace manipcd {
namespace {
// The lowest and highest z of obstacle o's corners where the world has moved it.
std::pair<double, double> zRange(const ManipulatorDynamicsWorld& world, const Scene& scene, int o) {
  double lo = 1e9, hi = -1e9;
  const Iso3 motion = world.obstacleMotion(o);
  for (const Vec3& v : scene.obstacles[o].polyhedron_W.vertices) {
    lo = std::min(lo, (motion * v).z());
    hi = std::max(hi, (motion * v).z());
  }
  return {lo, hi};
}

// Resting obstacles keep at most two hull margins apart; sinking in is bounded by the solver.
constexpr double kRestTolerance = 2 * ManipulatorDynamicsWorld::kObstacleHullMargin + 0.003;

// A dynamic box dropped onto a static one (far from the robot) comes to rest on its top face
// instead of falling through to the ground.
TEST(Dynamics, DynamicBoxComesToRestOnAStaticOne) {
  const Scene scene = boxesScene("table", {{Vec3(2, 2, 0.1), 0.2, ""}, {Vec3(2.01, 1.99, 0.45), 0.1, "1.0"}});
  ManipulatorDynamicsWorld world(robot(), scene);
  for (int k = 0; k < 720; ++k) world.stepSimulation();
  const auto [lo, hi] = zRange(world, scene, 1);
  EXPECT_NEAR(lo, 0.2, kRestTolerance) << "the box should rest on the table top (z = 0.2)";
  EXPECT_NEAR(hi - lo, 0.1, 1e-3) << "resting flat (tilted by under 0.01 rad)";
  const btRigidBody* body = world.obstacleBody(1);
  EXPECT_LT(body->getLinearVelocity().length(), 0.02);
  const Iso3 motion = world.obstacleMotion(1);
  const Vec3 c = motion * Vec3(2.01, 1.99, 0.45);
  EXPECT_NEAR(c.x(), 2.01, 0.01);
  EXPECT_NEAR(c.y(), 1.99, 0.01);
  EXPECT_TRUE(world.obstacleMotion(0).isApprox(Iso3::Identity())) << "the table is static";
}

// Two dynamic boxes dropped one above the other stack on the ground plane.
TEST(Dynamics, DynamicBoxesStack) {
  const Scene scene =
      boxesScene("stack", {{Vec3(2, -2, 0.06), 0.1, "1.0"}, {Vec3(2, -2, 0.25), 0.08, "0.5"}});
  ManipulatorDynamicsWorld world(robot(), scene);
  for (int k = 0; k < 720; ++k) world.stepSimulation();
  const auto [lo0, hi0] = zRange(world, scene, 0);
  const auto [lo1, hi1] = zRange(world, scene, 1);
  EXPECT_NEAR(lo0, 0.0, kRestTolerance) << "the lower box rests on the ground";
  EXPECT_NEAR(lo1, hi0, kRestTolerance) << "the upper box rests on the lower one";
  EXPECT_NEAR(hi1 - lo1, 0.08, 1e-3) << "resting flat";
}

// Static obstacles still never pair with each other: their overlap is the scene's business.
TEST(Dynamics, StaticObstaclesNeverPairWithEachOther) {
  const Scene scene = boxesScene("overlap", {{Vec3(2, 2, 0.1), 0.2, ""}, {Vec3(2.05, 2, 0.1), 0.2, ""},
                                             {Vec3(-2, 2, 0.3), 0.1, "1.0"}});
  ManipulatorDynamicsWorld world(robot(), scene);
  world.detectCollisions();
  btBroadphasePairArray& pairs = world.world().getPairCache()->getOverlappingPairArray();
  for (int i = 0; i < pairs.size(); ++i) {
    const auto* a = static_cast<const btCollisionObject*>(pairs[i].m_pProxy0->m_clientObject);
    const auto* b = static_cast<const btCollisionObject*>(pairs[i].m_pProxy1->m_clientObject);
    const bool a_static =
        a->getUserIndex2() == ManipulatorWorld::kObstacleTag && a->isStaticObject();
    const bool b_static =
        b->getUserIndex2() == ManipulatorWorld::kObstacleTag && b->isStaticObject();
    EXPECT_FALSE(a_static && b_static) << "obstacles " << a->getUserIndex() << " and " << b->getUserIndex();
  }
}

// The physics lets links pass through each other, but a step whose measured configuration
// self-collides reports those pairs: the same ones the Checker finds there.
TEST(Dynamics, SelfCollisionIsReportedThoughNotResolved) {
  const Scene far = boxScene("self", Vec3(2, 2, 0.5), 0.1, "");
  Scene none;
  const Checker self(robot(), none);
  Request per_pair;
  per_pair.contacts = ContactMode::kPerPair;
  test::Random rng(test::testSeed());
  int colliding = 0, free = 0;
  for (int trial = 0; trial < 400 && (colliding < 5 || free < 5); ++trial) {
    const std::vector<double> q = test::randomConfiguration(robot(), rng);
    const Result want = self.check(q, per_pair);
    if (want.colliding ? colliding >= 5 : free >= 5) continue;
    (want.colliding ? colliding : free) += 1;
    sim::DynamicsStepEngine engine(robot(), far);
    const sim::StepOutcome o = engine.step(q, 0.0);  // the first step puts the arm at q
    std::vector<std::pair<int, int>> got, expected;
    for (const PairHit& p : o.result.pairs) {
      EXPECT_GE(p.other_link, 0) << "the only obstacle is 2 m away";
      got.emplace_back(p.link, p.other_link);
    }
    for (const PairHit& p : want.pairs) expected.emplace_back(p.link, p.other_link);
    EXPECT_EQ(got, expected) << "trial " << trial;
    EXPECT_EQ(o.result.colliding, want.colliding) << "trial " << trial;
  }
  EXPECT_EQ(colliding, 5) << "too few self-colliding random configurations to test";
  EXPECT_EQ(free, 5);
}

// Scene 1 with its block made dynamic: the default trajectory presses into it; the block may be
// pushed or tipped (into the static cabinet too, since obstacles collide with one another) but
// never sinks through the ground plane.
TEST(Dynamics, PushedBlockStaysOnTheGround) {
  const test::LoadedScenario& w = test::loadBuiltinScenario("scene1");
  Scene scene = w.scene;
  scene.obstacles[0].mass = 0.5;
  const sim::Trajectory t = sim::loadTrajectoryCsv(*w.scene.trajectory, w.robot, false);
  sim::DynamicsStepEngine engine(w.robot, scene);
  const Polyhedron& block_W = scene.obstacles[0].polyhedron_W;
  for (std::size_t s = 0; s < t.q.size(); ++s) {
    const sim::StepOutcome o = engine.step(t.q[s], 0.1 * double(s));
    double lowest = 1e9;
    for (const Vec3& v : block_W.vertices) lowest = std::min(lowest, (o.obstacle_poses[0] * v).z());
    if (s % 10 == 0)
      std::cout << "step " << s << " block centre "
                << (o.obstacle_poses[0] * Vec3(0.45, 0, 0.1)).transpose() << " lowest corner "
                << lowest << "\n";
    EXPECT_GT(lowest, -0.01) << "step " << s;
  }
}
}  // namespace
}  // namespace manipcd
