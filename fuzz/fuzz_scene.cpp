// Scene YAML loader (yaml-cpp, primitives, Qhull hulls, mesh obstacles, surface sampling). The
// scratch directory holds cube.obj so that mesh obstacles from the seeds resolve.
#include "fuzz/fuzz_common.h"
#include "manipcd/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  static const bool ready = [] {
    fuzz::copyInto(MANIPCD_FUZZ_DATA_DIR "/scenes/cube.obj", "cube.obj");
    return true;
  }();
  (void)ready;
  const auto yaml = fuzz::writeInput("scene.yaml", {reinterpret_cast<const char*>(data), size});
  fuzz::expectOnlyManipcdErrors([&] { (void)loadScene(yaml); });
  return 0;
}
