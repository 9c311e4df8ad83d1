// The GPU API in a build without CUDA (MANIPCD_WITH_CUDA=OFF or no nvcc): it exists, reports the
// GPU as unavailable, and answers every call with the CPU checker.
#include <iostream>

#include "batch_args.h"

#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"

namespace manipcd::gpu {

namespace {
constexpr const char* kNoCuda = "manipcd was built without CUDA";
}

bool gpuAvailable(std::string* why) {
  if (why) *why = kNoCuda;
  return false;
}

std::string gpuDescription() { return kNoCuda; }

struct GpuChecker::Impl {
  Checker cpu;
  int num_dof;
  std::string status = kNoCuda;
  bool cull = true;
  bool resident = false;
  Impl(const RobotModel& r, const Scene& s) : cpu(r, s), num_dof(r.numDof()) {}
};

GpuChecker::GpuChecker(const RobotModel& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>(robot, scene)) {
  std::cerr << "manipcd: GPU backend unavailable (" << kNoCuda << "); using the CPU checker\n";
}
GpuChecker::~GpuChecker() = default;
GpuChecker::GpuChecker(GpuChecker&&) noexcept = default;
GpuChecker& GpuChecker::operator=(GpuChecker&&) noexcept = default;

bool GpuChecker::usesGpu() const { return false; }
const std::string& GpuChecker::status() const { return impl_->status; }
void GpuChecker::setCulling(bool on) { impl_->cull = on; }
bool GpuChecker::culling() const { return impl_->cull; }
void GpuChecker::setResident(bool on) { impl_->resident = on; }
bool GpuChecker::resident() const { return impl_->resident; }
bool GpuChecker::exactOnGpu() const { return false; }
std::uint64_t GpuChecker::lastDoublePasses() const { return 0; }
const Checker& GpuChecker::cpu() const { return impl_->cpu; }
const RobotModel& GpuChecker::robot() const { return impl_->cpu.robot(); }
void GpuChecker::updatePointCloud(int obstacle, const PointsSoA& points_W) {
  impl_->cpu.updatePointCloud(obstacle, points_W);
}

Result GpuChecker::check(std::span<const double> q, const Request& request) const {
  return impl_->cpu.check(q, request);
}

void GpuChecker::checkBatch(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                            const Request& request, std::span<BatchHit> first_hits) const {
  detail::checkBatchArgs(q_rowmajor.size(), verdicts.size(), static_cast<std::size_t>(impl_->num_dof),
                         first_hits.size(), request);
  if (!verdicts.empty()) detail::cpuBatch(impl_->cpu, q_rowmajor, verdicts, request, first_hits);
}

void GpuChecker::checkBatch(std::span<const float> q_rowmajor, std::span<std::uint8_t> verdicts,
                            const Request& request, std::span<BatchHit> first_hits) const {
  const std::vector<double> q = detail::widenRows(q_rowmajor);
  checkBatch(std::span<const double>(q), verdicts, request, first_hits);
}

const GpuChecker::Crossover& GpuChecker::crossover() const {
  static const Crossover none{SIZE_MAX, {}, {}, {}, std::string("no crossover: ") + kNoCuda};
  return none;
}

void GpuChecker::checkBatchAuto(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                                const Request& request, std::span<BatchHit> first_hits) const {
  checkBatch(q_rowmajor, verdicts, request, first_hits);
}

HostPin::HostPin(const void*, std::size_t) : why_(kNoCuda) {}
HostPin::~HostPin() = default;

}  // namespace manipcd::gpu
