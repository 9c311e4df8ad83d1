// SRDF loader: a fixed, valid URDF (tests/data/robots/three_joint_arm.urdf) with a fuzzed SRDF.
#include "fuzz/fuzz_common.h"
#include "manipcd/robot/robot_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  const auto srdf = fuzz::writeInput("robot.srdf", {reinterpret_cast<const char*>(data), size});
  fuzz::expectOnlyManipcdErrors([&] {
    (void)RobotModel::loadUrdf(MANIPCD_FUZZ_DATA_DIR "/robots/three_joint_arm.urdf", srdf);
  });
  return 0;
}
