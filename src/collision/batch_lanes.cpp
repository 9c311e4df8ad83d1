#include "collision/batch_lanes.h"

#include <cstdlib>
#include <cstring>

namespace manipcd::lanes {

KernelInfo kernelFor(int width) {
  switch (width) {
    case 2: return {2, "SSE2, 2 lanes", &runLanes2};
#if defined(MANIPCD_LANES_X86)
    case 4:
      if (__builtin_cpu_supports("avx2")) return {4, "AVX2, 4 lanes", &runLanes4};
      break;
    case 8:
      if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw"))
        return {8, "AVX-512, 8 lanes", &runLanes8};
      break;
#endif
    default: break;
  }
  return {};
}

KernelInfo bestKernel() {
  static const KernelInfo best = [] {
    if (const char* env = std::getenv("MANIPCD_BATCH_LANES"); env && *env) {
      const int w = std::atoi(env);
      return w == 1 ? KernelInfo{} : kernelFor(w);
    }
    for (int w : {8, 4, 2})
      if (const KernelInfo k = kernelFor(w); k.run) return k;
    return KernelInfo{};
  }();
  return best;
}

}  // namespace manipcd::lanes
