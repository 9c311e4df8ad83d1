// GPU backend of the exact method (issue 12) and of the points method (paper IV-B, IV-C): the
// scene's shapes and sample points live on the device, uploaded once; per query only joint values
// travel. CUDA-free header: builds without
// nvcc (MANIPCD_WITH_CUDA=OFF) expose the same API and report the GPU as unavailable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::gpu {

/// True when this build has the CUDA backend and a usable device (compute capability 9.0 or
/// newer, a driver at least as new as the runtime). Otherwise false, with a one-line reason in
/// *why when given.
bool gpuAvailable(std::string* why = nullptr);

/// The device the backend uses: "NVIDIA H100 80GB HBM3, sm_90, 132 SMs, driver 13.0, runtime
/// 13.0", or the reason there is none.
std::string gpuDescription();

/// The first colliding pair of one configuration, as Checker::check reports it with
/// ContactMode::kNone (links first in collisionLinks() order, obstacles in scene order, then the
/// self pairs of I in their order), plus the deciding sample.
struct BatchHit {
  PairHit pair;        ///< link = -1 when the configuration is free
  std::int64_t point = -1;  ///< sample index within pair.obstacle; -1 for self-collision or free
};

/// Page-locks the caller's memory [data, data + bytes) while it lives (cudaHostRegister), so
/// that GpuChecker::checkBatch moves joint values out of it, or verdicts into it, by DMA with no
/// staging copy. Registering takes time in proportion to the size (the pages are locked one by
/// one): pin a buffer that is reused batch after batch, not each batch. Without a usable device,
/// or when the driver refuses (the range is already pinned, the process's locked-memory limit),
/// nothing is pinned: pinned() is false and why() says why; checkBatch still works, with staging.
/// Not copyable; the memory must outlive the HostPin.
class HostPin {
 public:
  HostPin(const void* data, std::size_t bytes);
  ~HostPin();
  HostPin(const HostPin&) = delete;
  HostPin& operator=(const HostPin&) = delete;
  bool pinned() const { return pinned_; }
  const std::string& why() const { return why_; }

 private:
  void* data_ = nullptr;
  bool pinned_ = false;
  std::string why_;
};

/// Checks configurations on the GPU, forward kinematics (double) on the device.
///
/// Method kExact (the default): the CPU checker's verdicts on every configuration. Per pair (link
/// box, obstacle) and per self pair of I, a conservative bounds cull, then the separating-axis
/// test of the CPU's narrow phase in float with an undecided band (about 1e-5 m per metre of the
/// coordinates' size); the pairs inside the band are re-decided in double on the device, as the
/// CPU decides them. So verdicts and first pairs equal Checker's (lastDoublePasses() counts the
/// double passes). Box obstacles and convex hulls of at most 64 vertices are decided on the device;
/// a scene with a non-convex mesh obstacle or a larger hull is answered in exact mode by the CPU
/// Checker (exactOnGpu() false, status() names the obstacle).
///
/// Method kPoints: obstacle sample points (float) against the link OBBs, self-collision over I by
/// box-box separating axes (float). The CPU checker works in double: a sample closer than about
/// 1e-5 m to a face of a link box (or a pair of boxes within that distance of touching) may get
/// the other verdict; the GPU tests count and report such flips.
///
/// Fallback: when no usable device exists, or a CUDA call fails (out of memory, say), one line
/// goes to stderr and every call is answered by the CPU Checker; usesGpu() then says false.
/// Requests the GPU paths do not implement (methods kLp and kLinkPoints, contacts other than kNone
/// in check(), certified mode with kExact) are answered by the CPU Checker too. Request::use_index does not
/// change verdicts and is ignored: the GPU has its own culling (setCulling).
///
/// Calls are serialised internally (one stream, one set of buffers); use one GpuChecker per
/// thread for concurrent queries.
class GpuChecker {
 public:
  /// Builds the CPU checker and, when a device is available, uploads the robot chain and the
  /// scene's sample points. Throws Error for problems of the robot or scene themselves.
  GpuChecker(const RobotModel& robot, const Scene& scene);
  ~GpuChecker();
  GpuChecker(GpuChecker&&) noexcept;
  GpuChecker& operator=(GpuChecker&&) noexcept;

  /// False when the CPU answers every call; status() says why.
  bool usesGpu() const;
  /// The device description, or the reason for the CPU fallback.
  const std::string& status() const;

  /// One configuration (size numDof(), validated by the caller as for Checker::check). Result:
  /// colliding, pairs = {first colliding pair} (as Checker with kNone), tests = the brute-force
  /// count: link boxes x obstacles + |I| in exact mode, link boxes x samples + |I| with kPoints.
  Result check(std::span<const double> q, const Request& request = {}) const;

  /// B configurations, row-major (q_rowmajor.size() == B * numDof()). verdicts[i] = 1 when
  /// configuration i collides, else 0 (verdicts.size() == B). When first_hits is not empty (size
  /// B) each entry receives the first colliding pair as check() would report it (point -1 in
  /// exact mode); with kPoints and no first_hits the kernel may stop a configuration at any
  /// colliding pair, which is faster on colliding batches. B = 0 does nothing. Throws Error on
  /// mismatched sizes.
  ///
  /// What a large batch pays is mostly the copy of its joint values over PCIe (48 MB for 1e6
  /// configurations of 6 joints): exact mode splits the batch in chunks on two streams, so that
  /// the host's copy of one chunk into pinned staging, the DMA of the previous one and the kernel
  /// of the one before overlap. Joint values (and verdicts) that already lie in page-locked
  /// memory (HostPin, cudaHostAlloc, a framework's pinned tensor) are copied by DMA straight
  /// from (and into) the caller's arrays, with no staging copy; the float overload halves the
  /// bytes.
  void checkBatch(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                  const Request& request = {}, std::span<BatchHit> first_hits = {}) const;

  /// checkBatch of float joint values: each value is widened exactly to double on the device,
  /// so verdicts and first pairs are those of Checker on the widened rows (a caller who rounds
  /// its doubles to float gets the verdicts of the rounded configurations: at most about 1e-7
  /// rad away, which a margin of a few micrometres covers). Requests that exact mode on the
  /// device does not answer widen the batch on the host and take the double path.
  void checkBatch(std::span<const float> q_rowmajor, std::span<std::uint8_t> verdicts,
                  const Request& request = {}, std::span<BatchHit> first_hits = {}) const;

  /// Where this GpuChecker's checkBatch overtakes the CPU Checker's (all host threads, SIMD
  /// lanes) in exact mode, for this robot and scene on this machine: both are timed (median of
  /// five) on batches of 1, 4, 16, ..., 16,384 random configurations, and the GPU wins from
  /// min_batch, the smallest batch from which it is faster at every measured size (between the
  /// last size the CPU won and the first the GPU won, where the difference crosses zero on the
  /// straight line through them). Measured, not extrapolated: the CPU runs a small batch on one
  /// thread and a large one on every thread, so its cost is no single line. Measured on the first
  /// call (80 timed batches of up to 16,384 configurations), then cached.
  struct Crossover {
    /// Smallest batch the GPU answers sooner; SIZE_MAX where it never does (no device in use,
    /// exact mode on the CPU, or the CPU faster at the largest size measured).
    std::size_t min_batch = SIZE_MAX;
    std::vector<std::size_t> sizes;      ///< batch sizes measured (empty without a calibration)
    std::vector<double> cpu_us, gpu_us;  ///< wall time of each, microseconds
    std::string how;  ///< one line: what was measured, or why there is no crossover
  };
  const Crossover& crossover() const;

  /// checkBatch on whichever is faster for a batch of this size, by crossover(): the CPU
  /// Checker's checkBatch below min_batch, the GPU from it. Same verdicts and first pairs
  /// either way (every request, as checkBatch). The first call pays the calibration.
  void checkBatchAuto(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                      const Request& request = {}, std::span<BatchHit> first_hits = {}) const;

  /// Spatial culling for checkBatch (on by default): per configuration and link box, only the
  /// samples of obstacles whose bounds reach the box are tested; same verdicts and first hits as
  /// without. Off gives the brute-force kernel (every sample against every box). check() always
  /// runs the brute-force kernel, which is the fastest for one configuration.
  void setCulling(bool on);
  bool culling() const;

  /// Resident mode for check() (off by default). A kernel stays launched between calls and
  /// polls device memory, into which each check copies its link boxes, so one check costs no
  /// kernel launch (the launch is most of a check's latency: docs/gpu-notes.md). Same verdicts and pairs as
  /// without. While on, it keeps one block per 2048 samples plus one busy and spins until
  /// setResident(false) or destruction; every other call of this checker stops it first, and the
  /// next check() starts it again. Caution: a cudaFree or cudaFreeHost anywhere else in the
  /// process waits for every running kernel, so it would wait for this one: use resident mode
  /// where this checker owns the GPU (a control or planning loop). A scene whose blocks would
  /// take more than half the GPU keeps the launch per check (status() says so).
  /// On the H100 it was measured on, level with the default graph launch (docs/gpu-notes.md,
  /// v9); kept, off by default, for hosts where a launch costs more than two small host-to-device
  /// copies.
  void setResident(bool on);
  bool resident() const;

  /// True when exact-mode requests are decided on the device (a device is in use and every
  /// obstacle is a box or a convex hull of at most 64 vertices).
  bool exactOnGpu() const;
  /// Pairs of the last exact-mode check() or checkBatch() that the float pass left undecided and
  /// the device re-decided in double (pairs after a configuration's first colliding chunk of 32
  /// are not tested, so not counted); 0 when the CPU answered.
  std::uint64_t lastDoublePasses() const;

  /// Replaces a point cloud's points as Checker::updatePointCloud does (same checks, same
  /// errors, the checker unchanged when it throws) and uploads them to the device, so every later
  /// call answers for the new cloud as a GpuChecker built from that scene would. The CPU
  /// checker's index of the cloud (about 2 ms for 300,000 points on one core) and the contact
  /// path's copy are rebuilt by the first request that needs them (one the CPU answers, cpu(),
  /// contacts or balls), not here: a loop that the device answers (method kPoints, plain
  /// verdicts, bare points) never waits for them. Goal: 1 ms for 300,000 points including the
  /// upload (measured by manipcd_gpu_bench: docs/benchmarks.md). Not safe concurrently with
  /// other calls of this checker. Scenes with a point cloud answer exact-mode requests on
  /// the CPU (exactOnGpu() false); with balls of radius > 0, method kPoints takes the candidate
  /// path (check) or a grown filter confirmed by the CPU (checkBatch), so verdicts equal the
  /// CPU's.
  void updatePointCloud(int obstacle, const PointsSoA& points_W);

  /// The CPU checker used for fallbacks (its index brought up to date first after an update).
  const Checker& cpu() const;
  /// The robot, with the scene's self-collision pairs as the checker uses them (no waiting on a
  /// deferred rebuild, unlike cpu()).
  const RobotModel& robot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::gpu
