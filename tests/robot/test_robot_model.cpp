// RobotModel loading (URDF, SRDF, meshes, OBBs, set I), configuration checks and loadMeshFile.
#include "manipcd/robot/robot_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <set>
#include <string>

#include <unistd.h>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

const fs::path kRv2fqDir = fs::path(MANIPCD_TEST_ASSETS_DIR) / "robots" / "rv2fq";
const fs::path kRv2fqUrdf = kRv2fqDir / "rv2fq.urdf";
const fs::path kRv2fqSrdf = kRv2fqDir / "rv2fq.srdf";
const fs::path kData = fs::path(MANIPCD_TEST_DATA_DIR) / "robots";

double deg(double d) { return d * std::numbers::pi / 180.0; }

// Appending (rather than "j" + std::to_string(i)) sidesteps GCC 12's false -Wrestrict warning.
std::string numbered(const char* prefix, int i) {
  std::string name = prefix;
  name += std::to_string(i);
  return name;
}

/// Runs `f`, expects an Error and returns its message (empty if none was thrown).
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected manipcd::Error";
  return {};
}

std::set<std::pair<std::string, std::string>> pairNames(const RobotModel& robot) {
  std::set<std::pair<std::string, std::string>> names;
  for (const auto& [a, b] : robot.selfCollisionPairs()) {
    EXPECT_LT(a, b);
    names.emplace(robot.links()[a].name, robot.links()[b].name);
  }
  return names;
}

TEST(RobotModel, LoadsRv2fqStructure) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf, kRv2fqSrdf);
  EXPECT_EQ(robot.name(), "rv2fq");
  ASSERT_EQ(robot.links().size(), 8u);  // base_link, link1..link6, tool0
  ASSERT_EQ(robot.joints().size(), 7u);  // j1..j6 and the fixed flange_to_tool0
  ASSERT_EQ(robot.numDof(), 6);
  EXPECT_EQ(robot.links().front().name, "base_link");
  EXPECT_EQ(robot.links().front().parent_joint, -1);
  for (int i = 0; i < 6; ++i) {
    const Joint& joint = robot.joints()[robot.dofJoints()[i]];
    EXPECT_EQ(joint.name, numbered("j", i + 1));
    EXPECT_EQ(joint.type, JointType::kRevolute);
    EXPECT_EQ(joint.dof, i);
  }
  // Parents before children, and the index links agree both ways.
  for (std::size_t j = 0; j < robot.joints().size(); ++j) {
    const Joint& joint = robot.joints()[j];
    EXPECT_LT(joint.parent_link, joint.child_link);
    EXPECT_EQ(robot.links()[joint.child_link].parent_joint, static_cast<int>(j));
  }
  const Joint& tool = robot.joints()[robot.jointIndex("flange_to_tool0")];
  EXPECT_EQ(tool.type, JointType::kFixed);
  EXPECT_EQ(tool.dof, -1);
  EXPECT_EQ(robot.links()[tool.child_link].name, "tool0");
  EXPECT_EQ(robot.linkIndex("no_such_link"), -1);
  EXPECT_EQ(robot.jointIndex("no_such_joint"), -1);

  // The elbow offset lives in j4's origin; the other origins are on the z axis.
  const Joint& j4 = robot.joints()[robot.jointIndex("j4")];
  EXPECT_TRUE(j4.X_PJ.translation().isApprox(Vec3(-0.05, 0.0, 0.10)));
  EXPECT_TRUE(j4.axis_J.isApprox(Vec3::UnitZ()));
  EXPECT_TRUE(robot.joints()[robot.jointIndex("j2")].axis_J.isApprox(Vec3::UnitY()));
}

TEST(RobotModel, Rv2fqLimitsInRadians) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf);
  const double limits_deg[6][2] = {{-240, 240}, {-120, 120}, {0, 160},
                                   {-200, 200}, {-120, 120}, {-360, 360}};
  for (int i = 0; i < 6; ++i) {
    const Joint& joint = robot.joints()[robot.dofJoints()[i]];
    EXPECT_NEAR(joint.lower, deg(limits_deg[i][0]), 1e-12) << joint.name;
    EXPECT_NEAR(joint.upper, deg(limits_deg[i][1]), 1e-12) << joint.name;
  }
}

TEST(RobotModel, Rv2fqHasSixBoxesThatEncloseTheMeshes) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf, kRv2fqSrdf);
  ASSERT_EQ(robot.collisionLinks().size(), 6u);
  for (int k = 0; k < 6; ++k) {
    const Link& link = robot.links()[robot.collisionLinks()[k]];
    EXPECT_EQ(link.name, numbered("link", k + 1));
    ASSERT_TRUE(link.obb_L.has_value());
    EXPECT_EQ(link.obb_fit_volume_ratio, 0.0) << "boxes come from <collision><box>";
    EXPECT_TRUE(link.obb_L->X_FB.linear().isIdentity(0.0));
    // Every mesh vertex is inside, and the box touches the mesh on each face (within 1 mm: the
    // generator rounds outward to the millimetre).
    ASSERT_EQ(link.visuals.size(), 1u);
    const PolygonMesh mesh = loadMeshFile(link.visuals[0].file, link.visuals[0].scale);
    Vec3 lo_B = Vec3::Constant(1e9), hi_B = Vec3::Constant(-1e9);
    for (const Vec3& p_M : mesh.vertices) {
      const Vec3 p_L = link.visuals[0].X_LM * p_M;
      EXPECT_TRUE(link.obb_L->contains(p_L, 1e-7)) << link.name << " " << p_L.transpose();
      const Vec3 p_B = link.obb_L->X_FB.inverse() * p_L;
      lo_B = lo_B.cwiseMin(p_B);
      hi_B = hi_B.cwiseMax(p_B);
    }
    EXPECT_LT((hi_B - link.obb_L->half_extents).cwiseAbs().maxCoeff(), 1e-3) << link.name;
    EXPECT_LT((lo_B + link.obb_L->half_extents).cwiseAbs().maxCoeff(), 1e-3) << link.name;
  }
  // base_link and tool0 have no collision geometry (the paper's six polyhedra are the moving
  // links); the base still has its visual mesh.
  EXPECT_FALSE(robot.links()[robot.linkIndex("base_link")].obb_L.has_value());
  EXPECT_EQ(robot.links()[robot.linkIndex("base_link")].visuals.size(), 1u);
  EXPECT_FALSE(robot.links()[robot.linkIndex("tool0")].obb_L.has_value());

  const Obb& link3 = *robot.links()[robot.linkIndex("link3")].obb_L;
  EXPECT_TRUE(link3.X_FB.translation().isApprox(Vec3(-0.0225, 0.0, 0.025)));
  EXPECT_TRUE(link3.half_extents.isApprox(Vec3(0.0725, 0.05, 0.075)));
}

TEST(RobotModel, Rv2fqMeshPathsAreResolvedAbsolute) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf);
  for (const Link& link : robot.links()) {
    for (const LinkMesh& mesh : link.visuals) {
      EXPECT_TRUE(mesh.file.is_absolute()) << mesh.file;
      EXPECT_TRUE(fs::is_regular_file(mesh.file)) << mesh.file;
      EXPECT_EQ(mesh.file.filename(), link.name + ".stl");
    }
  }
  EXPECT_TRUE(robot.urdfPath().is_absolute());
}

TEST(RobotModel, Rv2fqSelfCollisionSetFromSrdf) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf, kRv2fqSrdf);
  // The SRDF disables the five adjacent pairs and the pairs the generator proved can never touch
  // within the limits: (link1, link3), (link3, link5), (link3, link6).
  const std::set<std::pair<std::string, std::string>> expected = {
      {"link1", "link4"}, {"link1", "link5"}, {"link1", "link6"}, {"link2", "link4"},
      {"link2", "link5"}, {"link2", "link6"}, {"link4", "link6"}};
  EXPECT_EQ(pairNames(robot), expected);
}

TEST(RobotModel, Rv2fqSelfCollisionSetWithoutSrdfIsAllNonAdjacentPairs) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf);
  EXPECT_EQ(robot.selfCollisionPairs().size(), 10u);  // C(6,2) = 15 minus 5 adjacent
  for (const auto& [a, b] : pairNames(robot)) {
    const int ka = a.back() - '0', kb = b.back() - '0';
    EXPECT_GE(kb - ka, 2) << a << " " << b;
  }
}

TEST(RobotModel, ThreeJointArmTypesOrderAndLimits) {
  const RobotModel robot = RobotModel::loadUrdf(kData / "three_joint_arm.urdf");
  ASSERT_EQ(robot.numDof(), 3);
  const char* link_order[] = {"base", "marker", "upper", "slider", "fore", "tool"};
  ASSERT_EQ(robot.links().size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(robot.links()[i].name, link_order[i]);

  const Joint& yaw = robot.joints()[robot.dofJoints()[0]];
  EXPECT_EQ(yaw.name, "yaw");
  EXPECT_EQ(yaw.type, JointType::kRevolute);  // continuous: revolute without limits
  EXPECT_EQ(yaw.lower, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(yaw.upper, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(yaw.axis_J.isApprox(Vec3::UnitZ())) << "axis 0 0 2 is normalised";

  const Joint& slide = robot.joints()[robot.dofJoints()[1]];
  EXPECT_EQ(slide.name, "slide");
  EXPECT_EQ(slide.type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(slide.lower, -0.1);
  EXPECT_DOUBLE_EQ(slide.upper, 0.2);
  // rpy = (0, -pi/2, 0): the joint's x axis points along upper's z.
  EXPECT_TRUE((slide.X_PJ.linear() * Vec3::UnitX()).isApprox(Vec3::UnitZ(), 1e-12));

  const Joint& pitch = robot.joints()[robot.dofJoints()[2]];
  EXPECT_EQ(pitch.name, "pitch");
  EXPECT_DOUBLE_EQ(pitch.lower, -1.0);
  EXPECT_DOUBLE_EQ(pitch.upper, 1.0);

  // Cylinder and sphere collisions become their bounding boxes.
  const Obb& slider = *robot.links()[robot.linkIndex("slider")].obb_L;
  EXPECT_TRUE(slider.half_extents.isApprox(Vec3(0.03, 0.03, 0.05)));
  const Obb& tool = *robot.links()[robot.linkIndex("tool")].obb_L;
  EXPECT_TRUE(tool.half_extents.isApprox(Vec3::Constant(0.02)));
  EXPECT_FALSE(robot.links()[robot.linkIndex("marker")].obb_L.has_value());
  EXPECT_EQ(robot.collisionLinks().size(), 5u);
}

TEST(RobotModel, ThreeJointArmSelfCollisionSets) {
  // Without SRDF: pairs across two or more movable joints; the fixed tool joint welds tool to fore,
  // so slider-tool (one movable joint apart) is adjacent and fore-tool (none) too.
  const RobotModel plain = RobotModel::loadUrdf(kData / "three_joint_arm.urdf");
  const std::set<std::pair<std::string, std::string>> expected_plain = {
      {"base", "slider"}, {"base", "fore"}, {"base", "tool"}, {"upper", "fore"}, {"upper", "tool"}};
  EXPECT_EQ(pairNames(plain), expected_plain);

  // With SRDF: all pairs of collision links minus the disabled ones (order-insensitive; a pair
  // naming the geometry-free marker is accepted and has no effect).
  const RobotModel with_srdf =
      RobotModel::loadUrdf(kData / "three_joint_arm.urdf", kData / "three_joint_arm.srdf");
  const std::set<std::pair<std::string, std::string>> expected_srdf = {
      {"base", "fore"}, {"base", "tool"}, {"upper", "fore"}, {"upper", "tool"}};
  EXPECT_EQ(pairNames(with_srdf), expected_srdf);
}

TEST(RobotModel, MeshCollisionGetsAFittedObbAroundAllVertices) {
  const RobotModel robot = RobotModel::loadUrdf(kData / "mesh_collision.urdf");
  const Link& link = robot.links()[robot.linkIndex("wedge_link")];
  ASSERT_TRUE(link.obb_L.has_value());
  EXPECT_GE(link.obb_fit_volume_ratio, 1.0 - 1e-9);
  EXPECT_LT(link.obb_fit_volume_ratio, 3.0);

  // The collision element: wedge.stl scaled (2, 1, 1.5) at xyz (0.01 0.02 0.03) rpy (0.3 -0.2 0.7).
  Iso3 X_LC = Iso3::Identity();
  X_LC.translation() = Vec3(0.01, 0.02, 0.03);
  X_LC.linear() = (Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                   Eigen::AngleAxisd(0.3, Vec3::UnitX()))
                      .toRotationMatrix();
  const PolygonMesh mesh = loadMeshFile(kData / "meshes" / "wedge.stl", Vec3(2.0, 1.0, 1.5));
  ASSERT_EQ(mesh.vertices.size(), 6u);
  for (const Vec3& p_C : mesh.vertices) {
    EXPECT_TRUE(link.obb_L->contains(X_LC * p_C, 1e-12)) << (X_LC * p_C).transpose();
  }
  // The wedge is half its bounding box, so even the best box has about twice its volume.
  const double wedge_volume = 0.5 * 0.2 * 0.05 * 0.045;
  EXPECT_NEAR(link.obb_L->volume() / wedge_volume, link.obb_fit_volume_ratio, 1e-6);
}

TEST(RobotModel, SeveralCollisionBoxesAreEnclosedByOneObb) {
  const RobotModel robot = RobotModel::loadUrdf(kData / "mesh_collision.urdf");
  const Link& link = robot.links()[robot.linkIndex("two_boxes")];
  ASSERT_TRUE(link.obb_L.has_value());
  Obb a, b;
  a.X_FB.translation() = Vec3(0, 0, 0.05);
  a.half_extents = Vec3(0.02, 0.02, 0.05);
  b.X_FB.translation() = Vec3(0.05, 0, 0.1);
  b.X_FB.linear() = Eigen::AngleAxisd(0.4, Vec3::UnitY()).toRotationMatrix();
  b.half_extents = Vec3(0.05, 0.015, 0.015);
  for (const Obb& box : {a, b}) {
    for (const Vec3& c : box.corners()) EXPECT_TRUE(link.obb_L->contains(c, 1e-12));
  }
  EXPECT_GE(link.obb_fit_volume_ratio, 1.0 - 1e-9);

  // In a URDF that has <collision> elements, a link with only a visual mesh has no OBB.
  EXPECT_FALSE(robot.links()[robot.linkIndex("visual_only_link")].obb_L.has_value());
  EXPECT_EQ(robot.collisionLinks().size(), 3u);
}

TEST(RobotModel, VisualOnlyUrdfFitsObbsToVisualMeshes) {
  const RobotModel robot = RobotModel::loadUrdf(kData / "visual_only.urdf");
  ASSERT_EQ(robot.collisionLinks().size(), 2u);
  for (const Link& link : robot.links()) {
    ASSERT_TRUE(link.obb_L.has_value()) << link.name;
    ASSERT_EQ(link.visuals.size(), 1u);
    const PolygonMesh mesh = loadMeshFile(link.visuals[0].file, link.visuals[0].scale);
    for (const Vec3& p_M : mesh.vertices) {
      EXPECT_TRUE(link.obb_L->contains(link.visuals[0].X_LM * p_M, 1e-12)) << link.name;
    }
    EXPECT_GE(link.obb_fit_volume_ratio, 1.0 - 1e-9);
  }
  EXPECT_EQ(robot.links()[1].visuals[0].scale, Vec3(1, 1, 3));
  EXPECT_EQ(robot.selfCollisionPairs().size(), 0u) << "two links, adjacent";
}

TEST(RobotModel, PackageUrisResolve) {
  const fs::path urdf = kData / "mini_pkg" / "urdf" / "mini.urdf";
  const fs::path expected = fs::weakly_canonical(kData / "mini_pkg" / "meshes" / "wedge.stl");
  // By walking up from the URDF to a directory named mini_pkg.
  const RobotModel walked = RobotModel::loadUrdf(urdf);
  ASSERT_EQ(walked.links()[0].visuals.size(), 1u);
  EXPECT_EQ(walked.links()[0].visuals[0].file, expected);
  // Against a package root that holds the package, and against the package directory itself.
  for (const fs::path& root : {kData, kData / "mini_pkg"}) {
    const RobotModel robot = RobotModel::loadUrdf(urdf, std::nullopt, root);
    EXPECT_EQ(robot.links()[0].visuals[0].file, expected) << root;
  }
  // A package root where the mesh is not found names the URDF and the URI.
  const std::string message =
      errorOf([&] { RobotModel::loadUrdf(urdf, std::nullopt, kData / "meshes"); });
  EXPECT_NE(message.find("mini.urdf"), std::string::npos) << message;
  EXPECT_NE(message.find("package://mini_pkg/meshes/wedge.stl"), std::string::npos) << message;

  const std::string unknown = errorOf([&] { RobotModel::loadUrdf(kData / "unknown_package.urdf"); });
  EXPECT_NE(unknown.find("unknown_package.urdf"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("no_such_pkg_xyz"), std::string::npos) << unknown;
}

TEST(RobotModel, BadInputsThrowErrorsNamingTheFile) {
  const auto expectMessage = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  };
  expectMessage(errorOf([&] { RobotModel::loadUrdf(kData / "nope.urdf"); }), "nope.urdf: ");
  // The unclosed <link> of line 5 is reported where TinyXML notices it.
  const std::string malformed = errorOf([&] { RobotModel::loadUrdf(kData / "malformed.urdf"); });
  expectMessage(malformed, "malformed.urdf:");
  expectMessage(malformed, "malformed XML");
  expectMessage(errorOf([&] { RobotModel::loadUrdf(kData / "no_limits.urdf"); }),
                "no_limits.urdf: invalid URDF");
  const std::string floating = errorOf([&] { RobotModel::loadUrdf(kData / "floating_joint.urdf"); });
  expectMessage(floating, "floating_joint.urdf: joint 'free'");
  expectMessage(floating, "not supported");
  const std::string mesh = errorOf([&] { RobotModel::loadUrdf(kData / "missing_mesh.urdf"); });
  expectMessage(mesh, "missing_mesh.urdf: link 'base'");
  expectMessage(mesh, "does_not_exist.stl");

  const fs::path arm = kData / "three_joint_arm.urdf";
  const std::string link = errorOf([&] { RobotModel::loadUrdf(arm, kData / "unknown_link.srdf"); });
  expectMessage(link, "unknown_link.srdf:4: ");  // the row of the offending element
  expectMessage(link, "'elbow_ghost'");
  expectMessage(errorOf([&] { RobotModel::loadUrdf(arm, kData / "malformed.srdf"); }),
                "malformed.srdf:");
  expectMessage(errorOf([&] { RobotModel::loadUrdf(arm, kData / "missing.srdf"); }),
                "missing.srdf: ");
}

TEST(RobotModel, SetSelfCollisionPairsValidatesAndNormalises) {
  RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf, kRv2fqSrdf);
  const int l1 = robot.linkIndex("link1"), l3 = robot.linkIndex("link3"),
            l5 = robot.linkIndex("link5");
  robot.setSelfCollisionPairs({{l5, l1}, {l1, l3}, {l1, l5}});
  const std::vector<std::pair<int, int>> expected = {{l1, l3}, {l1, l5}};
  EXPECT_EQ(robot.selfCollisionPairs(), expected);

  EXPECT_NE(errorOf([&] { robot.setSelfCollisionPairs({{l1, l1}}); }).find("itself"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { robot.setSelfCollisionPairs({{robot.linkIndex("base_link"), l3}}); })
                .find("'base_link' has no collision geometry"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { robot.setSelfCollisionPairs({{l1, 99}}); }).find("no such link"),
            std::string::npos);
  EXPECT_EQ(robot.selfCollisionPairs(), expected) << "a rejected set leaves I unchanged";
  robot.setSelfCollisionPairs({});
  EXPECT_TRUE(robot.selfCollisionPairs().empty());
}

TEST(RobotModel, CheckConfigurationNamesSourceRowAndJoint) {
  const RobotModel robot = RobotModel::loadUrdf(kRv2fqUrdf);
  std::vector<double> q = {0.1, -0.2, 0.3, 0.4, -0.5, 0.6};
  std::vector<double> copy = q;
  robot.checkConfiguration(copy, "traj.csv", 14, false);
  EXPECT_EQ(copy, q);

  std::vector<double> out = {0.0, 0.0, 3.2, 0.0, 0.0, 0.0};
  EXPECT_EQ(errorOf([&] { robot.checkConfiguration(out, "traj.csv", 14, false); }),
            "traj.csv:14: joint j3 = 3.2 rad is outside [0, 2.79253]");
  std::vector<double> nan = {0.0, std::nan(""), 0.0, 0.0, 0.0, 0.0};
  const std::string nan_message =
      errorOf([&] { robot.checkConfiguration(nan, "traj.csv", 3, true); });
  EXPECT_EQ(nan_message.rfind("traj.csv:3: joint j2 = ", 0), 0u) << nan_message;
  EXPECT_NE(nan_message.find("not finite"), std::string::npos) << nan_message;
  std::vector<double> inf = {0.0, 0.0, 0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()};
  EXPECT_NE(errorOf([&] { robot.checkConfiguration(inf, "q", 0, true); }).find("joint j6 = inf"),
            std::string::npos);
  std::vector<double> short_q = {0.0, 0.0};
  EXPECT_EQ(errorOf([&] { robot.checkConfiguration(short_q, "cli", 0, false); }),
            "cli: configuration has 2 values but robot 'rv2fq' has 6 joints");

  // Clamping moves out-of-limit values onto the nearest limit and leaves the rest alone.
  std::vector<double> clamped = {deg(250), 0.0, -0.5, 0.4, deg(-130), 0.0};
  robot.checkConfiguration(clamped, "traj.csv", 2, true);
  EXPECT_DOUBLE_EQ(clamped[0], deg(240));
  EXPECT_DOUBLE_EQ(clamped[2], 0.0);
  EXPECT_DOUBLE_EQ(clamped[3], 0.4);
  EXPECT_DOUBLE_EQ(clamped[4], deg(-120));
  // Rounding noise on a limit (as from a CSV) is snapped, not reported.
  std::vector<double> noisy = {0.0, 0.0, deg(160) + 1e-12, 0.0, 0.0, 0.0};
  robot.checkConfiguration(noisy, "traj.csv", 5, false);
  EXPECT_EQ(noisy[2], deg(160));
}

TEST(RobotModel, CheckConfigurationPrismaticUnitsAndContinuous) {
  const RobotModel robot = RobotModel::loadUrdf(kData / "three_joint_arm.urdf");
  std::vector<double> q = {100.0, 0.5, 0.0};  // yaw is continuous: any finite angle is fine
  EXPECT_EQ(errorOf([&] { robot.checkConfiguration(q, "arm.csv", 1, false); }),
            "arm.csv:1: joint slide = 0.5 m is outside [-0.1, 0.2]");
}

TEST(MeshLoader, JoinsVerticesOfBinaryStl) {
  // link6 is one 32-sided cylinder: 2 x 32 rim vertices plus two cap centres, 4 x 32 triangles.
  const PolygonMesh mesh = loadMeshFile(kRv2fqDir / "meshes" / "link6.stl");
  EXPECT_EQ(mesh.vertices.size(), 66u);
  EXPECT_EQ(mesh.faces.size(), 128u);
  // Closed surface: every edge is used twice, once in each direction.
  std::set<std::pair<int, int>> edges;
  for (const auto& f : mesh.faces) {
    ASSERT_EQ(f.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(edges.emplace(f[i], f[(i + 1) % 3]).second);
  }
  for (const auto& [a, b] : edges) EXPECT_TRUE(edges.count({b, a})) << a << " " << b;
}

TEST(MeshLoader, ScalesAsciiStlAndKeepsOrientation) {
  const PolygonMesh mesh = loadMeshFile(kData / "meshes" / "wedge.stl", Vec3(2.0, -1.0, 1.0));
  ASSERT_EQ(mesh.vertices.size(), 6u);
  ASSERT_EQ(mesh.faces.size(), 8u);
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9), centre = Vec3::Zero();
  for (const Vec3& p : mesh.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    centre += p / 6.0;
  }
  EXPECT_TRUE(lo.isApprox(Vec3(0.0, -0.05, 0.0), 1e-6));
  EXPECT_TRUE(hi.isApprox(Vec3(0.2, 0.0, 0.03), 1e-6));
  // A mirroring scale keeps the normals pointing out (the wedge is convex).
  for (const auto& f : mesh.faces) {
    const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
    EXPECT_GT((b - a).cross(c - a).dot(a - centre), 0.0);
  }
}

// TinyXML recurses once per nesting level (a deep file overflowed the stack): more than 256 levels
// are refused before it parses. What cannot nest (comments, CDATA, quoted '>', empty elements)
// does not count.
TEST(RobotModel, XmlNestingDepthIsBounded) {
  const fs::path dir = fs::temp_directory_path() / ("manipcd_depth_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto nested = [](int levels, const std::string& inner) {
    std::string s = "<robot name=\"r\">";
    for (int i = 1; i < levels; ++i) s += "<a>";
    s += inner;
    for (int i = 1; i < levels; ++i) s += "</a>";
    return s + "</robot>\n";
  };
  const auto errorFor = [&](const std::string& text) {
    std::ofstream(dir / "r.urdf") << text;
    return errorOf([&] { RobotModel::loadUrdf(dir / "r.urdf"); });
  };
  const std::string deep = "nested deeper than 256 levels";
  EXPECT_EQ(errorFor(nested(256, "")).find(deep), std::string::npos);
  EXPECT_EQ(errorFor(nested(257, "")), (dir / "r.urdf").string() + ":1: malformed XML: elements "
                                                                    "nested deeper than 256 levels");
  EXPECT_EQ(errorFor(nested(256, "<b/><c x=\"/>\"/><!-- <a><a> --><![CDATA[<a>]]><?p <a>?>")).find(deep),
            std::string::npos);
  EXPECT_NE(errorFor(nested(256, "<c x='>'>")).find(deep), std::string::npos);
  // A real robot description with a deep comment still loads.
  std::ifstream in(kData / "three_joint_arm.urdf");
  std::string arm((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string comment = "<!--";
  for (int i = 0; i < 1000; ++i) comment += "<a>";
  arm.insert(arm.find("<robot"), comment + "-->\n");
  std::ofstream(dir / "arm.urdf") << arm;
  EXPECT_EQ(RobotModel::loadUrdf(dir / "arm.urdf").links().size(),
            RobotModel::loadUrdf(kData / "three_joint_arm.urdf").links().size());
  fs::remove_all(dir);
}

TEST(MeshLoader, ErrorsNameTheFile) {
  const fs::path missing = kData / "meshes" / "missing.stl";
  EXPECT_EQ(errorOf([&] { loadMeshFile(missing); }), missing.string() + ": mesh file not found");

  const fs::path dir = fs::temp_directory_path() / ("manipcd_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path empty = dir / "empty.stl";
  std::ofstream(empty).close();
  EXPECT_EQ(errorOf([&] { loadMeshFile(empty); }).rfind(empty.string() + ": ", 0), 0u);
  const fs::path garbage = dir / "garbage.obj";
  std::ofstream(garbage) << "this is not a mesh\n";
  EXPECT_EQ(errorOf([&] { loadMeshFile(garbage); }).rfind(garbage.string() + ": ", 0), 0u);
  EXPECT_NE(errorOf([&] { loadMeshFile(kData / "meshes" / "wedge.stl", Vec3(1, 0, 1)); })
                .find("scale"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace manipcd
