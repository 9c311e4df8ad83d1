// The GPU distance API in a build without CUDA: it exists, says why there is no device, and
// answers every call with the CPU DistanceQuery.
#include <iostream>

#include "distance_batch.h"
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
  detail::checkDistanceBatch(q_rowmajor, out, dof, S, margin);
  detail::cpuDistanceBatch(impl_->cpu, q_rowmajor, out, dof, S, margin);
}

}  // namespace manipcd::gpu
