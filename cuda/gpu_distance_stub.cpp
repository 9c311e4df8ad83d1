// The GPU distance API in a build without CUDA: it exists, says why there is no device, and
// answers every call with the CPU DistanceQuery.
#include <cmath>
#include <iostream>

#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/gpu/gpu_distance.h"

namespace manipcd::gpu {

struct GpuDistance::Impl {
  DistanceQuery cpu;
  int num_dof;
  int num_boxes;
  std::string status;
  Impl(const RobotModel& r, const Scene& s)
      : cpu(r, s), num_dof(r.numDof()), num_boxes(static_cast<int>(r.collisionLinks().size())) {}
};

GpuDistance::GpuDistance(const RobotModel& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>(robot, scene)) {
  gpuAvailable(&impl_->status);
  std::cerr << "manipcd: GPU distance unavailable (" << impl_->status
            << "); using the CPU distance query\n";
}
GpuDistance::~GpuDistance() = default;
GpuDistance::GpuDistance(GpuDistance&&) noexcept = default;
GpuDistance& GpuDistance::operator=(GpuDistance&&) noexcept = default;

bool GpuDistance::usesGpu() const { return false; }
const std::string& GpuDistance::status() const { return impl_->status; }
int GpuDistance::numBoxes() const { return impl_->num_boxes; }
const DistanceQuery& GpuDistance::cpu() const { return impl_->cpu; }

void GpuDistance::computeBatch(std::span<const double> q_rowmajor, std::span<LinkSampleDistance> out,
                               double margin) const {
  const std::size_t dof = static_cast<std::size_t>(impl_->num_dof);
  const std::size_t S = static_cast<std::size_t>(impl_->num_boxes);
  if (out.size() % S != 0 || q_rowmajor.size() != out.size() / S * dof)
    fail("GpuDistance::computeBatch", std::to_string(q_rowmajor.size()) + " joint values and " +
                                          std::to_string(out.size()) + " outputs are not B x " +
                                          std::to_string(dof) + " and B x " + std::to_string(S));
  if (!(margin >= 0.0) || !std::isfinite(margin))
    fail("GpuDistance::computeBatch", "margin must be a finite value >= 0");
  DistanceRequest req;
  req.margin = margin;
  req.self_collision = false;
  for (std::size_t i = 0; i < out.size() / S; ++i) {
    const DistanceResult r = impl_->cpu.compute(q_rowmajor.subspan(i * dof, dof), req);
    for (std::size_t s = 0; s < S; ++s) {
      const SampleDistance& d = r.per_link[s];
      out[i * S + s] = {static_cast<float>(d.distance), d.obstacle, static_cast<std::int32_t>(d.point)};
    }
  }
}

}  // namespace manipcd::gpu
