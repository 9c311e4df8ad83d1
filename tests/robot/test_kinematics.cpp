// Forward kinematics of the RV-2F-Q against hand computation, and the two forms of eq. 8.
#include "manipcd/robot/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "manipcd/core/error.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

const fs::path kRv2fqDir = fs::path(MANIPCD_TEST_ASSETS_DIR) / "robots" / "rv2fq";
const fs::path kData = fs::path(MANIPCD_TEST_DATA_DIR) / "robots";

double deg(double d) { return d * std::numbers::pi / 180.0; }

const RobotModel& rv2fq() {
  static const RobotModel robot =
      RobotModel::loadUrdf(kRv2fqDir / "rv2fq.urdf", kRv2fqDir / "rv2fq.srdf");
  return robot;
}

Vec3 flange(const std::vector<double>& q, const Iso3& X_WB = Iso3::Identity()) {
  const RobotModel& robot = rv2fq();
  return forwardKinematics(robot, q, X_WB)[robot.linkIndex("link6")].translation();
}

std::vector<double> randomConfiguration(const RobotModel& robot, test::Random& rng) {
  std::vector<double> q;
  for (int j : robot.dofJoints()) {
    const Joint& joint = robot.joints()[j];
    const double lo = std::isfinite(joint.lower) ? joint.lower : -2.0 * std::numbers::pi;
    const double hi = std::isfinite(joint.upper) ? joint.upper : 2.0 * std::numbers::pi;
    q.push_back(rng.uniform(lo, hi));
  }
  return q;
}

// Hand derivation of the RV-2F-Q flange position (origin of link6; tool0 coincides with it).
// Zero pose: arm straight up, all frames aligned with the base. Joint origins in the parent:
//   j1 (0,0,0.100), j2 (0,0,0.195), j3 (0,0,0.230), j4 (-0.050,0,0.100), j5 (0,0,0.170),
//   j6 (0,0,0.070); axes j1 z, j2 y, j3 y, j4 z, j5 y, j6 z.
// So J2 sits at (0,0,0.295), J3 at (0,0,0.525), J4's axis is the vertical line x = -0.050 (the
// elbow offset), J5 at (-0.050,0,0.795) = J3 + (-0.050, 0, 0.270), flange at (-0.050,0,0.865).
// Rotations: R_y(t) maps (x,y,z) to (x cos t + z sin t, y, -x sin t + z cos t), so R_y(90deg)
// maps (x,y,z) to (z,y,-x); R_z(90deg) maps (x,y,z) to (-y,x,z). The flange relative to J2 is
// (-0.05, 0, 0.57) and relative to J3 is (-0.05, 0, 0.34) when the joints after them are zero.
TEST(Kinematics, Rv2fqZeroPose) {
  const RobotModel& robot = rv2fq();
  const std::vector<Iso3> X_WL = forwardKinematics(robot, std::vector<double>(6, 0.0));
  const auto at = [&](const char* link) { return X_WL[robot.linkIndex(link)].translation(); };
  EXPECT_TRUE(at("base_link").isZero());
  EXPECT_TRUE(at("link2").isApprox(Vec3(0, 0, 0.295)));
  EXPECT_TRUE(at("link3").isApprox(Vec3(0, 0, 0.525)));
  EXPECT_TRUE(at("link4").isApprox(Vec3(-0.05, 0, 0.625)));
  EXPECT_TRUE(at("link5").isApprox(Vec3(-0.05, 0, 0.795)));
  EXPECT_TRUE(at("link6").isApprox(Vec3(-0.05, 0, 0.865)));
  EXPECT_TRUE(at("tool0").isApprox(Vec3(-0.05, 0, 0.865)));
  for (const Iso3& X : X_WL) EXPECT_TRUE(X.linear().isIdentity(1e-15));
}

TEST(Kinematics, Rv2fqFlangeAtHandComputedConfigurations) {
  struct Case {
    std::vector<double> q_deg;
    Vec3 p_W;
    const char* why;
  };
  const std::vector<Case> cases = {
      // J2 = 90: R_y(90) (-0.05, 0, 0.57) = (0.57, 0, 0.05), plus J2 (0, 0, 0.295).
      {{0, 90, 0, 0, 0, 0}, {0.57, 0, 0.345}, "arm horizontal, forward"},
      // J2 = -90: R_y(-90) maps (x,y,z) to (-z, y, x): (-0.57, 0, -0.05) + J2.
      {{0, -90, 0, 0, 0, 0}, {-0.57, 0, 0.245}, "arm horizontal, backward"},
      // J3 = 90: R_y(90) (-0.05, 0, 0.34) = (0.34, 0, 0.05), plus J3 (0, 0, 0.525).
      {{0, 0, 90, 0, 0, 0}, {0.34, 0, 0.575}, "forearm horizontal"},
      // J1 = 90 turns the previous case: R_z(90) (0.34, 0, 0.575) = (0, 0.34, 0.575).
      {{90, 0, 90, 0, 0, 0}, {0, 0.34, 0.575}, "turned left"},
      // J2 = 90, J3 = 90: upper arm forward to J3 = (0.23, 0, 0.295); R_y(180) (-0.05, 0, 0.34)
      // = (0.05, 0, -0.34).
      {{0, 90, 90, 0, 0, 0}, {0.28, 0, -0.045}, "forearm pointing down"},
      // J3 = 90, J5 = 90: J5 = J3 + R_y(90) (-0.05, 0, 0.27) = (0.27, 0, 0.575); the wrist is
      // rotated R_y(180), so the flange is 0.07 below J5.
      {{0, 0, 90, 0, 90, 0}, {0.27, 0, 0.505}, "wrist bent down"},
      // J3 = J4 = J5 = 90: wrist direction R_y(90) R_z(90) R_y(90) (0,0,1) = (0, 1, 0).
      {{0, 0, 90, 90, 90, 0}, {0.27, 0.07, 0.575}, "wrist bent sideways"},
      // J4 turns about the forearm line x = -0.05 itself, so alone it moves nothing on it.
      {{0, 0, 0, 180, 0, 0}, {-0.05, 0, 0.865}, "forearm turned over"},
      // J4 = 90 turns J5's axis from y to -x: R_z(90) R_y(90) (0,0,0.07) = (0, 0.07, 0).
      {{0, 0, 0, 90, 90, 0}, {-0.05, 0.07, 0.795}, "wrist bent sideways at the top"},
      // J6 spins about the flange axis: the flange origin stays put.
      {{0, 0, 0, 0, 0, 123}, {-0.05, 0, 0.865}, "J6 only"},
      // J5 = 90 at the zero pose: R_y(90) (0,0,0.07) = (0.07, 0, 0) from J5.
      {{0, 0, 0, 0, 90, 0}, {0.02, 0, 0.795}, "wrist bent forward"},
  };
  for (const Case& c : cases) {
    std::vector<double> q;
    for (double d : c.q_deg) q.push_back(deg(d));
    const Vec3 p = flange(q);
    EXPECT_LT((p - c.p_W).norm(), 1e-12) << c.why << ": got " << p.transpose();
  }
}

TEST(Kinematics, Rv2fqFlangeOrientation) {
  const RobotModel& robot = rv2fq();
  // J2 = 90 tilts the arm forward: the flange z axis (tool direction) points along world +x.
  std::vector<double> q = {0, deg(90), 0, 0, 0, 0};
  const Iso3 X_WF = forwardKinematics(robot, q)[robot.linkIndex("link6")];
  EXPECT_TRUE((X_WF.linear() * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  // J6 = 90 turns the flange x axis onto the world y axis at the zero pose.
  q = {0, 0, 0, 0, 0, deg(90)};
  const Iso3 X_WF6 = forwardKinematics(robot, q)[robot.linkIndex("link6")];
  EXPECT_TRUE((X_WF6.linear() * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
}

TEST(Kinematics, BasePoseMovesEverything) {
  test::Random rng(test::testSeed());
  const RobotModel& robot = rv2fq();
  for (int trial = 0; trial < 20; ++trial) {
    const Iso3 X_WB = rng.pose(1.0);
    const std::vector<double> q = randomConfiguration(robot, rng);
    const std::vector<Iso3> X_BL = forwardKinematics(robot, q);
    const std::vector<Iso3> X_WL = forwardKinematics(robot, q, X_WB);
    for (std::size_t i = 0; i < X_WL.size(); ++i) {
      EXPECT_TRUE(X_WL[i].matrix().isApprox((X_WB * X_BL[i]).matrix(), 1e-12));
    }
  }
}

TEST(Kinematics, ThreeJointArmHandComputed) {
  // upper at z = 0.1; the slider frame (x up) at z = 0.3 + s; fore aligned with the base at
  // z = 0.4 + s; tool 0.2 along fore's x, so with pitch t about y and yaw p about z:
  // tool = (0.2 cos t cos p, 0.2 cos t sin p, 0.4 + s - 0.2 sin t).
  const RobotModel robot = RobotModel::loadUrdf(kData / "three_joint_arm.urdf");
  const double p = 0.7, s = 0.15, t = -0.4;
  const std::vector<double> q = {p, s, t};
  const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
  const Vec3 tool = X_WL[robot.linkIndex("tool")].translation();
  const Vec3 expected(0.2 * std::cos(t) * std::cos(p), 0.2 * std::cos(t) * std::sin(p),
                      0.4 + s - 0.2 * std::sin(t));
  EXPECT_LT((tool - expected).norm(), 1e-12) << tool.transpose();
  EXPECT_TRUE(X_WL[robot.linkIndex("slider")].translation().isApprox(Vec3(0, 0, 0.3 + s)));
  // The marker branch is fixed to the base whatever q is.
  EXPECT_TRUE(X_WL[robot.linkIndex("marker")].translation().isApprox(Vec3(0.1, 0.1, 0)));
}

// Eq. 8 two ways: X_WL(q) X_WL(0)^-1, and the paper's product of joint motions about the
// zero-pose world axes. They must agree, and both must move zero-pose world points like FK does.
void checkModelMatrices(const RobotModel& robot, int trials, std::uint64_t seed) {
  test::Random rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    const Iso3 X_WB = trial % 2 == 0 ? Iso3::Identity() : rng.pose(0.5);
    const std::vector<double> q = randomConfiguration(robot, rng);
    const std::vector<double> zero(q.size(), 0.0);
    const std::vector<Iso3> M = modelMatrices(robot, q, X_WB);
    const std::vector<Iso3> M_product = modelMatricesProductForm(robot, q, X_WB);
    const std::vector<Iso3> X_WL = forwardKinematics(robot, q, X_WB);
    const std::vector<Iso3> X_WL0 = forwardKinematics(robot, zero, X_WB);
    ASSERT_EQ(M.size(), robot.links().size());
    ASSERT_EQ(M_product.size(), robot.links().size());
    for (std::size_t k = 0; k < M.size(); ++k) {
      ASSERT_LT((M[k].matrix() - M_product[k].matrix()).cwiseAbs().maxCoeff(), 1e-12)
          << robot.links()[k].name << " trial " << trial;
      // A point of the link, seen in the world at q = 0 (eq. 7's x_R(0)), lands where FK puts it.
      const Vec3 p_L = rng.vec3(-0.2, 0.2);
      const Vec3 p_W0 = X_WL0[k] * p_L;
      const Vec3 p_Wq = X_WL[k] * p_L;
      ASSERT_LT((M_product[k] * p_W0 - p_Wq).norm(), 1e-12) << robot.links()[k].name;
      ASSERT_LT((M[k] * p_W0 - p_Wq).norm(), 1e-12) << robot.links()[k].name;
    }
  }
}

TEST(Kinematics, ModelMatricesAgreeWithProductFormRv2fq) {
  checkModelMatrices(rv2fq(), 1000, test::testSeed());
}

TEST(Kinematics, ModelMatricesAgreeWithProductFormPrismaticAndFixed) {
  checkModelMatrices(RobotModel::loadUrdf(kData / "three_joint_arm.urdf"), 500, test::testSeed());
}

TEST(Kinematics, ModelMatricesAtZeroAreIdentity) {
  const std::vector<double> zero(6, 0.0);
  const Iso3 X_WB = Iso3(Eigen::Translation3d(1, 2, 3)) * Eigen::AngleAxisd(0.3, Vec3::UnitZ());
  for (const Iso3& M : modelMatricesProductForm(rv2fq(), zero, X_WB)) {
    EXPECT_TRUE(M.matrix().isIdentity(1e-12));
  }
  for (const Iso3& M : modelMatrices(rv2fq(), zero, X_WB)) EXPECT_TRUE(M.matrix().isIdentity(1e-12));
}

TEST(Kinematics, WrongSizeThrows) {
  const std::vector<double> q(5, 0.0);
  EXPECT_THROW(forwardKinematics(rv2fq(), q), Error);
  EXPECT_THROW(modelMatrices(rv2fq(), q), Error);
  EXPECT_THROW(modelMatricesProductForm(rv2fq(), q), Error);
}

// The self-collision set against the geometry: no pair of I touches at the zero pose, and the
// pairs the generator (scripts/gen_rv2fq_meshes.py) reports as possible do touch in these
// configurations (penetrations of 4 to 50 mm, measured with the generator's own box test).
TEST(Kinematics, Rv2fqSelfCollisionPairsAgainstGeometry) {
  const RobotModel& robot = rv2fq();
  const auto worldObb = [&](const std::vector<Iso3>& X_WL, const std::string& name) {
    const int i = robot.linkIndex(name);
    return robot.links()[i].obb_L->transformed(X_WL[i]);
  };
  const std::vector<Iso3> X_WL0 = forwardKinematics(robot, std::vector<double>(6, 0.0));
  for (const auto& [a, b] : robot.selfCollisionPairs()) {
    EXPECT_FALSE(obbsOverlapSat(worldObb(X_WL0, robot.links()[a].name),
                                worldObb(X_WL0, robot.links()[b].name)))
        << robot.links()[a].name << " " << robot.links()[b].name;
  }
  struct Witness {
    const char* a;
    const char* b;
    std::vector<double> q_deg;
  };
  const std::vector<Witness> witnesses = {
      {"link4", "link6", {0, 0, 0, 0, 120, 45}},  // wrist fully bent, flange corner in
      {"link4", "link6", {0, 0, 0, 0, -120, 45}},
      {"link2", "link4", {0, 0, 160, 45, 0, 0}},  // elbow fully folded
      {"link1", "link4", {0, 90, 160, 0, 0, 0}},  // folded arm reaching back to the turret
      {"link1", "link5", {0, 90, 160, 0, -90, 0}},
      {"link1", "link6", {0, 90, 160, 0, 90, 0}},
  };
  for (const Witness& w : witnesses) {
    std::vector<double> q;
    for (double d : w.q_deg) q.push_back(deg(d));
    const std::vector<Iso3> X_WL = forwardKinematics(robot, q);
    EXPECT_TRUE(obbsOverlapSat(worldObb(X_WL, w.a), worldObb(X_WL, w.b)))
        << w.a << " " << w.b;
  }
}

}  // namespace
}  // namespace manipcd
