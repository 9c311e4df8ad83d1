// The swept check (include/manipcd/collision/swept.h) with the GpuChecker's batches: the collision
// stage exposes the batch hook (SweptBatchCheck), the gpu stage plugs the device into it.
#pragma once

#include <span>
#include <vector>

#include "manipcd/collision/swept.h"
#include "manipcd/gpu/gpu_checker.h"

namespace manipcd {

/// checkMotions on the GPU (GpuChecker::checkBatch; it answers on the CPU when there is no
/// device, and for requests the device does not implement, such as certified mode). On the
/// device the obstacle margin gets kGpuSlack more.
std::vector<SweptResult> checkMotions(const gpu::GpuChecker& checker, std::span<const double> q_from,
                                      std::span<const double> q_to, const Request& request = {},
                                      const SweptOptions& options = {});

}  // namespace manipcd
