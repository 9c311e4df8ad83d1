// What both builds of GpuDistance (CUDA and the stub) share: the batch's argument checks and the
// CPU answer a batch falls back to. Host code only, no CUDA types.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "manipcd/collision/distance.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_distance.h"

namespace manipcd::gpu::detail {

/// Throws Error unless q is B x dof joint values, out is B x boxes, and margin is finite >= 0.
inline void checkDistanceBatch(std::span<const double> q, std::span<const LinkSampleDistance> out,
                               std::size_t dof, std::size_t boxes, double margin) {
  if (out.size() % boxes != 0 || q.size() != out.size() / boxes * dof)
    fail("GpuDistance::computeBatch", std::to_string(q.size()) + " joint values and " +
                                          std::to_string(out.size()) + " outputs are not B x " +
                                          std::to_string(dof) + " and B x " + std::to_string(boxes));
  if (!(margin >= 0.0) || !std::isfinite(margin))
    fail("GpuDistance::computeBatch", "margin must be a finite value >= 0");
}

/// Each configuration's per-link nearest samples from the CPU query (obstacles only).
inline void cpuDistanceBatch(const DistanceQuery& cpu, std::span<const double> q,
                             std::span<LinkSampleDistance> out, std::size_t dof, std::size_t boxes,
                             double margin) {
  DistanceRequest req;
  req.margin = margin;
  req.self_collision = false;
  for (std::size_t i = 0; i < out.size() / boxes; ++i) {
    const DistanceResult r = cpu.compute(q.subspan(i * dof, dof), req);
    for (std::size_t s = 0; s < boxes; ++s) {
      const SampleDistance& d = r.per_link[s];
      out[i * boxes + s] = {static_cast<float>(d.distance), d.obstacle, static_cast<std::int32_t>(d.point)};
    }
  }
}

}  // namespace manipcd::gpu::detail
