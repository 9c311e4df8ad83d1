#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "manipcd/core/error.h"
#include "sim/trajectory.h"
#include "util/scenario.h"

namespace manipcd {
namespace {

namespace fs = std::filesystem;

class TrajectoryCsv : public ::testing::Test {
 protected:
  const RobotModel& robot() { return test::loadBuiltinScenario("scene1").robot; }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path dir = fs::temp_directory_path() / ("manipcd_traj_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }
  // Expects loading to fail with a message naming the file and containing `needle`.
  void expectError(const std::string& name, const std::string& text, const std::string& needle) {
    const fs::path p = write(name, text);
    try {
      sim::loadTrajectoryCsv(p, robot(), false);
      ADD_FAILURE() << name << ": no error";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
};

TEST_F(TrajectoryCsv, ReadsRadiansAnyColumnOrderAndTime) {
  const fs::path p = write("ok.csv",
                           "# a comment\n"
                           "time,j6,j5,j4,j3,j2,j1\n"
                           "0.0,0.6,0.5,0.4,0.3,0.2,0.1\n"
                           "\n"
                           "0.1,-0.6,-0.5,-0.4,0.3,-0.2,-0.1\n");
  const sim::Trajectory t = sim::loadTrajectoryCsv(p, robot(), false);
  ASSERT_EQ(t.q.size(), 2u);
  EXPECT_DOUBLE_EQ(t.q[0][0], 0.1);
  EXPECT_DOUBLE_EQ(t.q[0][5], 0.6);
  EXPECT_DOUBLE_EQ(t.q[1][1], -0.2);
  EXPECT_EQ(t.time, (std::vector<double>{0.0, 0.1}));
  EXPECT_EQ(t.line, (std::vector<int>{3, 5}));
}

TEST_F(TrajectoryCsv, ReadsDegreesFromHeaderOrUnitsLine) {
  const fs::path a = write("deg1.csv", "j1[deg],j2_deg,j3[deg],j4,j5,j6\n90,45,30,0.5,0,0\n");
  const sim::Trajectory ta = sim::loadTrajectoryCsv(a, robot(), false);
  EXPECT_NEAR(ta.q[0][0], std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(ta.q[0][1], std::numbers::pi / 4, 1e-15);
  EXPECT_NEAR(ta.q[0][3], 0.5, 1e-15);  // no suffix: radians
  const fs::path b = write("deg2.csv", "# units: deg\nj1,j2,j3,j4,j5,j6\n90,0,10,0,0,0\n");
  EXPECT_NEAR(sim::loadTrajectoryCsv(b, robot(), false).q[0][0], std::numbers::pi / 2, 1e-15);
}

TEST_F(TrajectoryCsv, RejectsMalformedFiles) {
  expectError("empty.csv", "", "empty");
  expectError("header_only.csv", "j1,j2,j3,j4,j5,j6\n", "no configurations");
  expectError("unknown.csv", "j1,j2,j3,j4,j5,jX\n0,0,0,0,0,0\n", "jX");
  expectError("missing.csv", "j1,j2,j3,j4,j5\n0,0,0,0,0\n", "j6");
  expectError("twice.csv", "j1,j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0,0\n", "twice");
  expectError("count.csv", "j1,j2,j3,j4,j5,j6\n0,0,0,0,0\n", ":2:");
  expectError("text.csv", "j1,j2,j3,j4,j5,j6\n0,0,abc,0,0,0\n", "abc");
  expectError("nan.csv", "j1,j2,j3,j4,j5,j6\n0,0,0.1,0,0,0\n0,nan,0.1,0,0,0\n", ":3:");
  expectError("inf.csv", "j1,j2,j3,j4,j5,j6\n0,0,inf,0,0,0\n", "j3");
  expectError("limit.csv", "j1,j2,j3,j4,j5,j6\n0,0,0.1,0,0,0\n0,0,-0.5,0,0,0\n", "j3");
  expectError("time.csv", "time,j1,j2,j3,j4,j5,j6\n1,0,0,0.1,0,0,0\n0.5,0,0,0.1,0,0,0\n", "time");
  EXPECT_THROW(sim::loadTrajectoryCsv("/nonexistent/traj.csv", robot(), false), Error);
}

TEST_F(TrajectoryCsv, ClampsWhenAsked) {
  const fs::path p = write("clamp.csv", "j1,j2,j3,j4,j5,j6\n0,0,-0.5,0,0,9\n");
  const sim::Trajectory t = sim::loadTrajectoryCsv(p, robot(), true);
  const Joint& j3 = robot().joints()[robot().dofJoints()[2]];
  EXPECT_DOUBLE_EQ(t.q[0][2], j3.lower);
  const Joint& j6 = robot().joints()[robot().dofJoints()[5]];
  EXPECT_DOUBLE_EQ(t.q[0][5], j6.upper);
}

}  // namespace
}  // namespace manipcd
