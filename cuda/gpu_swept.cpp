// checkMotions through the GpuChecker: the collision stage's batch hook, filled by the device.
// Uses only GpuChecker's public API, so the CUDA build and the stub build share it.
#include "manipcd/gpu/gpu_swept.h"

namespace manipcd {

std::vector<SweptResult> checkMotions(const gpu::GpuChecker& checker, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request,
                                      const SweptOptions& options) {
  // The device answers only plain kPoints verdicts; certified and other methods go to the CPU
  // in double precision, which needs no slack.
  const bool on_device = checker.usesGpu() && request.method == Method::kPoints &&
                         !request.certified;
  return checkMotions(
      checker.cpu(),
      [&](std::span<const double> q, std::span<std::uint8_t> v, const Request& req) {
        checker.checkBatch(q, v, req);
      },
      on_device ? kGpuSlack : 0.0, q_from, q_to, request, options);
}

}  // namespace manipcd
