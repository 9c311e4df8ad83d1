// Public API of the GPU backend (layer 4): device selection, one-time uploads, the per-query
// paths (one configuration = one launch with q as a kernel argument; batches = a captured graph
// of copy-in + kernel) and the CPU fallback.
#include "manipcd/gpu/gpu_checker.h"

#include <cuda_runtime_api.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>

#include "batch_args.h"
#include "check_launch.h"
#include "collision/candidate_check.h"
#include "contact_select.h"
#include "cuda_check.h"
#include "device_buffer.h"
#include "device_model.h"
#include "exact_launch.h"
#include "manipcd/core/error.h"
#include "manipcd/core/parallel.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/point_set_query.h"

namespace manipcd::gpu {

namespace {

using detail::GpuError;

// Written into the host-side verdicts before each run; no real key has this pair code.
constexpr std::uint64_t kPoison = 0xfffffffe00000000ull;

std::string versionString(int v) { return std::to_string(v / 1000) + "." + std::to_string(v % 1000 / 10); }

/// Device 0 if it can run this build's kernels; throws GpuError with the reason otherwise.
cudaDeviceProp selectDevice() {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e == cudaErrorInsufficientDriver) {
    int driver = 0, runtime = 0;
    cudaDriverGetVersion(&driver);
    cudaRuntimeGetVersion(&runtime);
    if (driver == 0) throw GpuError(e, "no CUDA driver installed");
    throw GpuError(e, "CUDA driver too old (supports " + versionString(driver) + ", needs " +
                          versionString(runtime) + ")");
  }
  if (e == cudaErrorNoDevice || (e == cudaSuccess && count == 0))
    throw GpuError(cudaErrorNoDevice, "no CUDA device found");
  if (e != cudaSuccess)
    throw GpuError(e, std::string("no usable CUDA device: ") + cudaGetErrorString(e));
  cudaDeviceProp prop{};
  MANIPCD_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
  if (prop.major < 9)
    throw GpuError(cudaErrorNoKernelImageForDevice,
                   std::string(prop.name) + " has compute capability " + std::to_string(prop.major) +
                       "." + std::to_string(prop.minor) + "; this build targets 9.0 or newer");
  MANIPCD_CUDA_CHECK(cudaSetDevice(0));
  return prop;
}

/// Spins until done() is true, done() reading mapped pinned memory a kernel writes: cheaper than
/// waiting for the completion event. Every 1024 spins it asks the stream, so that a failed
/// kernel surfaces as its error, a finished kernel that did not write as `unwritten`, and one
/// that has not answered after `limit` (when given) as a timeout, instead of a hang.
template <class Done>
void spinUntil(Done&& done, cudaStream_t stream, const char* unwritten,
               std::chrono::milliseconds limit = std::chrono::milliseconds::zero()) {
  const auto t0 = std::chrono::steady_clock::now();
  for (unsigned spins = 1; !done(); ++spins) {
    if ((spins & 1023u) != 0) continue;
    const cudaError_t e = cudaStreamQuery(stream);
    if (e == cudaSuccess) {
      if (done()) return;
      throw GpuError(cudaErrorUnknown, unwritten);
    }
    if (e != cudaErrorNotReady) detail::throwCudaError(e, "cudaStreamQuery", __FILE__, __LINE__);
    if (limit.count() > 0 && std::chrono::steady_clock::now() - t0 > limit)
      throw GpuError(cudaErrorLaunchTimeout, std::string(unwritten) + " (no answer within " +
                                                 std::to_string(limit.count()) + " ms)");
  }
}

/// Configurations per chunk of the exact batch pipeline: 3 MB of double rows (6 joints), 8192
/// blocks of the exact kernel (several waves on an H100), small enough that the first chunk's
/// copy and the last one's kernel, which nothing overlaps, cost tens of microseconds.
constexpr std::size_t kExactChunk = 65536;

bool pageLockedByte(const void* x) {
  cudaPointerAttributes at{};
  if (cudaPointerGetAttributes(&at, x) != cudaSuccess) {
    (void)cudaGetLastError();
    return false;
  }
  return at.type == cudaMemoryTypeHost;
}

/// Whether [p, p + bytes) is page-locked host memory (cudaHostAlloc, cudaHostRegister), which
/// cudaMemcpyAsync moves by DMA without a staging copy. Both ends are asked: a range that runs
/// past a registration is staged (a wrong "no" costs only the copy; a wrong "yes" would not be
/// wrong either, cudaMemcpyAsync copies pageable memory correctly, only synchronously).
bool pageLocked(const void* p, std::size_t bytes) {
  if (!p || bytes == 0) return false;
  return pageLockedByte(p) && pageLockedByte(static_cast<const std::uint8_t*>(p) + bytes - 1);
}

/// memcpy into pinned staging, over several host threads for large chunks: one thread copies
/// about 10 GB/s, less than PCIe takes, so one would set the pipeline's pace.
void stageCopy(void* dst, const void* src, std::size_t bytes) {
  constexpr std::size_t kPart = 512 * 1024;
  const int parts = static_cast<int>(std::min<std::size_t>({bytes / kPart, hardwareThreads(), 8}));
  if (parts <= 1) {
    std::memcpy(dst, src, bytes);
    return;
  }
  parallelChunks(bytes, parts, [&](std::size_t lo, std::size_t hi) {
    std::memcpy(static_cast<std::uint8_t*>(dst) + lo, static_cast<const std::uint8_t*>(src) + lo, hi - lo);
  });
}

/// True when every byte of v is a verdict (0 or 1): the poison 2 marks one the kernel left.
bool allVerdicts(const std::uint8_t* v, std::size_t n) {
  std::uint64_t bad = 0;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, v + i, 8);
    bad |= w & 0xfefefefefefefefeull;
  }
  for (; i < n; ++i) bad |= v[i] & 0xfeu;
  return bad == 0;
}

/// Benchmark knob: MANIPCD_GPU_SINGLE_CHECK=launch makes check() launch the kernel with the
/// boxes in its arguments instead of launching the captured graph (the default), so that
/// manipcd_gpu_bench can time both in one run. Read once per GpuChecker.
bool singleCheckByGraph() {
  const char* v = std::getenv("MANIPCD_GPU_SINGLE_CHECK");
  return !(v && std::string(v) == "launch");
}

/// Test hook: MANIPCD_GPU_EXACT_VARIANT=<min blocks><s|w> (e.g. 3s) selects a variant of the
/// exact kernel (exact_launch.h: register budget 1, 3 or 4; chain by lane 0 (s) or by the warp
/// (w)) so the device tests can check each one; unset or malformed: the defaults.
void exactVariant(int* min_blocks, bool* warp_chain) {
  *min_blocks = detail::kExactDefaultMinBlocks;
  *warp_chain = detail::kExactDefaultWarpChain;
  const char* v = std::getenv("MANIPCD_GPU_EXACT_VARIANT");
  if (!v || std::strlen(v) != 2 || (v[1] != 's' && v[1] != 'w')) return;
  for (int mb : detail::kExactMinBlocksVariants)
    if (v[0] == '0' + mb) {
      *min_blocks = mb;
      *warp_chain = v[1] == 'w';
    }
}

/// Test hook: MANIPCD_GPU_FAULT=upload|launch|batch makes the named step throw the GpuError a
/// failed CUDA call there would throw (out of memory at upload, a failed launch), so the tests
/// can watch the fallback on a machine whose GPU works. Read once per GpuChecker.
enum class Fault { kNone, kUpload, kLaunch, kBatch };
Fault injectedFault() {
  const char* v = std::getenv("MANIPCD_GPU_FAULT");
  if (!v) return Fault::kNone;
  const std::string s(v);
  return s == "upload" ? Fault::kUpload : s == "launch" ? Fault::kLaunch : s == "batch" ? Fault::kBatch : Fault::kNone;
}

std::string describe(const cudaDeviceProp& prop) {
  int driver = 0, runtime = 0;
  cudaDriverGetVersion(&driver);
  cudaRuntimeGetVersion(&runtime);
  return std::string(prop.name) + ", sm_" + std::to_string(prop.major) + std::to_string(prop.minor) +
         ", " + std::to_string(prop.multiProcessorCount) + " SMs, driver " + versionString(driver) +
         ", runtime " + versionString(runtime);
}

}  // namespace

bool gpuAvailable(std::string* why) {
  try {
    selectDevice();
    return true;
  } catch (const GpuError& e) {
    if (why) *why = e.what();
    return false;
  }
}

std::string gpuDescription() {
  try {
    return describe(selectDevice());
  } catch (const GpuError& e) {
    return e.what();
  }
}

/// Everything that lives on the device; destroyed as a whole when a CUDA call fails.
struct DeviceState {
  cudaDeviceProp prop{};
  detail::Tuning tuning;
  detail::Stream stream;
  detail::DeviceBuffer<detail::ChainModel> model;
  detail::DeviceBuffer<float> x, y, z, warp_bounds, obstacle_bounds;
  detail::DeviceBuffer<int> obstacle_begin;
  detail::DeviceScene scene;
  detail::DeviceBuffer<std::uint64_t> keys;
  detail::DeviceBuffer<unsigned int> ticket;
  detail::DeviceBuffer<double> q;
  detail::PinnedBuffer<double> q_host;
  detail::PinnedBuffer<std::uint64_t> keys_host;
  detail::PinnedBuffer<unsigned int> done_host{1};
  // Exact mode: the scene's shapes (uploaded once), the kernel's own keys (each written once, so
  // the other kernels' kNoHit-on-entry keys stay untouched) and the double-pass counter.
  detail::DeviceBuffer<detail::ExactObstacle> exact_obstacles;
  detail::DeviceBuffer<float> exact_f;
  detail::DeviceBuffer<double> exact_d;
  detail::DeviceExactScene exact_scene;
  detail::DeviceBuffer<std::uint64_t> exact_keys;
  detail::PinnedBuffer<std::uint64_t> exact_keys_host;
  detail::DeviceBuffer<unsigned long long> exact_count{1};
  detail::PinnedBuffer<unsigned long long> exact_count_host{1};
  detail::DeviceBuffer<std::uint8_t> exact_verdicts;
  detail::PinnedBuffer<std::uint8_t> exact_verdicts_host;
  // The exact batch's pipeline (runExact): chunks alternate between two lanes, each a stream
  // with its own pinned staging and device copy of a chunk's joint values, so that the host's
  // staging copy of one chunk, the DMA of the previous one and the kernel of the one before
  // overlap. Lane 0 runs on `stream`, which every other path uses, so the batch ends there;
  // lane 1 on stream2 (laneStream).
  struct ExactLane {
    detail::Event staged{cudaEventDisableTiming};  // the last copy out of this lane's staging
    detail::PinnedBuffer<std::uint8_t> q_host;
    detail::DeviceBuffer<std::uint8_t> q_dev;
  };
  detail::Stream stream2;
  ExactLane exact_lanes[2];
  detail::Event exact_begin{cudaEventDisableTiming}, exact_end{cudaEventDisableTiming};
  cudaStream_t laneStream(std::size_t lane) const { return lane == 0 ? stream.get() : stream2.get(); }
  std::uint64_t* keys_host_dev = nullptr;
  double* q_host_dev = nullptr;
  // Resident mode (setResident): the kernel on its own stream, so the other paths' syncs never
  // wait on it; queries are copied on `stream` (idle while resident) from the pinned staging
  // mailbox into the device one; the slots are in mapped pinned memory.
  detail::Stream resident_stream;
  detail::PinnedBuffer<detail::ResidentMailbox> mailbox{1};
  detail::DeviceBuffer<detail::ResidentMailbox> mailbox_dev;
  detail::PinnedBuffer<detail::ResidentSlot> slots;
  bool resident_running = false;
  unsigned int resident_seq = 0;
  int resident_blocks = 0;

  ~DeviceState() {
    try {
      stopResident();
    } catch (const GpuError&) {
      // Nothing to recover in a destructor; the buffers go with the context.
    }
  }
  /// Ends the resident kernel, if running, and waits for it (at most ~5 s).
  void stopResident() {
    if (!resident_running) return;
    resident_running = false;
    mailbox.get()->stop = 1u;
    MANIPCD_CUDA_CHECK(cudaMemcpyAsync(&mailbox_dev.get()->stop, &mailbox.get()->stop, sizeof(unsigned int),
                                       cudaMemcpyHostToDevice, stream.get()));
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      const cudaError_t e = cudaStreamQuery(resident_stream.get());
      if (e == cudaSuccess) return;
      if (e != cudaErrorNotReady) detail::throwCudaError(e, "resident kernel", __FILE__, __LINE__);
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(5))
        throw GpuError(cudaErrorLaunchTimeout, "the resident check kernel did not stop");
    }
  }
  // Single checks through a captured graph (copy the host's boxes from pinned staging, then the
  // kernel), one per self-collision setting: one graph launch with fixed arguments instead of a
  // launch that carries 1 KB of boxes (v9 in docs/gpu-notes.md).
  detail::PinnedBuffer<detail::InlineBoxes> single_boxes{1};
  detail::DeviceBuffer<detail::InlineBoxes> single_boxes_dev;
  detail::GraphExec single_graph[2];
  // The captured batch graph and what it was captured for.
  detail::GraphExec graph;
  struct GraphKey {
    int num_configs = -1;
    double margin = 0;
    bool self = false, exact = false, cull = false;
    bool operator==(const GraphKey&) const = default;
  } graph_key;

  /// The sample arrays of the fused kernels (constructor and updatePointCloud): buffers only
  /// grow, by a quarter more than asked, so a cloud replaced every frame reallocates (and waits
  /// on cudaFree) only while it grows. Captured graphs name the old sizes: they are dropped.
  void uploadPoints(const detail::HostPoints& pts, int num_obstacles) {
    stopResident();
    auto upload = [](auto& dst, const auto& src) { detail::uploadVector(dst, src, src.size() / 4); };
    upload(x, pts.x);
    upload(y, pts.y);
    upload(z, pts.z);
    upload(warp_bounds, pts.warp_bounds);
    upload(obstacle_begin, pts.obstacle_begin);
    upload(obstacle_bounds, pts.obstacle_bounds);
    scene = {x.get(), y.get(), z.get(), warp_bounds.get(), obstacle_begin.get(), obstacle_bounds.get(),
             num_obstacles, pts.num_points, pts.num_tiles};
    graph.reset();
    graph_key = {};
    for (detail::GraphExec& g : single_graph) g.reset();
  }

  /// Grows the per-batch buffers to hold n configurations; keys start as kNoHit.
  void reserve(std::size_t n, int num_dof) {
    if (keys.size() >= n && keys.size() > static_cast<std::size_t>(scene.num_tiles)) return;
    // At least one key per point tile: a single check merges per tile (host slots).
    const std::size_t cap = std::max<std::size_t>({n, 1024, static_cast<std::size_t>(scene.num_tiles) + 1});
    graph.reset();
    graph_key = {};
    for (detail::GraphExec& g : single_graph) g.reset();
    keys.resize(cap);
    MANIPCD_CUDA_CHECK(cudaMemset(keys.get(), 0xff, keys.bytes()));
    q.resize(cap * static_cast<std::size_t>(std::max(1, num_dof)));
    q_host.resize(q.size());
    q_host_dev = q_host.device();
    keys_host.resize(cap);
    keys_host_dev = keys_host.device();
  }
};

struct GpuChecker::Impl {
  // Mutable for cpuFresh(), which brings a replaced cloud's index up to date on first use.
  mutable Checker cpu;
  RobotModel robot;
  int num_obstacles = 0;
  std::size_t num_points = 0;
  detail::ChainModel chain{};
  bool cull = true;
  mutable std::string status;
  mutable std::mutex mu;
  mutable std::unique_ptr<DeviceState> dev;
  // The contact and certified paths: the same samples (double on the host, float on the device)
  // as point sets, tested in one launch, confirmed by the CPU's exact code.
  mutable std::unique_ptr<PointSetQuery> sets;
  Fault fault = injectedFault();
  bool single_graph = singleCheckByGraph();
  int exact_min_blocks = detail::kExactDefaultMinBlocks;
  bool exact_warp_chain = detail::kExactDefaultWarpChain;
  std::vector<double> obstacle_aabb;  // per obstacle: lo xyz, hi xyz of its samples (double)
  double max_radius = 0.0;            // largest point-cloud ball radius (0: none or bare points)
  detail::HostPoints host_points;     // updatePointCloud's staging, kept between frames
  // Clouds replaced by updatePointCloud. The fused kernels read the device's points, uploaded at
  // once; the CPU checker's index (about 2 ms for 300,000 points; the Checker keeps which clouds
  // await it) and the contact path's point sets (stale_sets) are brought up to date by the first
  // request that needs them, so a camera loop that the device answers never waits for them. The
  // scene's points themselves are always current.
  mutable std::vector<int> stale_sets;
  /// The CPU checker, its index current (mu held: every CPU-answered request goes through here).
  const Checker& cpuFresh() const {
    manipcd::detail::CandidateAccess::rebuildPendingClouds(cpu);
    return cpu;
  }
  /// The contact path's point sets, current (mu held; throws GpuError as PointSetQuery does).
  void setsFresh() const {
    for (int o : stale_sets)
      sets->replacePointSet(o, cpu.scene().obstacles[static_cast<std::size_t>(o)].samples.points);
    stale_sets.clear();
  }
  void setObstacleAabb(std::size_t o, const CloudBounds& b) {
    std::copy(b.lo, b.lo + 3, obstacle_aabb.begin() + static_cast<long>(6 * o));
    std::copy(b.hi, b.hi + 3, obstacle_aabb.begin() + static_cast<long>(6 * o + 3));
  }
  void setObstacleAabb(std::size_t o, const PointsSoA& p) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v[3] = {p.x[i], p.y[i], p.z[i]};
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
    }
    std::copy(lo, lo + 3, obstacle_aabb.begin() + static_cast<long>(6 * o));
    std::copy(hi, hi + 3, obstacle_aabb.begin() + static_cast<long>(6 * o + 3));
  }
  detail::HostExactScene exact_shapes;  // the scene's exact shapes (unsupported: the CPU decides)
  mutable std::uint64_t last_double_passes = 0;
  mutable std::mutex calibration_mu;  // crossover(): held while calibrating, which takes mu
  mutable std::optional<GpuChecker::Crossover> calibrated;
  double max_reach = 0.0;             // certified mode: largest obstacle reach

  Impl(const RobotModel& r, const Scene& s) : cpu(r, s), robot(r) {
    exactVariant(&exact_min_blocks, &exact_warp_chain);
  }

  void disable(const std::string& why) const {
    dev.reset();
    sets.reset();
    status = why;
    std::cerr << "manipcd: GPU backend unavailable (" << why << "); using the CPU checker\n";
  }
  /// The fused verdict kernel answers plain verdicts (any contact mode in a batch).
  /// Not with balls (a cloud of radius > 0): the fused kernel tests bare points; such scenes
  /// take the candidate path (check) or the grown filter (checkBatch), whose reach covers r.
  bool gpuPath(const Request& r, bool batch = false) const {
    return dev && r.method == Method::kPoints && (batch || r.contacts == ContactMode::kNone) && !r.certified &&
           max_radius == 0.0;
  }
  /// Exact mode's plain verdicts (any contact mode in a batch) on the device's SAT.
  bool exactPath(const Request& r, bool batch = false) const {
    return dev && exact_shapes.unsupported.empty() && r.method == Method::kExact && !r.certified &&
           (batch || r.contacts == ContactMode::kNone);
  }
  /// Runs the exact kernel on the n configurations of q. With `verdicts` (host, n bytes) it
  /// fills them and returns null; without, it returns the host copy of the n keys.
  const std::uint64_t* runExact(const detail::QRows& q, std::size_t n, const Request& r,
                                std::uint8_t* verdicts) const;
  /// runExact's stages: where a batch's rows come from and its answers go, the launch arguments
  /// every chunk shares, one chunk's copy in, kernel and copy out on its lane.
  struct ExactOutputs {
    std::size_t row_bytes = 0, chunk = 0;
    bool q_pinned = false, out_pinned = false;
    std::uint64_t* keys = nullptr;     ///< host keys (first hits), or
    std::uint8_t* verdicts = nullptr;  ///< host verdict bytes (the caller's when page-locked)
  };
  ExactOutputs prepareExact(const detail::QRows& q, std::size_t n, std::uint8_t* verdicts) const;
  detail::ExactLaunch exactLaunch(const Request& r) const;
  void enqueueExactChunk(const detail::QRows& q, std::size_t k, std::size_t n, const ExactOutputs& o,
                         detail::ExactLaunch& a) const;
  /// GpuChecker::checkBatch for double or float rows.
  void batch(const detail::QRows& q, std::size_t values, std::span<std::uint8_t> verdicts,
             const Request& request, std::span<BatchHit> first_hits) const;
  /// Contacts or certified mode for one configuration: candidates on the device.
  bool candidatePath(const Request& r) const {
    return dev && sets && sets->usesGpu() && r.method == Method::kPoints;
  }
  Result checkCandidates(std::span<const double> q, const Request& r) const;
  mutable bool resident_wanted = false;
  std::uint64_t checkResident(std::span<const double> q, const Request& r) const;
  detail::BatchLaunch baseLaunch(const Request& r, bool exact) const {
    detail::BatchLaunch a;
    a.model = dev->model.get();
    a.num_dof = chain.num_dof;
    a.num_boxes = chain.num_boxes;
    a.num_steps = chain.num_steps;
    a.margin = r.margin;
    a.self_collision = r.self_collision;
    a.exact_first_hit = exact;
    a.obstacle_cull = cull;
    a.keys = dev->keys.get();
    return a;
  }
  BatchHit decode(std::uint64_t key) const {
    BatchHit h;
    if (key == detail::kNoHit) return h;
    const std::uint32_t code = static_cast<std::uint32_t>(key >> 32);
    const std::uint32_t env = static_cast<std::uint32_t>(chain.num_boxes * num_obstacles);
    if (code < env) {
      h.pair.link = robot.collisionLinks()[code / num_obstacles];
      h.pair.obstacle = static_cast<int>(code % num_obstacles);
      h.point = static_cast<std::int64_t>(key & 0xffffffffu);
    } else {
      const auto& [a, b] = robot.selfCollisionPairs()[code - env];
      h.pair.link = a;
      h.pair.other_link = b;
    }
    return h;
  }
  BatchHit decodeExact(std::uint64_t key) const {
    BatchHit h = decode(key);
    h.point = -1;  // exact mode decides pairs, not samples
    return h;
  }
  void checkSize(std::size_t n, const char* what) const {
    if (static_cast<int>(n) != robot.numDof())
      fail(what, "configuration has " + std::to_string(n) + " values, robot has " +
                     std::to_string(robot.numDof()) + " joints");
  }
  static void checkMargin(const Request& r, const char* what) {
    if (!(r.margin >= 0.0) || !std::isfinite(r.margin)) fail(what, "margin must be a finite value >= 0");
  }
  std::uint64_t checkOne(std::span<const double> q, const Request& r) const;
  void runBatch(std::span<const double> q, std::size_t n, const Request& r, bool exact) const;
};

std::uint64_t GpuChecker::Impl::checkResident(std::span<const double> q, const Request& r) const {
  DeviceState& d = *dev;
  detail::ResidentMailbox* mb = d.mailbox.get();
  volatile detail::ResidentSlot* slots = nullptr;
  if (!d.resident_running) {
    d.resident_blocks = detail::residentBlocks(d.scene);
    d.slots.resize(static_cast<std::size_t>(d.resident_blocks));
    for (int t = 0; t < d.resident_blocks; ++t) d.slots.get()[t] = detail::ResidentSlot{};
    *mb = detail::ResidentMailbox{};
    d.resident_seq = 0;
    d.mailbox_dev.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(d.mailbox_dev.get(), 0, sizeof(detail::ResidentMailbox)));
    detail::ResidentLaunch a;
    a.model = d.model.get();
    a.num_boxes = chain.num_boxes;
    a.mailbox = d.mailbox_dev.get();
    a.slots = d.slots.device();
    detail::launchResident(a, d.scene, d.tuning, d.prop.multiProcessorCount, d.resident_stream.get());
    d.resident_running = true;
  }
  slots = d.slots.get();
  // Boxes first (host FK in double, as checkOne), then, stream-ordered behind them, the seq that
  // publishes them. The staging memory is not touched again before every block has answered,
  // which is after both copies ran.
  detail::InlineBoxes boxes;
  detail::hostBoxes(chain, q.data(), r.margin, boxes);
  std::memcpy(mb->scaled, boxes.scaled, sizeof mb->scaled);
  std::memcpy(mb->sat, boxes.sat, sizeof mb->sat);
  mb->self_collision = r.self_collision ? 1 : 0;
  const unsigned int seq = ++d.resident_seq;
  mb->seq = seq;
  detail::ResidentMailbox* dev_mb = d.mailbox_dev.get();
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(&dev_mb->self_collision, &mb->self_collision,
                                     detail::residentBodyBytes(chain.num_boxes), cudaMemcpyHostToDevice,
                                     d.stream.get()));
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(&dev_mb->seq, &mb->seq, sizeof(unsigned int), cudaMemcpyHostToDevice,
                                     d.stream.get()));
  std::uint64_t key = detail::kNoHit;
  for (int t = 0; t < d.resident_blocks; ++t) {
    spinUntil([&] { return slots[t].seq == seq; }, d.resident_stream.get(),
              "the resident check kernel ended without answering", std::chrono::milliseconds(2000));
    std::atomic_thread_fence(std::memory_order_acquire);
    key = std::min<std::uint64_t>(key, slots[t].key);
  }
  return key;
}

std::uint64_t GpuChecker::Impl::checkOne(std::span<const double> q, const Request& r) const {
  DeviceState& d = *dev;
  d.stopResident();
  if (fault == Fault::kLaunch)
    throw GpuError(cudaErrorLaunchFailure, "check kernel failed: unspecified launch failure (injected by MANIPCD_GPU_FAULT)");
  d.reserve(1, chain.num_dof);
  detail::BatchLaunch a = baseLaunch(r, true);
  for (int i = 0; i < chain.num_dof; ++i) a.q_inline.v[i] = q[i];
  // Link boxes from the host's double FK (about 1 KB) reach the kernel with the launch, so it
  // goes straight to the point tests: copied by the graph's first node, or in the arguments.
  a.num_configs = 1;
  // One block per point tile, all threads on the one configuration, brute force: the culled
  // kernel's single warp and the warp-bounds test were both slower here (v4/v5 in gpu-notes.md).
  // Each block's key lands in its own pinned slot.
  a.obstacle_cull = false;
  a.cull = false;
  a.use_inline_boxes = chain.num_boxes <= detail::kMaxInlineBoxes;
  const int tiles = a.use_inline_boxes ? detail::slotCount(d.scene.num_tiles, r.self_collision) : d.scene.num_tiles;
  a.host_slots = d.keys_host_dev;
  volatile std::uint64_t* slots = d.keys_host.get();
  for (int t = 0; t < tiles; ++t) slots[t] = kPoison;
  const bool by_graph = a.use_inline_boxes && single_graph;
  if (by_graph) {
    detail::GraphExec& g = d.single_graph[r.self_collision ? 1 : 0];
    if (!g.valid()) {
      d.single_boxes_dev.resize(1);
      a.boxes_dev = d.single_boxes_dev.get();
      g.capture(d.stream.get(), [&](cudaStream_t s) {
        MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.single_boxes_dev.get(), d.single_boxes.get(),
                                           sizeof(detail::InlineBoxes), cudaMemcpyHostToDevice, s));
        detail::launchCheckBatch(a, d.scene, d.tuning, d.prop.multiProcessorCount, s);
      });
    }
    // The staging buffer is rewritten only after every slot has answered, by when the graph's
    // copy has long run.
    detail::hostBoxes(chain, q.data(), r.margin, *d.single_boxes.get());
    g.launch(d.stream.get());
  } else {
    if (a.use_inline_boxes) detail::hostBoxes(chain, q.data(), r.margin, a.boxes);
    detail::launchCheckBatch(a, d.scene, d.tuning, d.prop.multiProcessorCount, d.stream.get());
  }
  std::uint64_t key = detail::kNoHit;
  for (int t = 0; t < tiles; ++t) {
    spinUntil([&] { return slots[t] != kPoison; }, d.stream.get(), "kernel left its verdict unwritten");
    const std::uint64_t v = slots[t];
    key = std::min(key, v);
  }
  return key;
}

void GpuChecker::Impl::runBatch(std::span<const double> q, std::size_t n, const Request& r,
                                bool exact) const {
  DeviceState& d = *dev;
  d.stopResident();
  if (fault == Fault::kBatch)
    throw GpuError(cudaErrorMemoryAllocation, "batch buffers: out of memory (injected by MANIPCD_GPU_FAULT)");
  d.reserve(n, chain.num_dof);
  const bool in_kernel = n <= static_cast<std::size_t>(d.tuning.max_in_kernel_finalize);
  const DeviceState::GraphKey key{static_cast<int>(n), r.margin, r.self_collision, exact, cull};
  if (!d.graph.valid() || !(d.graph_key == key)) {
    d.graph.reset();
    detail::BatchLaunch a = baseLaunch(r, exact);
    // Small batches: the kernel reads the joint values straight from pinned host memory (48 B
    // per configuration), which saves the copy node's launch; large ones are copied first.
    a.q = in_kernel ? d.q_host_dev : d.q.get();
    a.num_configs = static_cast<int>(n);
    if (in_kernel) {
      a.ticket = d.ticket.get();
      a.host_keys = d.keys_host_dev;
      a.host_done = d.done_host.device();
    }
    const std::size_t q_bytes = n * chain.num_dof * sizeof(double);
    d.graph.capture(d.stream.get(), [&](cudaStream_t s) {
      if (q_bytes > 0 && !in_kernel)
        MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.q.get(), d.q_host.get(), q_bytes, cudaMemcpyHostToDevice, s));
      detail::launchCheckBatch(a, d.scene, d.tuning, d.prop.multiProcessorCount, s);
      if (!in_kernel) {
        MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.keys_host.get(), d.keys.get(), n * sizeof(std::uint64_t),
                                           cudaMemcpyDeviceToHost, s));
        MANIPCD_CUDA_CHECK(cudaMemsetAsync(d.keys.get(), 0xff, n * sizeof(std::uint64_t), s));
      }
    });
    d.graph_key = key;
  }
  std::memcpy(d.q_host.get(), q.data(), n * chain.num_dof * sizeof(double));
  std::uint64_t* out = d.keys_host.get();
  std::fill(out, out + n, kPoison);
  *d.done_host.get() = 0;
  d.graph.launch(d.stream.get());
  if (in_kernel) {
    const volatile unsigned int* flag = d.done_host.get();
    spinUntil([&] { return *flag != 0u; }, d.stream.get(), "check kernel finished without publishing its verdicts");
  }
  else d.stream.sync();
  for (std::size_t i = 0; i < n; ++i)
    if (out[i] == kPoison) throw GpuError(cudaErrorUnknown, "kernel left a verdict unwritten");
}

detail::ExactLaunch GpuChecker::Impl::exactLaunch(const Request& r) const {
  detail::ExactLaunch a;
  a.model = dev->model.get();
  a.num_dof = chain.num_dof;
  a.num_boxes = chain.num_boxes;
  a.num_steps = chain.num_steps;
  a.num_pairs = chain.num_pairs;
  a.margin = r.margin;
  a.self_collision = r.self_collision;
  a.double_passes = dev->exact_count.get();
  a.min_blocks = exact_min_blocks;
  a.warp_chain = exact_warp_chain;
  return a;
}

GpuChecker::Impl::ExactOutputs GpuChecker::Impl::prepareExact(const detail::QRows& q, std::size_t n,
                                                              std::uint8_t* verdicts) const {
  DeviceState& d = *dev;
  ExactOutputs o;
  o.row_bytes = q.rowBytes(static_cast<std::size_t>(chain.num_dof));
  o.chunk = std::min(n, kExactChunk);
  // Page-locked input goes to the device by DMA straight from the caller's rows; verdicts into
  // page-locked caller memory likewise. Anything else is staged through our pinned buffers.
  o.q_pinned = pageLocked(q.data, n * o.row_bytes);
  o.out_pinned = verdicts && pageLocked(verdicts, n);
  const std::size_t lane_bytes = o.chunk * o.row_bytes;
  for (DeviceState::ExactLane& lane : d.exact_lanes) {
    if (lane.q_dev.size() < lane_bytes) lane.q_dev.resize(lane_bytes);
    if (!o.q_pinned && lane.q_host.size() < lane_bytes) lane.q_host.resize(lane_bytes);
  }
  const std::size_t cap = std::max<std::size_t>(n, 1024);
  if (verdicts) {
    if (d.exact_verdicts.size() < n) d.exact_verdicts.resize(cap);
    if (!o.out_pinned && d.exact_verdicts_host.size() < n) d.exact_verdicts_host.resize(cap);
    o.verdicts = o.out_pinned ? verdicts : d.exact_verdicts_host.get();
    std::memset(o.verdicts, 2, n);  // no kernel answer is 2
  } else {
    if (d.exact_keys.size() < n) {
      d.exact_keys.resize(cap);
      d.exact_keys_host.resize(cap);
    }
    o.keys = d.exact_keys_host.get();
    std::fill(o.keys, o.keys + n, kPoison);
  }
  *d.exact_count_host.get() = ~0ull;
  return o;
}

void GpuChecker::Impl::enqueueExactChunk(const detail::QRows& q, std::size_t k, std::size_t n, const ExactOutputs& o,
                                         detail::ExactLaunch& a) const {
  DeviceState& d = *dev;
  DeviceState::ExactLane& lane = d.exact_lanes[k % 2];
  const cudaStream_t stream = d.laneStream(k % 2);
  const std::size_t lo = k * o.chunk, m = std::min(o.chunk, n - lo), bytes = m * o.row_bytes;
  const void* src = q.bytes(lo, o.row_bytes);
  if (!o.q_pinned) {
    // This lane's staging was last read by the DMA of chunk k - 2.
    MANIPCD_CUDA_CHECK(cudaEventSynchronize(lane.staged.get()));
    stageCopy(lane.q_host.get(), src, bytes);
    src = lane.q_host.get();
  }
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(lane.q_dev.get(), src, bytes, cudaMemcpyHostToDevice, stream));
  if (!o.q_pinned) MANIPCD_CUDA_CHECK(cudaEventRecord(lane.staged.get(), stream));
  a.q = q.f32 ? nullptr : reinterpret_cast<const double*>(lane.q_dev.get());
  a.q_f32 = q.f32 ? reinterpret_cast<const float*>(lane.q_dev.get()) : nullptr;
  a.num_configs = static_cast<int>(m);
  a.keys = o.keys ? d.exact_keys.get() + lo : nullptr;
  a.verdicts = o.verdicts ? d.exact_verdicts.get() + lo : nullptr;
  detail::launchExactBatch(a, d.exact_scene, stream);
  if (o.keys)
    MANIPCD_CUDA_CHECK(cudaMemcpyAsync(o.keys + lo, a.keys, m * sizeof(std::uint64_t), cudaMemcpyDeviceToHost,
                                       stream));
  else
    MANIPCD_CUDA_CHECK(cudaMemcpyAsync(o.verdicts + lo, a.verdicts, m, cudaMemcpyDeviceToHost, stream));
}

const std::uint64_t* GpuChecker::Impl::runExact(const detail::QRows& q, std::size_t n, const Request& r,
                                               std::uint8_t* verdicts) const {
  DeviceState& d = *dev;
  d.stopResident();
  if (fault == Fault::kBatch)
    throw GpuError(cudaErrorMemoryAllocation, "batch buffers: out of memory (injected by MANIPCD_GPU_FAULT)");
  const ExactOutputs o = prepareExact(q, n, verdicts);
  detail::ExactLaunch a = exactLaunch(r);
  // The double-pass counter is zeroed on the first lane's stream; the second waits for it, and
  // the first waits for the second's last chunk before reading the counter back.
  cudaStream_t s0 = d.stream.get();
  MANIPCD_CUDA_CHECK(cudaMemsetAsync(d.exact_count.get(), 0, sizeof(unsigned long long), s0));
  const std::size_t chunks = (n + o.chunk - 1) / o.chunk;
  if (chunks > 1) {
    MANIPCD_CUDA_CHECK(cudaEventRecord(d.exact_begin.get(), s0));
    MANIPCD_CUDA_CHECK(cudaStreamWaitEvent(d.stream2.get(), d.exact_begin.get(), 0));
  }
  if (fault == Fault::kLaunch)
    throw GpuError(cudaErrorLaunchFailure, "check kernel failed: unspecified launch failure (injected by MANIPCD_GPU_FAULT)");
  for (std::size_t k = 0; k < chunks; ++k) enqueueExactChunk(q, k, n, o, a);
  if (chunks > 1) {
    MANIPCD_CUDA_CHECK(cudaEventRecord(d.exact_end.get(), d.stream2.get()));
    MANIPCD_CUDA_CHECK(cudaStreamWaitEvent(s0, d.exact_end.get(), 0));
  }
  MANIPCD_CUDA_CHECK(cudaMemcpyAsync(d.exact_count_host.get(), d.exact_count.get(), sizeof(unsigned long long),
                                     cudaMemcpyDeviceToHost, s0));
  d.stream.sync();
  last_double_passes = *d.exact_count_host.get();
  if (o.keys) {
    for (std::size_t i = 0; i < n; ++i)
      if (o.keys[i] == kPoison) throw GpuError(cudaErrorUnknown, "exact kernel left a verdict unwritten");
    return o.keys;
  }
  if (!allVerdicts(o.verdicts, n)) throw GpuError(cudaErrorUnknown, "exact kernel left a verdict unwritten");
  if (!o.out_pinned) std::memcpy(verdicts, o.verdicts, n);
  return nullptr;
}

GpuChecker::GpuChecker(const RobotModel& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>(robot, scene)) {
  Impl& m = *impl_;
  m.num_obstacles = static_cast<int>(scene.obstacles.size());
  m.chain = detail::flattenRobot(robot);
  const detail::HostPoints pts =
      detail::flattenScene(scene, detail::Tuning::kTilePoints, detail::Tuning::kWarpPoints);
  m.num_points = static_cast<std::size_t>(pts.num_points);
  m.exact_shapes = detail::flattenExactScene(scene);
  try {
    auto d = std::make_unique<DeviceState>();
    d->prop = selectDevice();
    d->tuning = detail::tuningFor(d->prop);
    if (m.fault == Fault::kUpload)
      throw GpuError(cudaErrorMemoryAllocation, "cudaMalloc failed: out of memory (injected by MANIPCD_GPU_FAULT)");
    d->model.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemcpy(d->model.get(), &m.chain, sizeof(m.chain), cudaMemcpyHostToDevice));
    d->uploadPoints(pts, m.num_obstacles);
    detail::uploadVector(d->exact_obstacles, m.exact_shapes.obstacles);
    detail::uploadVector(d->exact_f, m.exact_shapes.data_f);
    detail::uploadVector(d->exact_d, m.exact_shapes.data_d);
    d->exact_scene = {d->exact_obstacles.get(), static_cast<int>(m.exact_shapes.obstacles.size()),
                      {d->exact_f.get(), m.exact_shapes.nv, m.exact_shapes.nf, m.exact_shapes.ne},
                      {d->exact_d.get(), m.exact_shapes.nv, m.exact_shapes.nf, m.exact_shapes.ne}};
    // A kernel needing more stack than the limit would make the driver resize local memory on
    // launch. (The kernels now keep their FK poses in shared memory, 40 B of stack: v3 in
    // docs/gpu-notes.md; this keeps it so if that grows.)
    detail::reserveKernelStack();
    d->ticket.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(d->ticket.get(), 0, sizeof(unsigned int)));
    d->reserve(1024, m.chain.num_dof);
    m.status = describe(d->prop);
    if (!m.exact_shapes.unsupported.empty()) m.status += "; exact mode on the CPU: " + m.exact_shapes.unsupported;
    if (m.exact_min_blocks != detail::kExactDefaultMinBlocks || m.exact_warp_chain != detail::kExactDefaultWarpChain)
      m.status += "; exact kernel variant: min blocks " + std::to_string(m.exact_min_blocks) +
                  (m.exact_warp_chain ? ", warp chain" : ", lane-0 chain") + " (MANIPCD_GPU_EXACT_VARIANT)";
    m.dev = std::move(d);
    auto sets = std::make_unique<PointSetQuery>();
    for (const Obstacle& o : scene.obstacles) sets->addPointSet(o.samples.points);
    if (!sets->usesGpu()) throw GpuError(cudaErrorUnknown, sets->status());
    m.sets = std::move(sets);
  } catch (const GpuError& e) {
    m.disable(e.what());
  }
  m.obstacle_aabb.resize(6 * scene.obstacles.size());
  for (std::size_t o = 0; o < scene.obstacles.size(); ++o) {
    m.setObstacleAabb(o, scene.obstacles[o].samples.points);
    if (scene.obstacles[o].samples.covering_radius_is_bound)
      m.max_reach = std::max(m.max_reach, manipcd::detail::CandidateAccess::reach(m.cpu, static_cast<int>(o), true));
    m.max_radius = std::max(m.max_radius, scene.obstacles[o].cloud_radius.value_or(0.0));
  }
}

void GpuChecker::updatePointCloud(int obstacle, const PointsSoA& points_W) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mu);
  // Checks and copies (throws before any change); the CPU index waits for its first use.
  const CloudBounds b = manipcd::detail::CandidateAccess::replaceCloudPoints(m.cpu, obstacle, points_W);
  if (std::find(m.stale_sets.begin(), m.stale_sets.end(), obstacle) == m.stale_sets.end())
    m.stale_sets.push_back(obstacle);
  m.setObstacleAabb(static_cast<std::size_t>(obstacle), b);
  if (!m.dev) return;
  try {
    detail::HostPoints& pts = m.host_points;
    detail::flattenScene(m.cpu.scene(), detail::Tuning::kTilePoints, detail::Tuning::kWarpPoints, pts);
    m.num_points = static_cast<std::size_t>(pts.num_points);
    m.dev->uploadPoints(pts, m.num_obstacles);
  } catch (const GpuError& e) {
    m.disable(e.what());
  }
}

Result GpuChecker::Impl::checkCandidates(std::span<const double> q, const Request& r) const {
  dev->stopResident();  // PointSetQuery may free pinned memory, which waits for every kernel
  manipcd::detail::CandidateAccess::validate(cpu, q, r);  // before q is read
  setsFresh();  // the completion below reads the points, not the CPU's index: no cpuFresh()
  thread_local std::vector<raw::BoxW<double>> boxes;
  manipcd::detail::CandidateAccess::rawBoxes(cpu, q, boxes);
  // One classification of every (link box, obstacle) pair's samples on the device, the records
  // back in one transfer; the CPU decides the candidates the contact mode needs, in double.
  thread_local detail::ContactQueries queries;
  thread_local PointClassification classes;
  thread_local detail::ContactCandidates picked;
  queries.build(cpu, boxes, obstacle_aabb, r, PointSetQuery::kPad);
  sets->classify(queries.queries, classes);
  if (!sets->usesGpu()) throw GpuError(cudaErrorUnknown, sets->status());
  picked.select(classes, r.contacts);
  Result out = manipcd::detail::CandidateAccess::completePoints(
      cpu, q, r, [&](std::size_t slot, int obstacle) -> std::span<const std::int64_t> {
        const int k = queries.query(slot, obstacle);
        if (k < 0) return {};
        return picked(static_cast<std::size_t>(k));
      });
  out.tests += sets->lastTests();
  return out;
}

GpuChecker::~GpuChecker() = default;
GpuChecker::GpuChecker(GpuChecker&&) noexcept = default;
GpuChecker& GpuChecker::operator=(GpuChecker&&) noexcept = default;

bool GpuChecker::usesGpu() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->dev != nullptr;
}
const std::string& GpuChecker::status() const { return impl_->status; }
void GpuChecker::setCulling(bool on) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->cull = on;
}
bool GpuChecker::culling() const { return impl_->cull; }
void GpuChecker::setResident(bool on) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->resident_wanted = on;
  if (!on && impl_->dev) {
    try {
      impl_->dev->stopResident();
    } catch (const GpuError& e) {
      impl_->disable(e.what());
    }
  }
}
bool GpuChecker::resident() const { return impl_->resident_wanted; }
bool GpuChecker::exactOnGpu() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->dev != nullptr && impl_->exact_shapes.unsupported.empty();
}
std::uint64_t GpuChecker::lastDoublePasses() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->last_double_passes;
}
const Checker& GpuChecker::cpu() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->cpuFresh();
}
const RobotModel& GpuChecker::robot() const { return impl_->cpu.robot(); }

Result GpuChecker::check(std::span<const double> q, const Request& request) const {
  const Impl& m = *impl_;
  std::unique_lock<std::mutex> lock(m.mu);
  auto onCpu = [&] {  // the CPU's answer, computed outside the lock
    const Checker& c = m.cpuFresh();
    lock.unlock();
    return c.check(q, request);
  };
  if (request.method == Method::kExact) m.last_double_passes = 0;
  if (m.exactPath(request)) {
    m.checkSize(q.size(), "GpuChecker::check");
    Impl::checkMargin(request, "GpuChecker::check");
    std::uint64_t key = detail::kNoHit;
    try {
      key = *m.runExact(detail::QRows{q.data(), false}, 1, request, nullptr);
    } catch (const GpuError& e) {
      m.disable(e.what());
      return onCpu();
    }
    Result out;
    out.tests = static_cast<std::uint64_t>(m.chain.num_boxes) * static_cast<std::uint64_t>(m.num_obstacles) +
                (request.self_collision ? static_cast<std::uint64_t>(m.chain.num_pairs) : 0);
    const BatchHit h = m.decodeExact(key);
    if (h.pair.link >= 0) {
      out.colliding = true;
      out.pairs.push_back(h.pair);
    }
    return out;
  }
  if (!m.gpuPath(request)) {
    if (m.candidatePath(request)) {
      try {
        return m.checkCandidates(q, request);
      } catch (const GpuError& e) {
        m.disable(e.what());
      }
    }
    return onCpu();
  }
  m.checkSize(q.size(), "GpuChecker::check");
  Impl::checkMargin(request, "GpuChecker::check");
  std::uint64_t key = detail::kNoHit;
  try {
    if (m.resident_wanted) {
      try {
        key = m.checkResident(q, request);
      } catch (const GpuError& e) {
        if (e.code() != cudaErrorInvalidConfiguration && e.code() != cudaErrorInvalidValue) throw;
        // This scene's tiles would take too much of the GPU: launches per check, as without.
        m.resident_wanted = false;
        m.status += std::string("; resident mode off: ") + e.what();
        key = m.checkOne(q, request);
      }
    } else {
      key = m.checkOne(q, request);
    }
  } catch (const GpuError& e) {
    m.disable(e.what());
    return onCpu();
  }
  Result out;
  out.tests = static_cast<std::uint64_t>(m.chain.num_boxes) * m.num_points +
              (request.self_collision ? static_cast<std::uint64_t>(m.chain.num_pairs) : 0);
  const BatchHit h = m.decode(key);
  if (h.pair.link >= 0) {
    out.colliding = true;
    out.pairs.push_back(h.pair);
  }
  return out;
}

void GpuChecker::checkBatch(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                            const Request& request, std::span<BatchHit> first_hits) const {
  impl_->batch(detail::QRows{q_rowmajor.data(), false}, q_rowmajor.size(), verdicts, request, first_hits);
}

void GpuChecker::checkBatch(std::span<const float> q_rowmajor, std::span<std::uint8_t> verdicts,
                            const Request& request, std::span<BatchHit> first_hits) const {
  impl_->batch(detail::QRows{q_rowmajor.data(), true}, q_rowmajor.size(), verdicts, request, first_hits);
}

void GpuChecker::Impl::batch(const detail::QRows& q, std::size_t values, std::span<std::uint8_t> verdicts,
                             const Request& request, std::span<BatchHit> first_hits) const {
  const std::size_t dof = static_cast<std::size_t>(robot.numDof());
  const std::size_t n = verdicts.size();
  detail::checkBatchArgs(values, n, dof, first_hits.size(), request);
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
    fail("GpuChecker::checkBatch", "batch too large");
  std::unique_lock<std::mutex> lock(mu);
  if (request.method == Method::kExact) last_double_passes = 0;
  if (n == 0) return;
  if (exactPath(request, true)) {
    try {
      const std::uint64_t* keys = runExact(q, n, request, first_hits.empty() ? verdicts.data() : nullptr);
      if (keys) {
        for (std::size_t i = 0; i < n; ++i) {
          verdicts[i] = keys[i] != detail::kNoHit ? 1 : 0;
          first_hits[i] = decodeExact(keys[i]);
        }
      }
      return;
    } catch (const GpuError& e) {
      disable(e.what());
    }
  }
  // The other paths read doubles.
  std::vector<double> widened;
  if (q.f32) widened = detail::widenRows({static_cast<const float*>(q.data), values});
  const std::span<const double> qd =
      q.f32 ? std::span<const double>(widened) : std::span<const double>(static_cast<const double*>(q.data), values);
  if ((request.certified || max_radius > 0.0) && request.method == Method::kPoints && dev) {
    manipcd::detail::CandidateAccess::validate(cpu, qd.subspan(0, dof), request);
    // The fused kernel as a conservative filter: every sample within reach of a link (a cloud's
    // ball radius included) lies in the box grown by the largest reach plus the pad, so an
    // unflagged configuration meets (a) nowhere; (b) is the CPU's containment test (certified
    // mode only). Flagged ones get the CPU's answer.
    Request g = request;
    g.certified = false;
    g.contacts = ContactMode::kNone;
    g.margin = request.margin + std::max(request.certified ? max_reach : 0.0, max_radius) + PointSetQuery::kPad;
    std::vector<std::uint64_t> keys;
    try {
      runBatch(qd, n, g, false);
      keys.assign(dev->keys_host.get(), dev->keys_host.get() + n);
    } catch (const GpuError& e) {
      disable(e.what());
    }
    const Checker& fresh = cpuFresh();  // the flagged rows are the CPU's
    lock.unlock();
    if (keys.empty()) return detail::cpuBatch(fresh, qd, verdicts, request, first_hits);
    Request r = request;
    r.contacts = ContactMode::kNone;
    for (std::size_t i = 0; i < n; ++i) {
      const std::span<const double> qi = qd.subspan(i * dof, dof);
      verdicts[i] = 0;
      if (!first_hits.empty()) first_hits[i] = BatchHit{};
      if (keys[i] == detail::kNoHit &&
          !(request.certified && manipcd::detail::CandidateAccess::anyCentreContained(fresh, qi)))
        continue;
      const Result res = fresh.check(qi, r);
      verdicts[i] = res.colliding ? 1 : 0;
      if (!first_hits.empty() && !res.pairs.empty()) first_hits[i].pair = res.pairs.front();
    }
    return;
  }
  if (gpuPath(request, true)) {
    try {
      runBatch(qd, n, request, !first_hits.empty());
      const std::uint64_t* keys = dev->keys_host.get();
      for (std::size_t i = 0; i < n; ++i) verdicts[i] = keys[i] != detail::kNoHit ? 1 : 0;
      if (!first_hits.empty())
        for (std::size_t i = 0; i < n; ++i) first_hits[i] = decode(keys[i]);
      return;
    } catch (const GpuError& e) {
      disable(e.what());
    }
  }
  const Checker& fresh = cpuFresh();
  lock.unlock();
  detail::cpuBatch(fresh, qd, verdicts, request, first_hits);
}

namespace {

/// Median of five wall-clock microseconds of f(): the typical cost, which checkBatchAuto meets
/// (a best of three caught a CPU batch while the pool's threads were still awake: 6 us for a cost
/// whose median was 43 us).
template <class F>
double medianOfFiveUs(F&& f) {
  std::vector<double> us;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  return percentile(us, 0.5);
}

}  // namespace

// The smallest batch from which the GPU is faster at every measured size: between the last
// size the CPU won and the first the GPU won, where the straight line through the two
// differences crosses zero. The CPU's cost is not one line (a small batch runs on one thread, a
// large one on the pool), so the sizes are measured, not extrapolated.
std::size_t crossingBatch(std::span<const std::size_t> sizes, std::span<const double> cpu_us,
                          std::span<const double> gpu_us) {
  std::size_t j = sizes.size();
  while (j > 0 && gpu_us[j - 1] < cpu_us[j - 1]) --j;
  if (j == sizes.size()) return SIZE_MAX;  // the CPU wins the largest batch measured
  if (j == 0) return 1;
  const double d0 = cpu_us[j - 1] - gpu_us[j - 1], d1 = cpu_us[j] - gpu_us[j];  // d0 <= 0 < d1
  const double s0 = static_cast<double>(sizes[j - 1]), s1 = static_cast<double>(sizes[j]);
  return static_cast<std::size_t>(std::ceil(s0 + (s1 - s0) * (-d0) / (d1 - d0)));
}

const GpuChecker::Crossover& GpuChecker::crossover() const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> calibrating(m.calibration_mu);
  if (m.calibrated) return *m.calibrated;
  Crossover c;
  Request req;
  req.method = Method::kExact;
  if (!usesGpu() || !exactOnGpu()) {
    c.how = "no crossover: exact mode runs on the CPU here (" + m.status + ")";
    return *(m.calibrated = c);
  }
  c.sizes = {1, 4, 16, 64, 256, 1024, 4096, 16384};
  const std::vector<double> q = randomConfigurations(m.robot, c.sizes.back(), 0x5eed);
  const std::size_t dof = static_cast<std::size_t>(m.robot.numDof());
  std::vector<std::uint8_t> v(c.sizes.back());
  const Checker& fresh = cpu();
  (void)checkBatch(std::span<const double>(q).first(c.sizes.back() * dof), std::span<std::uint8_t>(v), req);
  for (std::size_t n : c.sizes) {  // the warm-up above allocated the pipeline's buffers
    const std::span<const double> rows = std::span<const double>(q).first(n * dof);
    c.cpu_us.push_back(medianOfFiveUs([&] { (void)fresh.checkBatch(rows, req); }));
    c.gpu_us.push_back(medianOfFiveUs([&] { checkBatch(rows, std::span<std::uint8_t>(v).first(n), req); }));
  }
  if (!usesGpu()) {
    c = Crossover{};
    c.how = "no crossover: the GPU failed while calibrating (" + m.status + ")";
    return *(m.calibrated = c);
  }
  c.min_batch = crossingBatch(c.sizes, c.cpu_us, c.gpu_us);
  std::string how = "exact mode, random configurations, median of 5, CPU on " + std::to_string(hardwareThreads()) +
                    " threads / GPU (us):";
  char buf[64];
  for (std::size_t i = 0; i < c.sizes.size(); ++i) {
    std::snprintf(buf, sizeof buf, " B=%zu %.3g/%.3g", c.sizes[i], c.cpu_us[i], c.gpu_us[i]);
    how += buf;
  }
  c.how = how;
  return *(m.calibrated = c);
}

void GpuChecker::checkBatchAuto(std::span<const double> q_rowmajor, std::span<std::uint8_t> verdicts,
                                const Request& request, std::span<BatchHit> first_hits) const {
  if (verdicts.size() >= crossover().min_batch) return checkBatch(q_rowmajor, verdicts, request, first_hits);
  detail::checkBatchArgs(q_rowmajor.size(), verdicts.size(), static_cast<std::size_t>(impl_->robot.numDof()),
                         first_hits.size(), request);
  if (!verdicts.empty()) detail::cpuBatch(cpu(), q_rowmajor, verdicts, request, first_hits);
}

HostPin::HostPin(const void* data, std::size_t bytes) {
  if (!data || bytes == 0) {
    why_ = "nothing to pin (empty range)";
    return;
  }
  if (!gpuAvailable(&why_)) return;
  // Asked first, so that the usual refusal is no failed CUDA call (which compute-sanitizer and
  // CUDA error hooks report); a range that overlaps a pinned one only inside still gets the
  // driver's refusal below.
  if (pageLockedByte(data) || pageLockedByte(static_cast<const std::uint8_t*>(data) + bytes - 1)) {
    why_ = "already page-locked (pinned or registered elsewhere): nothing to do";
    return;
  }
  const cudaError_t e = cudaHostRegister(const_cast<void*>(data), bytes, cudaHostRegisterDefault);
  if (e != cudaSuccess) {
    (void)cudaGetLastError();
    why_ = std::string("cudaHostRegister: ") + cudaGetErrorString(e);
    return;
  }
  data_ = const_cast<void*>(data);
  pinned_ = true;
}

HostPin::~HostPin() {
  if (pinned_) cudaHostUnregister(data_);
}

}  // namespace manipcd::gpu
