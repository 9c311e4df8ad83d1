// The GPU API in a build without CUDA (MANIPCD_WITH_CUDA=OFF or no nvcc): it exists, reports the
// GPU as unavailable, and answers every call with the CPU checker.
#include <iostream>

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
void GpuChecker::updatePointCloud(int obstacle, const PointsSoA& points_W) {
  impl_->cpu.updatePointCloud(obstacle, points_W);
}

Result GpuChecker::check(std::span<const double> q, const Request& request) const {
  return impl_->cpu.check(q, request);
}

void GpuChecker::checkBatch(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                            const Request& request, std::span<BatchHit> first_hits) const {
  const std::size_t dof = static_cast<std::size_t>(impl_->num_dof), n = verdicts.size();
  if (q_rowmajor.size() != n * dof)
    fail("GpuChecker::checkBatch", std::to_string(q_rowmajor.size()) + " joint values for " +
                                       std::to_string(n) + " configurations of " + std::to_string(dof) + " joints");
  if (!first_hits.empty() && first_hits.size() != n)
    fail("GpuChecker::checkBatch", "first_hits must be empty or hold one entry per configuration");
  for (std::size_t i = 0; i < n; ++i) {
    const Result r = impl_->cpu.check(q_rowmajor.subspan(i * dof, dof), request);
    verdicts[i] = r.colliding ? 1 : 0;
    if (!first_hits.empty()) {
      first_hits[i] = BatchHit{};
      if (!r.pairs.empty()) first_hits[i].pair = r.pairs.front();
    }
  }
}

}  // namespace manipcd::gpu
