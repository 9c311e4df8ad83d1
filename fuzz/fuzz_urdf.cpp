// URDF loader (urdfdom + TinyXML, OBB fitting, mesh references). The scratch directory holds
// meshes/wedge.stl so that inputs derived from the seeds can reach the mesh path.
#include "fuzz/fuzz_common.h"
#include "manipcd/robot/robot_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  static const bool ready = [] {
    fuzz::copyInto(MANIPCD_FUZZ_DATA_DIR "/robots/meshes/wedge.stl", "meshes/wedge.stl");
    return true;
  }();
  (void)ready;
  const auto urdf = fuzz::writeInput("robot.urdf", {reinterpret_cast<const char*>(data), size});
  fuzz::expectOnlyManipcdErrors([&] { (void)RobotModel::loadUrdf(urdf); });
  return 0;
}
