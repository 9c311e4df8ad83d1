// Public API of the batched distance path (layer 4): one-time uploads, per-batch copies and
// launches, decoding of the keys, and the CPU fallback.
#include "manipcd/gpu/gpu_distance.h"

#include <cuda_runtime_api.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <mutex>

#include "cuda_check.h"
#include "device_buffer.h"
#include "device_model.h"
#include "distance_batch.h"
#include "distance_launch.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"

namespace manipcd::gpu {

namespace {

using detail::GpuError;

// Configurations per launch: bounds the scratch memory (about 70 B per configuration and box).
constexpr std::size_t kMaxConfigsPerLaunch = 1u << 16;

}  // namespace

struct GpuDistance::Impl {
  DistanceQuery cpu;
  int num_dof = 0;
  int num_boxes = 0;
  std::vector<int> obstacle_begin;  // num_obstacles + 1 prefix offsets into the global samples
  detail::ChainModel chain{};
  mutable std::string status;
  mutable std::mutex mu;

  struct Device {
    detail::Stream stream;
    detail::DeviceBuffer<detail::ChainModel> model;
    detail::DeviceBuffer<float> x, y, z, boxes;
    detail::DeviceBuffer<double> q;
    detail::DeviceBuffer<unsigned long long> keys;
    int num_points = 0, num_tiles = 1;
  };
  mutable std::unique_ptr<Device> dev;
  mutable std::vector<unsigned long long> keys_host;

  Impl(const RobotModel& r, const Scene& s) : cpu(r, s), num_dof(r.numDof()) {}

  void disable(const std::string& why) const {
    dev.reset();
    status = why;
    std::cerr << "manipcd: GPU distance unavailable (" << why << "); using the CPU distance query\n";
  }

  LinkSampleDistance decode(unsigned long long key) const {
    LinkSampleDistance d;
    if (key == ~0ull) {
      d.distance = std::numeric_limits<float>::infinity();
      return d;
    }
    const unsigned int bits = detail::unorderedBits(static_cast<unsigned int>(key >> 32));
    std::memcpy(&d.distance, &bits, sizeof bits);
    const int global = static_cast<int>(key & 0xffffffffu);
    const auto it = std::upper_bound(obstacle_begin.begin(), obstacle_begin.end(), global);
    d.obstacle = static_cast<int>(it - obstacle_begin.begin()) - 1;
    d.point = global - obstacle_begin[static_cast<std::size_t>(d.obstacle)];
    return d;
  }

  void cpuBatch(std::span<const double> q, std::span<LinkSampleDistance> out, double margin) const {
    detail::cpuDistanceBatch(cpu, q, out, static_cast<std::size_t>(num_dof), static_cast<std::size_t>(num_boxes),
                             margin);
  }

  void gpuBatch(std::span<const double> q, std::span<LinkSampleDistance> out, double margin) const {
    Device& d = *dev;
    const std::size_t dof = static_cast<std::size_t>(num_dof), S = static_cast<std::size_t>(num_boxes);
    const std::size_t n = out.size() / S;
    for (std::size_t first = 0; first < n; first += kMaxConfigsPerLaunch) {
      const std::size_t m = std::min(kMaxConfigsPerLaunch, n - first);
      if (d.q.size() < m * std::max<std::size_t>(dof, 1)) d.q.resize(m * std::max<std::size_t>(dof, 1));
      if (d.boxes.size() < m * S * detail::DistanceTuning::kBoxFloats)
        d.boxes.resize(m * S * detail::DistanceTuning::kBoxFloats);
      if (d.keys.size() < m * S) d.keys.resize(m * S);
      keys_host.resize(m * S);
      if (dof > 0)
        MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.q.get(), q.data() + first * dof, m * dof * sizeof(double),
                                           cudaMemcpyHostToDevice, d.stream.get()));
      detail::DistanceLaunch a;
      a.model = d.model.get();
      a.num_dof = chain.num_dof;
      a.num_boxes = chain.num_boxes;
      a.q = d.q.get();
      a.num_configs = static_cast<int>(m);
      a.margin = margin;
      a.boxes = d.boxes.get();
      a.x = d.x.get();
      a.y = d.y.get();
      a.z = d.z.get();
      a.num_points = d.num_points;
      a.num_tiles = d.num_tiles;
      a.keys = d.keys.get();
      detail::launchDistanceBatch(a, d.stream.get());
      MANIPCD_CUDA_CHECK(cudaMemcpyAsync(keys_host.data(), d.keys.get(), m * S * sizeof(unsigned long long),
                                         cudaMemcpyDeviceToHost, d.stream.get()));
      d.stream.sync();
      for (std::size_t i = 0; i < m * S; ++i) out[first * S + i] = decode(keys_host[i]);
    }
  }
};

GpuDistance::GpuDistance(const RobotModel& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>(robot, scene)) {
  Impl& m = *impl_;
  m.chain = detail::flattenRobot(robot);
  m.num_boxes = m.chain.num_boxes;
  const detail::HostPoints pts = detail::flattenScene(scene, detail::DistanceTuning::kTilePoints,
                                                      detail::DistanceTuning::kWarpPoints);
  m.obstacle_begin = pts.obstacle_begin;
  std::string why;
  if (!gpuAvailable(&why)) {
    m.disable(why);
    return;
  }
  try {
    auto d = std::make_unique<Impl::Device>();
    MANIPCD_CUDA_CHECK(cudaSetDevice(0));
    cudaDeviceProp prop{};
    MANIPCD_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    d->model.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemcpy(d->model.get(), &m.chain, sizeof(m.chain), cudaMemcpyHostToDevice));
    detail::uploadVector(d->x, pts.x);
    detail::uploadVector(d->y, pts.y);
    detail::uploadVector(d->z, pts.z);
    d->num_points = pts.num_points;
    d->num_tiles = pts.num_tiles;
    m.status = std::string(prop.name) + ", sm_" + std::to_string(prop.major) + std::to_string(prop.minor);
    m.dev = std::move(d);
  } catch (const GpuError& e) {
    m.disable(e.what());
  }
}

GpuDistance::~GpuDistance() = default;
GpuDistance::GpuDistance(GpuDistance&&) noexcept = default;
GpuDistance& GpuDistance::operator=(GpuDistance&&) noexcept = default;

bool GpuDistance::usesGpu() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->dev != nullptr;
}
const std::string& GpuDistance::status() const { return impl_->status; }
int GpuDistance::numBoxes() const { return impl_->num_boxes; }
const DistanceQuery& GpuDistance::cpu() const { return impl_->cpu; }

void GpuDistance::computeBatch(std::span<const double> q_rowmajor, std::span<LinkSampleDistance> out,
                               double margin) const {
  const Impl& m = *impl_;
  const std::size_t dof = static_cast<std::size_t>(m.num_dof), S = static_cast<std::size_t>(m.num_boxes);
  detail::checkDistanceBatch(q_rowmajor, out, dof, S, margin);
  if (out.empty()) return;
  if (out.size() / S > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
    fail("GpuDistance::computeBatch", "batch too large");
  std::unique_lock<std::mutex> lock(m.mu);
  if (!m.dev) {
    lock.unlock();
    m.cpuBatch(q_rowmajor, out, margin);
    return;
  }
  try {
    m.gpuBatch(q_rowmajor, out, margin);
  } catch (const GpuError& e) {
    m.disable(e.what());
    lock.unlock();
    m.cpuBatch(q_rowmajor, out, margin);
  }
}

}  // namespace manipcd::gpu
