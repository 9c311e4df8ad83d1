// Trajectory / configuration CSV loader against the built-in RV-2F-Q (loaded once), with and
// without --clamp.
#include "fuzz/fuzz_common.h"
#include "manipcd/robot/robot_model.h"
#include "sim/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  static const RobotModel robot =
      RobotModel::loadUrdf(MANIPCD_FUZZ_ASSETS_DIR "/robots/rv2fq/rv2fq.urdf",
                           MANIPCD_FUZZ_ASSETS_DIR "/robots/rv2fq/rv2fq.srdf");
  const auto csv = fuzz::writeInput("traj.csv", {reinterpret_cast<const char*>(data), size});
  for (const bool clamp : {false, true}) {
    fuzz::expectOnlyManipcdErrors([&] { (void)sim::loadTrajectoryCsv(csv, robot, clamp); });
  }
  return 0;
}
