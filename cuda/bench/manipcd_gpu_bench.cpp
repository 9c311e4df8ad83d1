// manipcd_gpu_bench: what issue 4 asks to measure, in one run on one card.
//   1. ceilings: FFMA issue rate, the point-test roofline (the kernel's inner loop alone), copy
//      bandwidth;
//   2. the fused kernel on each scene: free-space configurations brute force (no culling) and
//      with culling, random configurations, kernel time from events;
//   3. end to end through GpuChecker: one configuration, a batch of 1024;
//   4. the paper's 100-iteration loop, GPU against the naive CPU Algorithm 1 (Checker, kPoints).
// --synthetic runs 1-2 on a built-in 6R arm and 18060 random box-surface points (no assets
// needed) and checks the kernel against a double-precision host scan of the same data.
// Prints a markdown table last; --out FILE writes it too.
#include <cuda_runtime_api.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "ceiling_kernels.h"
#include "gpu_bench.h"
#include "check_launch.h"
#include "cuda_check.h"
#include "device_buffer.h"
#include "device_model.h"
#include "event_timer.h"
#include "exact_launch.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/core/parallel.h"
#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/trajectory.h"
#include "manipcd/scene/scenario.h"

namespace {

using namespace manipcd;
using namespace manipcd::gpu;
namespace detail = manipcd::gpu::detail;
using detail::ChainModel;
using detail::DeviceBuffer;
using detail::HostPoints;
using detail::kNoHit;
using detail::Tuning;
using Clock = std::chrono::steady_clock;

struct Row {
  std::string item, value, note;
};
std::vector<Row> g_rows;

std::string fmt(double v, int prec = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}
void row(const std::string& item, const std::string& value, const std::string& note = "") {
  g_rows.push_back({item, value, note});
  std::cout << "  " << item << ": " << value << (note.empty() ? "" : "  (" + note + ")") << std::endl;
}

double median(const std::vector<double>& v) { return percentile(v, 0.5); }
double usSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}
/// Wall-clock microseconds of `n` calls of f, after 10 untimed warm-up calls.
template <class F>
std::vector<double> timeCalls(int n, F&& f) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  for (int c = 0; c < n + 10; ++c) {
    const auto t0 = Clock::now();
    f();
    if (c >= 10) us.push_back(usSince(t0));
  }
  return us;
}

// Double-precision scan of the flattened data in the CPU checker's order: the oracle for the
// synthetic mode (the scene mode compares against Checker itself).
std::uint64_t referenceKey(const ChainModel& m, const HostPoints& h, int num_obstacles, const double* q,
                           double margin, bool self) {
  detail::Pose X_WL[detail::kMaxLinks];
  detail::forwardChain(m, q, X_WL);
  std::vector<raw::BoxW<double>> boxes;
  for (int b = 0; b < m.num_boxes; ++b) boxes.push_back(detail::worldBox(m, b, X_WL[m.box_link[b]], margin));
  for (int b = 0; b < m.num_boxes; ++b)
    for (int o = 0; o < num_obstacles; ++o)
      for (int i = h.obstacle_begin[o]; i < h.obstacle_begin[o + 1]; ++i)
        if (raw::pointInBox(boxes[b], double(h.x[i]), double(h.y[i]), double(h.z[i])))
          return detail::envKey(b, o, num_obstacles, static_cast<std::uint32_t>(i - h.obstacle_begin[o]));
  if (self)
    for (int p = 0; p < m.num_pairs; ++p)
      if (detail::boxesOverlap(boxes[m.pair_a[p]], boxes[m.pair_b[p]], 0.0))
        return detail::selfKey(p, m.num_boxes, num_obstacles);
  return kNoHit;
}

/// The kernel on its own, with device buffers the benchmark controls (kernel-only timings).
class BenchDevice {
 public:
  BenchDevice(const ChainModel& chain, const HostPoints& pts, int num_obstacles)
      : chain_(chain), num_obstacles_(num_obstacles) {
    cudaDeviceProp prop{};
    MANIPCD_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    sm_count_ = prop.multiProcessorCount;
    tuning_ = detail::tuningFor(prop);
    model_.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemcpy(model_.get(), &chain_, sizeof chain_, cudaMemcpyHostToDevice));
    detail::uploadVector(x_, pts.x);
    detail::uploadVector(y_, pts.y);
    detail::uploadVector(z_, pts.z);
    detail::uploadVector(wb_, pts.warp_bounds);
    detail::uploadVector(ob_, pts.obstacle_begin);
    detail::uploadVector(obb_, pts.obstacle_bounds);
    scene_ = {x_.get(), y_.get(), z_.get(), wb_.get(), ob_.get(), obb_.get(), num_obstacles, pts.num_points,
              pts.num_tiles};
    detail::reserveKernelStack();
    ticket_.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(ticket_.get(), 0, sizeof(unsigned)));
    host_keys_.resize(1);
  }

  void upload(const std::vector<double>& q) {
    n_ = static_cast<int>(q.size() / std::max(1, chain_.num_dof));
    detail::uploadVector(q_, q);
    keys_.resize(n_);
  }

  /// The kernels expect kNoHit in every key on entry.
  void resetKeys() { MANIPCD_CUDA_CHECK(cudaMemsetAsync(keys_.get(), 0xff, keys_.bytes(), stream_.get())); }

  /// cull: 0 brute force, 1 warp bounds (fused kernel), 2 obstacle culling (culled kernel).
  detail::BatchLaunch launchArgs(bool exact, int cull, bool self) const {
    detail::BatchLaunch a;
    a.model = model_.get();
    a.num_dof = chain_.num_dof;
    a.num_boxes = chain_.num_boxes;
    a.num_steps = chain_.num_steps;
    a.q = q_.get();
    a.num_configs = n_;
    a.self_collision = self;
    a.exact_first_hit = exact;
    a.cull = cull == 1;
    a.obstacle_cull = cull == 2;
    a.keys = keys_.get();
    return a;
  }

  /// Median kernel time (ms) over `reps` launches; keys reset before each, outside the events.
  double timeKernel(bool exact, int cull, bool self, int reps) {
    const detail::BatchLaunch a = launchArgs(exact, cull, self);
    return median(bench::eventTimesMs(
        stream_.get(), 1, reps, [&] { resetKeys(); },
        [&] { detail::launchCheckBatch(a, scene_, tuning_, sm_count_, stream_.get()); }));
  }

  std::vector<std::uint64_t> keys() const {
    std::vector<std::uint64_t> k(n_);
    MANIPCD_CUDA_CHECK(cudaMemcpy(k.data(), keys_.get(), keys_.bytes(), cudaMemcpyDeviceToHost));
    return k;
  }

  /// One configuration round trip as GpuChecker::check does it: host FK, boxes and q in the
  /// kernel's arguments, the last block writes the key and a flag into mapped pinned memory, the
  /// host spins on the flag. Returns microseconds per call; *kernel_us gets the device time of
  /// the same launch from events.
  std::vector<double> roundTrips(const std::vector<double>& q, int cull, int calls, double* kernel_us) {
    const int tiles = detail::slotCount(scene_.num_tiles, true);
    DeviceBuffer<std::uint64_t> key(tiles);
    MANIPCD_CUDA_CHECK(cudaMemset(key.get(), 0xff, key.bytes()));
    detail::PinnedBuffer<unsigned> done(1);
    detail::PinnedBuffer<std::uint64_t> slots(tiles);
    detail::BatchLaunch a = launchArgs(true, cull, true);
    a.q = nullptr;
    a.num_configs = 1;
    a.keys = key.get();
    if (cull == 2) {  // the culled kernel has one block: ticket + flag
      a.ticket = ticket_.get();
      a.host_keys = host_keys_.device();
      a.host_done = done.device();
    } else {
      a.host_slots = slots.device();
    }
    volatile std::uint64_t* vs = slots.get();
    std::vector<double> us;
    for (int c = 0; c < calls + 10; ++c) {
      const auto t0 = Clock::now();
      for (int d = 0; d < chain_.num_dof; ++d) a.q_inline.v[d] = q[d];
      detail::hostBoxes(chain_, q.data(), 0.0, a.boxes);
      a.use_inline_boxes = true;
      *done.get() = 0;
      for (int t = 0; t < tiles; ++t) vs[t] = 0xfffffffe00000000ull;
      detail::launchCheckBatch(a, scene_, tuning_, sm_count_, stream_.get());
      if (cull == 2) {
        while (*reinterpret_cast<volatile unsigned*>(done.get()) == 0) {
        }
      } else {
        for (int t = 0; t < tiles; ++t)
          while (vs[t] == 0xfffffffe00000000ull) {
          }
      }
      if (c >= 10) us.push_back(usSince(t0));
    }
    stream_.sync();
    *kernel_us = 1e3 * median(bench::eventTimesMs(stream_.get(), 0, 200, [&] {
      detail::launchCheckBatch(a, scene_, tuning_, sm_count_, stream_.get());
    }));
    return us;
  }

  /// Kernel time (events) of a small batch, the same launch checkBatch makes (exact or verdict).
  double smallBatchKernelUs(bool exact, int cull) {
    const detail::BatchLaunch a = launchArgs(exact, cull, true);
    return 1e3 * median(bench::eventTimesMs(
                     stream_.get(), 1, 100, [&] { resetKeys(); },
                     [&] { detail::launchCheckBatch(a, scene_, tuning_, sm_count_, stream_.get()); }));
  }

  int smCount() const { return sm_count_; }
  const detail::Tuning& tuning() const { return tuning_; }
  const detail::DeviceScene& scene() const { return scene_; }

 private:
  ChainModel chain_;
  int num_obstacles_;
  int sm_count_ = 0;
  detail::Tuning tuning_;
  detail::Stream stream_;
  DeviceBuffer<ChainModel> model_;
  DeviceBuffer<float> x_, y_, z_, wb_, obb_;
  DeviceBuffer<int> ob_;
  DeviceBuffer<double> q_;
  DeviceBuffer<std::uint64_t> keys_;
  DeviceBuffer<unsigned> ticket_;
  detail::PinnedBuffer<std::uint64_t> host_keys_;
  detail::DeviceScene scene_;
  int n_ = 0;
};

std::vector<double> replicate(const std::vector<double>& rows, int dof, int n) {
  std::vector<double> out(static_cast<std::size_t>(n) * dof);
  const int have = static_cast<int>(rows.size() / dof);
  for (int i = 0; i < n; ++i)
    std::copy_n(rows.begin() + static_cast<std::size_t>(i % have) * dof, dof, out.begin() + static_cast<std::size_t>(i) * dof);
  return out;
}

double g_roofline = 0;  // measured point tests per second
bool g_exact_only = false;  // --exact-only: each scene's exact-mode rows alone (issue 12)

/// Kernel-only rows for one scene (or the synthetic one).
void kernelRows(const std::string& name, BenchDevice& dev, const ChainModel& chain, int num_points,
                const std::vector<double>& free_q, const std::vector<double>& random_q, int big) {
  const int dof = chain.num_dof;
  const double tests_per_config = static_cast<double>(chain.num_boxes) * num_points;
  const char* mode_name[3] = {"brute force", "warp-bounds culling", "obstacle culling"};
  if (!free_q.empty()) {
    dev.upload(replicate(free_q, dof, big));
    for (int cull : {0, 1, 2}) {
      const double ms = dev.timeKernel(true, cull, true, 5);
      const double cps = big / (ms * 1e-3), tps = cps * tests_per_config;
      const detail::LaunchShape sh = detail::launchShape(dev.launchArgs(true, cull, true), dev.scene(), dev.tuning(), dev.smCount());
      row(name + " kernel, free space, " + mode_name[cull] + ", B=" + std::to_string(big),
          fmt(cps / 1e6, 4) + " M configs/s",
          fmt(tps / 1e12, 3) + "e12 tests/s (brute-force count) = " + fmt(100.0 * tps / g_roofline, 3) +
              "% of roofline; " + fmt(ms, 4) + " ms; grid " + std::to_string(sh.chunks) + "x" +
              std::to_string(sh.tiles) + ", " + std::to_string(sh.configs_per_block) + " configs/block");
    }
    for (int cull : {0, 1, 2}) {
      double kus = 0;
      const std::vector<double> us =
          dev.roundTrips(std::vector<double>(free_q.begin(), free_q.begin() + dof), cull, 2000, &kus);
      row(name + " one free configuration, " + mode_name[cull] + ": host FK + launch + flag in pinned memory",
          fmt(median(us), 3) + " us median",
          "p99 " + fmt(percentile(us, 0.99), 3) + " us; kernel alone (events) " + fmt(kus, 3) + " us");
    }
    dev.upload(replicate(free_q, dof, 1024));
    for (int cull : {0, 1, 2})
      row(name + " kernel alone, B=1024 free space, first hit, " + mode_name[cull],
          fmt(dev.smallBatchKernelUs(true, cull), 3) + " us", "events, median of 100");
  } else {
    row(name + " kernel, free space", "n/a", "no free configuration found");
  }
  dev.upload(replicate(random_q, dof, big));
  for (int cull : {0, 2})
    for (bool exact : {true, false}) {
      if (cull == 2 && !exact) continue;  // the culled kernel is always exact
      const double ms = dev.timeKernel(exact, cull, true, 5);
      row(name + " kernel, random configs, " + mode_name[cull] + ", " + (exact ? "first hit" : "verdict only") +
              ", B=" + std::to_string(big),
          fmt(big / (ms * 1e-3) / 1e6, 4) + " M configs/s", fmt(ms, 4) + " ms");
    }
}

// ---------------------------------------------------------------------------------------------
// Synthetic: a 6R arm about the size of the RV-2F-Q and 30 box surfaces of 602 points each.

ChainModel syntheticArm() {
  ChainModel m{};
  m.X_WB = detail::identityPose();
  m.num_steps = 7;
  m.num_dof = 6;
  const double offsets[7] = {0.0, 0.295, 0.10, 0.23, 0.05, 0.27, 0.07};
  const int axes[7] = {2, 2, 1, 1, 2, 1, 2};
  for (int i = 0; i < 7; ++i) {
    detail::ChainStep& s = m.steps[i];
    s.X_PJ = detail::identityPose();
    s.X_PJ.t[2] = offsets[i];
    s.axis_J[0] = s.axis_J[1] = s.axis_J[2] = 0.0;
    s.axis_J[axes[i]] = 1.0;
    s.parent = i - 1;
    s.type = i == 0 ? detail::kChainFixed : detail::kChainRevolute;
    s.dof = i - 1;
  }
  const double len[6] = {0.10, 0.23, 0.05, 0.27, 0.07, 0.06};
  const double r[6] = {0.09, 0.06, 0.05, 0.04, 0.035, 0.03};
  m.num_boxes = 6;
  for (int b = 0; b < 6; ++b) {
    m.box_link[b] = b + 1;
    m.X_LB[b] = detail::identityPose();
    m.X_LB[b].t[2] = len[b] / 2;
    m.half[b][0] = m.half[b][1] = r[b];
    m.half[b][2] = len[b] / 2 * 0.9;
  }
  for (int a = 0; a < 6; ++a)
    for (int b = a + 2; b < 6; ++b) {
      m.pair_a[m.num_pairs] = a;
      m.pair_b[m.num_pairs] = b;
      ++m.num_pairs;
    }
  return m;
}

Scene syntheticScene(std::mt19937_64& rng) {
  Scene s;
  s.name = "synthetic";
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int o = 0; o < 30; ++o) {
    Obstacle ob;
    ob.name = "box" + std::to_string(o);
    const double ang = 2 * M_PI * U(rng), rad = 0.45 + 0.5 * U(rng), zc = 0.8 * U(rng);
    const double c[3] = {rad * std::cos(ang), rad * std::sin(ang), zc};
    const double h[3] = {0.04 + 0.08 * U(rng), 0.04 + 0.08 * U(rng), 0.04 + 0.08 * U(rng)};
    const int n = 10;  // the paper's subdivision: 602 points on a box surface
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
          if (i != 0 && i != n && j != 0 && j != n && k != 0 && k != n) continue;
          ob.samples.points.push_back(Vec3(c[0] + h[0] * (2.0 * i / n - 1), c[1] + h[1] * (2.0 * j / n - 1),
                                           c[2] + h[2] * (2.0 * k / n - 1)));
        }
    s.obstacles.push_back(std::move(ob));
  }
  return s;
}

int runSynthetic() {
  std::cout << "== synthetic arm, 30 boxes ==" << std::endl;
  std::mt19937_64 rng(12345);
  const ChainModel chain = syntheticArm();
  const Scene scene = syntheticScene(rng);
  const HostPoints pts = detail::flattenScene(scene, Tuning::kTilePoints, Tuning::kWarpPoints);
  const int nobs = static_cast<int>(scene.obstacles.size());
  row("synthetic points", std::to_string(pts.num_points), std::to_string(pts.num_tiles) + " tiles");
  BenchDevice dev(chain, pts, nobs);

  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  const int n_check = 4096;
  std::vector<double> q(static_cast<std::size_t>(n_check) * 6);
  for (double& v : q) v = U(rng);
  dev.upload(q);
  dev.timeKernel(true, 0, true, 1);
  const std::vector<std::uint64_t> brute = dev.keys();
  dev.timeKernel(true, 1, true, 1);
  const std::vector<std::uint64_t> culled = dev.keys();
  dev.timeKernel(true, 2, true, 1);
  const std::vector<std::uint64_t> ob_culled = dev.keys();
  dev.timeKernel(false, 1, true, 1);
  const std::vector<std::uint64_t> verdict_only = dev.keys();
  int agree = 0, verdict_agree = 0, colliding = 0, cull_same = 0, vo_same = 0, ob_same = 0;
  std::vector<double> free_q;
  for (int i = 0; i < n_check; ++i) {
    const std::uint64_t ref = referenceKey(chain, pts, nobs, &q[6 * i], 0.0, true);
    agree += ref == brute[i];
    verdict_agree += (ref == kNoHit) == (brute[i] == kNoHit);
    colliding += ref != kNoHit;
    cull_same += culled[i] == brute[i];
    ob_same += ob_culled[i] == brute[i];
    vo_same += (verdict_only[i] == kNoHit) == (brute[i] == kNoHit);
    if (ref == kNoHit) free_q.insert(free_q.end(), &q[6 * i], &q[6 * i] + 6);
  }
  row("synthetic: GPU vs double host scan, first-hit key equal", std::to_string(agree) + "/" + std::to_string(n_check),
      "verdicts equal " + std::to_string(verdict_agree) + ", colliding " + std::to_string(colliding));
  row("synthetic: warp-culling key = brute-force key", std::to_string(cull_same) + "/" + std::to_string(n_check));
  row("synthetic: obstacle-culling key = brute-force key", std::to_string(ob_same) + "/" + std::to_string(n_check));
  row("synthetic: verdict-only verdict = brute-force verdict", std::to_string(vo_same) + "/" + std::to_string(n_check));
  kernelRows("synthetic", dev, chain, pts.num_points, free_q, q, 131072);

  return (agree == n_check && cull_same == n_check && ob_same == n_check && vo_same == n_check) ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------

// Scenes through the library's scenario loader (manipcd/scene/scenario.h: scene, robot, SRDF and
// the scene's self pairs, as the CLI loads them), without manipcd_sim (which drags the renderer
// and OSMesa into the link, and so onto the device machine).
using Loaded = Scenario;

Loaded loadBuiltin(const std::string& name) {
  const char* env = std::getenv("MANIPCD_ASSETS_DIR");
  const std::filesystem::path assets = env ? env : MANIPCD_BENCH_ASSETS_DIR;
  ScenarioOptions options;
  options.load_trajectory = false;  // read by the loop below, which runs without one if it fails
  return loadScenario(assets / "scenes" / (name + ".yaml"), options);
}

/// Rows of a trajectory CSV (loadTrajectoryCsv, clamped to the limits), flattened in dof order.
std::vector<double> loadTrajectoryRows(const std::filesystem::path& csv, const RobotModel& robot) {
  std::vector<double> out;
  for (const std::vector<double>& q : loadTrajectoryCsv(csv, robot, true).q)
    out.insert(out.end(), q.begin(), q.end());
  return out;
}


/// The exact-mode kernel on its own (kernel-only timings), with its own uploads of the scene's
/// exact shapes, as GpuChecker makes them.
class ExactBenchDevice {
 public:
  ExactBenchDevice(const ChainModel& chain, const Scene& scene) : chain_(chain), ex_(detail::flattenExactScene(scene)) {
    model_.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemcpy(model_.get(), &chain_, sizeof chain_, cudaMemcpyHostToDevice));
    detail::uploadVector(obstacles_, ex_.obstacles);
    detail::uploadVector(f_, ex_.data_f);
    detail::uploadVector(d_, ex_.data_d);
    scene_ = {obstacles_.get(), static_cast<int>(ex_.obstacles.size()), {f_.get(), ex_.nv, ex_.nf, ex_.ne},
              {d_.get(), ex_.nv, ex_.nf, ex_.ne}};
    count_.resize(1);
  }
  const std::string& unsupported() const { return ex_.unsupported; }

  void upload(const std::vector<double>& q) {
    n_ = static_cast<int>(q.size() / std::max(1, chain_.num_dof));
    detail::uploadVector(q_, q);
    keys_.resize(n_);
  }
  /// Median kernel time (ms) over `reps` launches after one warm-up; the counter is zeroed outside
  /// the events. *doubles: the double passes of one launch.
  double timeKernel(bool self, int reps, unsigned long long* doubles,
                    int min_blocks = detail::kExactDefaultMinBlocks, bool warp_chain = detail::kExactDefaultWarpChain) {
    detail::ExactLaunch a;
    a.model = model_.get();
    a.num_dof = chain_.num_dof;
    a.num_boxes = chain_.num_boxes;
    a.num_steps = chain_.num_steps;
    a.num_pairs = chain_.num_pairs;
    a.q = q_.get();
    a.num_configs = n_;
    a.self_collision = self;
    a.keys = keys_.get();
    a.double_passes = count_.get();
    a.min_blocks = min_blocks;
    a.warp_chain = warp_chain;
    const std::vector<double> ms = bench::eventTimesMs(
        stream_.get(), 1, reps,
        [&] { MANIPCD_CUDA_CHECK(cudaMemsetAsync(count_.get(), 0, sizeof(unsigned long long), stream_.get())); },
        [&] { detail::launchExactBatch(a, scene_, stream_.get()); });
    MANIPCD_CUDA_CHECK(cudaMemcpy(doubles, count_.get(), sizeof *doubles, cudaMemcpyDeviceToHost));
    return median(ms);
  }
  std::vector<std::uint64_t> keys() const {
    std::vector<std::uint64_t> k(n_);
    MANIPCD_CUDA_CHECK(cudaMemcpy(k.data(), keys_.get(), keys_.bytes(), cudaMemcpyDeviceToHost));
    return k;
  }

 private:
  ChainModel chain_;
  detail::HostExactScene ex_;
  detail::Stream stream_;
  DeviceBuffer<ChainModel> model_;
  DeviceBuffer<detail::ExactObstacle> obstacles_;
  DeviceBuffer<float> f_;
  DeviceBuffer<double> d_;
  DeviceBuffer<double> q_;
  DeviceBuffer<std::uint64_t> keys_;
  DeviceBuffer<unsigned long long> count_;
  detail::DeviceExactScene scene_;
  int n_ = 0;
};

/// Exact mode (issues 12 and 15), one scene: kernel-only throughput on distinct random
/// configurations against the sampled obstacle-culled kernel on the same configurations in the
/// same run, then end to end through GpuChecker (one check, the crossover, batches of 1e3..1e6
/// with double, float and page-locked rows) against the CPU Checker in exact mode. Every stage
/// compares its verdicts with the CPU's and sets rc on a difference.
class ExactRows {
 public:
  ExactRows(const std::string& name, const Loaded& sc, const GpuChecker& gpu, bool quick)
      : name_(name), sc_(sc), gpu_(gpu), cpu_(gpu.cpu()), quick_(quick), dof_(sc.robot.numDof()),
        big_(quick ? (1 << 18) : (1 << 20)), q_(randomConfigurations(sc.robot, static_cast<std::size_t>(big_), 4242)) {
    req_.method = Method::kExact;  // kNone, self-collision on
  }

  int run() {
    if (!kernelRows()) return rc_;
    cpuRows();
    singleCheckRow();
    pcieFloorRow();
    crossoverRow();
    for (int n : {1000, 10000, 100000, 1000000})
      if (n <= big_) batchRow(n);
    return rc_;
  }

 private:
  std::vector<double> prefix(const std::vector<double>& q, std::size_t n) const {
    return {q.begin(), q.begin() + static_cast<long>(n * static_cast<std::size_t>(dof_))};
  }
  int reps() const { return quick_ ? 5 : 11; }

  /// The kernel alone: default and variants (same keys required), verdicts and first pairs
  /// against the CPU on a prefix, free space. False when the scene's shapes stay on the CPU.
  bool kernelRows() {
    const ChainModel chain = detail::flattenRobot(sc_.robot);
    ExactBenchDevice ed(chain, sc_.scene);
    if (!ed.unsupported().empty()) {
      row(name_ + " exact kernel", "n/a", ed.unsupported());
      return false;
    }
    ed.upload(q_);
    unsigned long long doubles = 0;
    const double ms = ed.timeKernel(true, reps(), &doubles);
    const std::vector<std::uint64_t> keys = ed.keys();
    variantRow(ed, keys, doubles);
    const int n_check = quick_ ? 5000 : 20000;
    const std::vector<double> qc = prefix(q_, n_check);
    std::vector<PairHit> first(n_check);
    const std::vector<std::uint8_t> ref = cpu_.checkBatch(qc, first, req_, 0);
    int agree = 0, pair_agree = 0, colliding = 0;
    for (int i = 0; i < n_check; ++i) {
      agree += (keys[i] != kNoHit) == (ref[i] != 0);
      pair_agree += static_cast<std::uint32_t>(keys[i] >> 32) == pairCode(first[i]);
      colliding += ref[i];
    }
    if (agree != n_check || pair_agree != n_check) rc_ = 1;
    // Baseline in the same run: the sampled (kPoints) obstacle-culled kernel, first hit, on the
    // same distinct configurations.
    const HostPoints pts = detail::flattenScene(sc_.scene, Tuning::kTilePoints, Tuning::kWarpPoints);
    BenchDevice dev(chain, pts, static_cast<int>(sc_.scene.obstacles.size()));
    dev.upload(q_);
    const double ms_pts = dev.timeKernel(true, 2, true, reps());
    const double cps = big_ / (ms * 1e-3), cps_pts = big_ / (ms_pts * 1e-3);
    row(name_ + " exact kernel (FK + cull + float SAT + double re-decision), random distinct configs, B=" +
            std::to_string(big_),
        fmt(cps / 1e6, 4) + " M configs/s", fmt(ms, 4) + " ms median; " + fmt(cps / cps_pts, 3) +
            "x the sampled obstacle-culled kernel on the same configs (" + fmt(cps_pts / 1e6, 4) +
            " M configs/s, " + fmt(ms_pts, 4) + " ms); double passes " + std::to_string(doubles) + " (" +
            fmt(static_cast<double>(doubles) / big_, 3) + " per config); goal >= 1e9 configs/s (issue 15)");
    row(name_ + " exact kernel verdicts / first pairs vs CPU Checker kExact (prefix)",
        std::to_string(agree) + "/" + std::to_string(n_check) + " / " + std::to_string(pair_agree) + "/" +
            std::to_string(n_check),
        std::to_string(colliding) + " colliding on the CPU");
    freeSpaceRow(ed, dev, qc, ref);
    return true;
  }

  /// The kernel's pair code (envKey/selfKey order) of a CPU first pair; 0xffffffff when free.
  std::uint32_t pairCode(const PairHit& p) const {
    if (p.link < 0) return 0xffffffffu;
    const int O = static_cast<int>(sc_.scene.obstacles.size());
    const auto& links = sc_.robot.collisionLinks();
    const auto& I = sc_.robot.selfCollisionPairs();
    if (p.obstacle >= 0) {
      const int slot = static_cast<int>(std::find(links.begin(), links.end(), p.link) - links.begin());
      return static_cast<std::uint32_t>(slot * O + p.obstacle);
    }
    const int k = static_cast<int>(std::find(I.begin(), I.end(), std::make_pair(p.link, p.other_link)) - I.begin());
    return static_cast<std::uint32_t>(static_cast<int>(links.size()) * O + k);
  }

  /// The register-budget and FK-chain variants (exact_launch.h) on the same configurations.
  void variantRow(ExactBenchDevice& ed, const std::vector<std::uint64_t>& keys, unsigned long long doubles) {
    std::string variants;
    for (bool wc : {false, true})
      for (int mb : detail::kExactMinBlocksVariants) {
        unsigned long long dv = 0;
        const double msv = ed.timeKernel(true, reps(), &dv, mb, wc);
        const bool same_keys = ed.keys() == keys && dv == doubles;
        if (!same_keys) rc_ = 1;
        variants += (variants.empty() ? "" : ", ") + std::to_string(mb) + (wc ? "w" : "s") + ": " +
                    fmt(big_ / (msv * 1e-3) / 1e6, 4) + (same_keys ? "" : " (KEYS DIFFER)");
      }
    row(name_ + " exact kernel variants, M configs/s (min blocks per SM 1/3/4; s: chain by lane 0, w: by the warp)",
        variants,
        "default " + std::to_string(detail::kExactDefaultMinBlocks) + (detail::kExactDefaultWarpChain ? "w" : "s") +
            "; keys and double passes compared with the default's on the same configurations");
  }

  /// Free-space configurations only (every pair walked, no early exit), distinct ones replicated.
  void freeSpaceRow(ExactBenchDevice& ed, BenchDevice& dev, const std::vector<double>& qc,
                    const std::vector<std::uint8_t>& ref) {
    std::vector<double> free_q;
    for (std::size_t i = 0; i < ref.size(); ++i)
      if (!ref[i]) free_q.insert(free_q.end(), qc.begin() + static_cast<long>(i) * dof_, qc.begin() + static_cast<long>(i + 1) * dof_);
    if (free_q.empty()) return;
    const std::vector<double> fq = replicate(free_q, dof_, big_);
    unsigned long long doubles_free = 0;
    ed.upload(fq);
    const double msf = ed.timeKernel(true, reps(), &doubles_free);
    dev.upload(fq);
    const double msf_pts = dev.timeKernel(true, 2, true, reps());
    row(name_ + " exact kernel, free space (" + std::to_string(free_q.size() / dof_) + " distinct, replicated to B=" +
            std::to_string(big_) + ")",
        fmt(big_ / (msf * 1e-3) / 1e6, 4) + " M configs/s",
        fmt(msf, 4) + " ms; sampled obstacle-culled kernel " + fmt(big_ / (msf_pts * 1e-3) / 1e6, 4) +
            " M configs/s (" + fmt(msf_pts / msf, 3) + "x); double passes " + std::to_string(doubles_free));
  }

  /// The CPU Checker's checkBatch on all host threads and on one: the end-to-end baselines, and
  /// the reference verdicts of the first n_cpu configurations.
  void cpuRows() {
    n_cpu_ = quick_ ? 5000 : 20000;
    const std::vector<double> qc = prefix(q_, n_cpu_);
    auto t0 = Clock::now();
    ref_ = cpu_.checkBatch(qc, req_, 0);
    cpu_cps_ = n_cpu_ / (usSince(t0) * 1e-6);
    t0 = Clock::now();
    const std::vector<std::uint8_t> ref1 = cpu_.checkBatch(qc, req_, 1);
    cpu1_cps_ = n_cpu_ / (usSince(t0) * 1e-6);
    if (ref1 != ref_) rc_ = 1;
    row(name_ + " CPU Checker::checkBatch, exact, random", fmt(cpu_cps_ / 1e6, 4) + " M configs/s on " +
            std::to_string(hardwareThreads()) + " host threads",
        fmt(cpu1_cps_ / 1e6, 4) + " M configs/s on one thread (" + fmt(1e6 / cpu1_cps_, 4) + " us/config); " +
            std::to_string(n_cpu_) + " configurations");
  }

  /// One configuration through check(): the exact kernel's launch path against the CPU's check.
  void singleCheckRow() {
    int k = 0;
    auto next = [&] { return std::span<const double>(&q_[static_cast<std::size_t>(k++ % 64) * dof_], dof_); };
    const std::vector<double> us = timeCalls(2000, [&] { (void)gpu_.check(next(), req_); });
    k = 0;
    const std::vector<double> us_cpu = timeCalls(2000, [&] { (void)cpu_.check(next(), req_); });
    row(name_ + " check(), one random configuration, exact, end to end", fmt(median(us), 4) + " us median",
        "p99 " + fmt(percentile(us, 0.99), 4) + " us; CPU Checker::check exact " + fmt(median(us_cpu), 4) +
            " us median (one thread)");
  }

  /// PCIe's floor for the joint values: a pinned host-to-device copy of the largest batch's
  /// double rows, as fast as the bus takes it (what no end-to-end path can beat).
  void pcieFloorRow() {
    const std::size_t bytes = static_cast<std::size_t>(std::min(big_, 1000000)) * dof_ * sizeof(double);
    detail::PinnedBuffer<std::uint8_t> host(bytes);
    DeviceBuffer<std::uint8_t> devbuf(bytes);
    std::memset(host.get(), 0, bytes);
    const std::vector<double> us = timeCalls(10, [&] {
      MANIPCD_CUDA_CHECK(cudaMemcpy(devbuf.get(), host.get(), bytes, cudaMemcpyHostToDevice));
    });
    h2d_gbs_ = bytes / (median(us) * 1e-6) / 1e9;
    row(name_ + " PCIe host-to-device, pinned, " + fmt(bytes / 1e6, 4) + " MB", fmt(h2d_gbs_, 4) + " GB/s",
        "median of 10 cudaMemcpy; the floor of a batch's upload: 1e6 configurations take " +
            fmt(1e6 * dof_ * sizeof(double) / (h2d_gbs_ * 1e9) * 1e3, 4) + " ms as double, " +
            fmt(1e6 * dof_ * sizeof(float) / (h2d_gbs_ * 1e9) * 1e3, 4) + " ms as float");
  }

  /// The crossover checkBatchAuto goes by, and a check of its claim: both engines timed at a
  /// quarter of it and at four times it (the auto choice must be the faster at both).
  void crossoverRow() {
    const GpuChecker::Crossover& c = gpu_.crossover();
    std::string verify = "no crossover to verify";
    if (c.min_batch != SIZE_MAX) {
      verify.clear();
      for (std::size_t n : {std::max<std::size_t>(1, c.min_batch / 4), 4 * c.min_batch}) {
        if (n > static_cast<std::size_t>(big_)) continue;
        const std::vector<double> qn = prefix(q_, n);
        std::vector<std::uint8_t> vn(n);
        const double g = median(timeCalls(20, [&] { gpu_.checkBatch(qn, vn, req_); }));
        const double p = median(timeCalls(20, [&] { (void)cpu_.checkBatch(qn, req_, 0); }));
        const bool auto_gpu = n >= c.min_batch;
        const bool right = auto_gpu ? g <= p : p <= g;
        if (!right) rc_ = 1;
        verify += (verify.empty() ? "" : "; ") + std::string("B=") + std::to_string(n) + ": GPU " + fmt(g, 4) +
                  " us, CPU " + fmt(p, 4) + " us, auto takes the " + (auto_gpu ? "GPU" : "CPU") +
                  (right ? " (the faster)" : " (THE SLOWER)");
      }
    }
    row(name_ + " --backend auto crossover (GpuChecker::crossover), exact",
        c.min_batch == SIZE_MAX ? std::string("never") : "B >= " + std::to_string(c.min_batch), c.how + "; " + verify);
  }

  /// Batch n end to end: exact with double, float and page-locked rows, and the points method,
  /// against the CPU's verdicts (the float rows against the CPU's on their widened doubles).
  void batchRow(int n) {
    const std::vector<double> qb = prefix(q_, n);
    const int rounds = n >= 100000 ? 10 : 50;
    const int compared = std::min(n, n_cpu_);
    std::vector<std::uint8_t> v(n), vp(n);
    const std::vector<double> us = timeCalls(rounds, [&] { gpu_.checkBatch(qb, v, req_); });
    const std::uint64_t doubles = gpu_.lastDoublePasses();
    const std::vector<float> qf(qb.begin(), qb.end());
    std::vector<double> qpin = qb;
    std::vector<float> qfpin = qf;
    std::vector<std::uint8_t> vf(n), vpin(n, 2), vfpin(n, 2);
    const HostPin pin_q(qpin.data(), qpin.size() * sizeof(double)), pin_qf(qfpin.data(), qfpin.size() * sizeof(float)),
        pin_v(vpin.data(), vpin.size()), pin_vf(vfpin.data(), vfpin.size());
    const std::vector<double> us_f = timeCalls(rounds, [&] { gpu_.checkBatch(std::span<const float>(qf), vf, req_); });
    const std::vector<double> us_pin = timeCalls(rounds, [&] { gpu_.checkBatch(qpin, vpin, req_); });
    const std::vector<double> us_fpin =
        timeCalls(rounds, [&] { gpu_.checkBatch(std::span<const float>(qfpin), vfpin, req_); });
    Request pts_req = req_;
    pts_req.method = Method::kPoints;
    const std::vector<double> us_pts = timeCalls(rounds, [&] { gpu_.checkBatch(qb, vp, pts_req); });
    const std::vector<std::uint8_t> ref_f = cpu_.checkBatch(std::vector<double>(qf.begin(), qf.begin() + static_cast<long>(compared) * dof_), req_, 0);
    int same = 0, same_pin = 0, same_f = 0, same_pts = 0;
    for (int i = 0; i < compared; ++i) {
      same += v[i] == ref_[i];
      same_pin += vpin[i] == ref_[i];
      same_f += vf[i] == ref_f[i] && vfpin[i] == ref_f[i];
      same_pts += vp[i] == ref_[i];
    }
    if (same != compared || same_f != compared || same_pin != compared || !pin_q.pinned() || !pin_qf.pinned()) rc_ = 1;
    auto rate = [&](const std::vector<double>& t) { return n / (median(t) * 1e-6); };
    auto mps = [&](const std::vector<double>& t) { return fmt(rate(t) / 1e6, 4); };
    const std::string of = "/" + std::to_string(compared);
    row(name_ + " checkBatch(" + std::to_string(n) + "), random, exact, end to end: double / float / pinned double / pinned float",
        fmt(median(us), 4) + " / " + fmt(median(us_f), 4) + " / " + fmt(median(us_pin), 4) + " / " +
            fmt(median(us_fpin), 4) + " us median",
        mps(us) + " / " + mps(us_f) + " / " + mps(us_pin) + " / " + mps(us_fpin) + " M configs/s; PCIe floor " +
            fmt(n * dof_ * sizeof(double) / (h2d_gbs_ * 1e3), 4) + " / " +
            fmt(n * dof_ * sizeof(float) / (h2d_gbs_ * 1e3), 4) + " us (double / float); verdicts equal to the CPU's " +
            std::to_string(same) + of + ", pinned " + std::to_string(same_pin) + of + ", float (on the widened rows) " +
            std::to_string(same_f) + of + (pin_q.pinned() ? "" : "; NOT PINNED: " + pin_q.why()) +
            "; double passes " + std::to_string(doubles) + "; goal at 1e6: >= 300 M configs/s");
    row(name_ + " checkBatch(" + std::to_string(n) + "), random, end to end: exact / points",
        fmt(median(us), 4) + " / " + fmt(median(us_pts), 4) + " us median",
        "exact " + fmt(rate(us) / 1e6, 4) + " M configs/s = " + fmt(rate(us) / cpu_cps_, 3) + "x the CPU exact on " +
            std::to_string(hardwareThreads()) + " threads, " + fmt(rate(us) / cpu1_cps_, 3) + "x one thread; points kernel " +
            mps(us_pts) + " M configs/s, verdicts equal to the CPU's exact " + std::to_string(same_pts) + of);
  }

  const std::string name_;
  const Loaded& sc_;
  const GpuChecker& gpu_;
  const Checker& cpu_;
  const bool quick_;
  const int dof_, big_;
  const std::vector<double> q_;
  Request req_;
  int rc_ = 0;
  int n_cpu_ = 0;
  std::vector<std::uint8_t> ref_;
  double cpu_cps_ = 0, cpu1_cps_ = 0, h2d_gbs_ = 0;
};

int exactRows(const std::string& name, const Loaded& sc, const GpuChecker& gpu, bool quick) {
  return ExactRows(name, sc, gpu, quick).run();
}

/// One scene with the points method (paper IV-B/IV-C) on the GPU: verdicts against the CPU,
/// kernel-only rows, end-to-end single checks (graph, plain launch, resident) and batches, the
/// contact and certified paths, the batched Bullet dispatcher, the paper's loop; then the exact
/// rows. Rows whose results the GPU promises to equal the CPU's set rc on a difference; the
/// float kernel's verdicts may differ within its 1e-5 m band and are counted.
class SceneRows {
 public:
  SceneRows(const std::string& name, bool quick)
      : name_(name), quick_(quick), sc_(loadBuiltin(name)), dof_(sc_.robot.numDof()), cpu_(sc_.robot, sc_.scene),
        gpu_(sc_.robot, sc_.scene) {
    req_.method = Method::kPoints;  // kNone, self-collision on
  }

  int run() {
    const RobotModel& robot = sc_.robot;
    row(name_ + " points / link boxes / pairs in I",
        std::to_string(sc_.scene.numPoints()) + " / " + std::to_string(robot.collisionLinks().size()) + " / " +
            std::to_string(robot.selfCollisionPairs().size()),
        std::to_string(sc_.scene.obstacles.size()) + " obstacles");
    if (!gpu_.usesGpu()) {
      row(name_, "GPU unavailable", gpu_.status());
      return 1;
    }
    if (g_exact_only) return exactRows(name_, sc_, gpu_, quick_);
    verdictRow();
    {
      const ChainModel chain = detail::flattenRobot(robot);
      const HostPoints pts = detail::flattenScene(sc_.scene, Tuning::kTilePoints, Tuning::kWarpPoints);
      BenchDevice dev(chain, pts, static_cast<int>(sc_.scene.obstacles.size()));
      kernelRows(name_, dev, chain, pts.num_points, free_q_, pool_, quick_ ? 32768 : 262144);
    }
    singleCheckRows();
    smallBatchRows();
    contactRows();
    certifiedBatchRow();
    bulletRow();
    paperLoopRows();
    return rc_ | exactRows(name_, sc_, gpu_, quick_);
  }

 private:
  std::vector<double> rowOf(const std::vector<double>& q, int i) const {
    return {q.begin() + static_cast<long>(i) * dof_, q.begin() + static_cast<long>(i + 1) * dof_};
  }

  /// Random configurations: the CPU's verdicts, the free ones, and the GPU's verdicts on all.
  void verdictRow() {
    pool_ = randomConfigurations(sc_.robot, quick_ ? 4000 : 20000, 777);
    pool_n_ = static_cast<int>(pool_.size() / dof_);
    cpu_verdict_ = cpu_.checkBatch(pool_, req_, 0);
    int cpu_colliding = 0;
    for (int i = 0; i < pool_n_; ++i) {
      cpu_colliding += cpu_verdict_[i];
      if (!cpu_verdict_[i]) free_q_.insert(free_q_.end(), pool_.begin() + static_cast<long>(i) * dof_,
                                           pool_.begin() + static_cast<long>(i + 1) * dof_);
      else if (q_hit_.empty()) q_hit_ = rowOf(pool_, i);
    }
    q_free_ = rowOf(free_q_.empty() ? pool_ : free_q_, 0);
    if (q_hit_.empty()) q_hit_ = q_free_;
    std::vector<std::uint8_t> gv(pool_n_, 0xab);
    std::vector<BatchHit> hits(pool_n_);
    gpu_.checkBatch(pool_, gv, req_, hits);
    int agree = 0;
    for (int i = 0; i < pool_n_; ++i) agree += gv[i] == cpu_verdict_[i];
    row(name_ + " GPU vs CPU verdicts on random configs", std::to_string(agree) + "/" + std::to_string(pool_n_),
        std::to_string(cpu_colliding) + " colliding on the CPU; float kernel: differences within its 1e-5 m band are allowed");
  }

  /// One free configuration end to end: the captured graph, a plain launch, where the time goes,
  /// and the resident kernel.
  void singleCheckRows() {
    const std::vector<double> us = timeCalls(2000, [&] { (void)gpu_.check(q_free_, req_); });
    row(name_ + " check(), one free configuration, end to end", fmt(median(us), 3) + " us median",
        "p99 " + fmt(percentile(us, 0.99), 3) + " us; captured graph (copy node + kernel)");
    {
      setenv("MANIPCD_GPU_SINGLE_CHECK", "launch", 1);
      const GpuChecker by_launch(sc_.robot, sc_.scene);
      unsetenv("MANIPCD_GPU_SINGLE_CHECK");
      bool same = true;
      const std::vector<double> ul = timeCalls(2000, [&] { same = !by_launch.check(q_free_, req_).colliding && same; });
      if (!same) rc_ = 1;
      row(name_ + " check(), one free configuration, end to end, plain launch (boxes in the arguments)",
          fmt(median(ul), 3) + " us median",
          "p99 " + fmt(percentile(ul, 0.99), 3) + " us; the graph is " + fmt(median(ul) / median(us), 3) +
              "x faster; verdicts " + (same ? "free as on the CPU" : "DIFFER"));
    }
    {
      Request no_self = req_;
      no_self.self_collision = false;
      const std::vector<double> un = timeCalls(2000, [&] { (void)gpu_.check(q_free_, no_self); });
      const ChainModel chain = detail::flattenRobot(sc_.robot);
      detail::InlineBoxes boxes;
      const std::vector<double> uf = timeCalls(2000, [&] { detail::hostBoxes(chain, q_free_.data(), 0.0, boxes); });
      row(name_ + " check() without self-collision (no self-pair block) / host FK and boxes alone",
          fmt(median(un), 3) + " us / " + fmt(median(uf), 3) + " us median",
          "the launched check above minus these: the self pairs' and the points' share");
    }
    const_cast<GpuChecker&>(gpu_).setResident(true);
    bool same = true;
    const std::vector<double> ur = timeCalls(5000, [&] { same = !gpu_.check(q_free_, req_).colliding && same; });
    same = same && gpu_.check(q_hit_, req_).colliding == cpu_.check(q_hit_, req_).colliding;
    const_cast<GpuChecker&>(gpu_).setResident(false);
    if (!same) rc_ = 1;
    row(name_ + " check(), one free configuration, end to end, resident kernel (setResident)",
        fmt(median(ur), 3) + " us median",
        "p99 " + fmt(percentile(ur, 0.99), 3) + " us; " + fmt(median(us) / median(ur), 3) +
            "x the launched check; verdicts " + (same ? "as the CPU" : "DIFFER") + "; " + gpu_.status());
  }

  void smallBatchRows() {
    for (int kind = 0; kind < 2; ++kind) {
      const std::vector<double>& src = (kind == 0 && !free_q_.empty()) ? free_q_ : pool_;
      const std::vector<double> qb = replicate(src, dof_, 1024);
      std::vector<std::uint8_t> v(1024);
      for (bool cull : {true, false}) {
        const_cast<GpuChecker&>(gpu_).setCulling(cull);
        const std::vector<double> us = timeCalls(300, [&] { gpu_.checkBatch(qb, v, req_); });
        row(name_ + " checkBatch(1024), " + (kind == 0 ? "free space" : "random") + ", verdicts, end to end" +
                (cull ? ", culling" : ", brute force"),
            fmt(median(us), 3) + " us median", "p99 " + fmt(percentile(us, 0.99), 3) + " us");
      }
    }
    const_cast<GpuChecker&>(gpu_).setCulling(true);
  }

  /// Contacts and certified mode: the device filters, the CPU decides (results equal the CPU's).
  void contactRows() {
    const char* what[] = {"colliding config, all contacts", "free config, certified verdict",
                          "colliding config, certified, all contacts"};
    for (int mode = 0; mode < 3; ++mode) {
      Request r = req_;
      r.contacts = mode == 1 ? ContactMode::kNone : ContactMode::kAll;
      r.certified = mode >= 1;
      const std::vector<double>& qq = mode == 1 ? q_free_ : q_hit_;
      std::vector<double> tg, tc;
      bool same = true;
      for (int c = 0; c < 510; ++c) {
        auto t0 = Clock::now();
        const Result a = gpu_.check(qq, r);
        const double ug = usSince(t0);
        t0 = Clock::now();
        const Result b = cpu_.check(qq, r);
        const double uc = usSince(t0);
        if (c >= 10) {
          tg.push_back(ug);
          tc.push_back(uc);
        }
        same = same && a.colliding == b.colliding && a.pairs.size() == b.pairs.size() && a.contacts.size() == b.contacts.size();
      }
      if (!same) rc_ = 1;
      row(name_ + " check(), " + what[mode] + ", GPU filter + CPU decision", fmt(median(tg), 3) + " us median",
          "CPU indexed " + fmt(median(tc), 3) + " us (" + fmt(median(tc) / median(tg), 3) + "x); results " +
              (same ? "equal" : "DIFFER"));
    }
  }

  void certifiedBatchRow() {
    Request r = req_;
    r.certified = true;
    const int n = std::min(quick_ ? 2048 : 8192, pool_n_);
    const std::vector<double> qb(pool_.begin(), pool_.begin() + static_cast<long>(n) * dof_);
    std::vector<std::uint8_t> v(n);
    std::vector<double> tg;
    for (int c = 0; c < 6; ++c) {
      const auto t0 = Clock::now();
      gpu_.checkBatch(qb, v, r);
      if (c >= 1) tg.push_back(usSince(t0));
    }
    const auto t0 = Clock::now();
    const std::vector<std::uint8_t> vc = cpu_.checkBatch(qb, r, 1);
    const double uc = usSince(t0);
    int cert_agree = 0, cert_hits = 0;
    for (int i = 0; i < n; ++i) {
      cert_agree += v[i] == vc[i];
      cert_hits += vc[i];
    }
    if (cert_agree != n) rc_ = 1;
    row(name_ + " checkBatch(" + std::to_string(n) + "), random, certified", fmt(median(tg) / 1e3, 4) + " ms",
        "CPU indexed, one thread: " + fmt(uc / 1e3, 4) + " ms (" + fmt(uc / median(tg), 3) + "x); verdicts equal " +
            std::to_string(cert_agree) + "/" + std::to_string(n) + ", " + std::to_string(cert_hits) +
            " colliding (CPU confirms those)");
  }

  /// Bullet: one collision step of ManipulatorWorld, plain vs batched GPU dispatcher.
  void bulletRow() {
    ManipulatorWorld w_cpu(sc_.robot, sc_.scene);
    ManipulatorWorldOptions o;
    o.gpu_dispatch = true;
    ManipulatorWorld w_gpu(sc_.robot, sc_.scene, o);
    std::vector<double> tc, tg;
    int same = 0, steps = 0;
    std::size_t pairs = 0;
    for (int i = 0; i < std::min(pool_n_, 400); ++i) {
      const std::span<const double> qi(&pool_[static_cast<std::size_t>(i) * dof_], dof_);
      w_cpu.setConfiguration(qi);
      w_gpu.setConfiguration(qi);
      auto t0 = Clock::now();
      w_cpu.step();
      const double uc = usSince(t0);
      t0 = Clock::now();
      w_gpu.step();
      const double ug = usSince(t0);
      if (i >= 20) {
        tc.push_back(uc);
        tg.push_back(ug);
      }
      pairs += w_gpu.gpuDispatcher()->lastStep().pairs;
      ++steps;
      same += w_cpu.contacts().size() == w_gpu.contacts().size() && w_cpu.collidingPairs().size() == w_gpu.collidingPairs().size();
    }
    if (same != steps) rc_ = 1;
    row(name_ + " ManipulatorWorld::step(), btGpuCollisionDispatcher (one launch per step)",
        fmt(median(tg), 3) + " us median",
        "plain dispatcher " + fmt(median(tc), 3) + " us (" + fmt(median(tc) / median(tg), 3) + "x); " +
            fmt(static_cast<double>(pairs) / steps, 3) + " pairs/step on the GPU; contacts equal " + std::to_string(same) +
            "/" + std::to_string(steps) + (w_gpu.gpuDispatcher()->usesGpu() ? "" : "; GPU NOT USED"));
  }

  /// The paper's loop: 100 iterations over the scene's trajectory (or random configurations).
  std::vector<double> loopConfigurations(std::string* src) const {
    std::vector<double> loop;
    *src = "random configurations";
    if (sc_.scene.trajectory) {
      try {
        const std::vector<double> t = loadTrajectoryRows(*sc_.scene.trajectory, sc_.robot);
        const std::size_t rows = t.size() / dof_;
        for (std::size_t i = 0; i < 100; ++i)
          loop.insert(loop.end(), t.begin() + (i % rows) * dof_, t.begin() + (i % rows + 1) * dof_);
        *src = "trajectory " + sc_.scene.trajectory->filename().string();
      } catch (const std::exception& e) {
        std::cout << "  (trajectory not used: " << e.what() << ")" << std::endl;
        loop.clear();
      }
    }
    if (loop.empty()) loop = randomConfigurations(sc_.robot, 100, 778);
    return loop;
  }

  void paperLoopRows() {
    std::string loop_src;
    const std::vector<double> loop = loopConfigurations(&loop_src);
    std::vector<double> t_cpu, t_cpu_index, t_gpu, t_batch;
    int loop_agree = 0, loop_hits = 0;
    std::vector<std::uint8_t> lv(100);
    Request naive = req_;
    naive.use_index = false;  // Algorithm 1 as written: every sample against every link box
    auto at = [&](int i) { return std::span<const double>(&loop[static_cast<std::size_t>(i) * dof_], dof_); };
    for (int rep = 0; rep < 11; ++rep) {
      std::vector<int> cv(100), gvv(100);
      auto t0 = Clock::now();
      for (int i = 0; i < 100; ++i) cv[i] = cpu_.check(at(i), naive).colliding;
      t_cpu.push_back(usSince(t0));
      t0 = Clock::now();
      for (int i = 0; i < 100; ++i) cv[i] &= cpu_.check(at(i), req_).colliding;
      t_cpu_index.push_back(usSince(t0));
      t0 = Clock::now();
      for (int i = 0; i < 100; ++i) gvv[i] = gpu_.check(at(i), req_).colliding;
      t_gpu.push_back(usSince(t0));
      t0 = Clock::now();
      gpu_.checkBatch(loop, lv, req_);
      t_batch.push_back(usSince(t0));
      if (rep == 0)
        for (int i = 0; i < 100; ++i) {
          loop_agree += cv[i] == gvv[i] && cv[i] == lv[i];
          loop_hits += cv[i];
        }
    }
    const double c = median(t_cpu), ci = median(t_cpu_index), g = median(t_gpu), b = median(t_batch);
    row(name_ + " paper loop, 100 iterations, CPU Checker kPoints naive (use_index = false)", fmt(c / 1e3, 4) + " ms",
        loop_src + ", " + std::to_string(loop_hits) + " colliding; one core");
    row(name_ + " paper loop, 100 iterations, CPU Checker kPoints with its point index", fmt(ci / 1e3, 4) + " ms",
        "for reference: not Algorithm 1");
    row(name_ + " paper loop, 100 iterations, GPU check() each", fmt(g / 1e3, 4) + " ms",
        fmt(c / g, 3) + "x the naive CPU; verdicts equal " + std::to_string(loop_agree) + "/100 (float kernel band)");
    row(name_ + " paper loop, 100 iterations, GPU checkBatch(100)", fmt(b / 1e3, 4) + " ms",
        fmt(c / b, 3) + "x the naive CPU, " + fmt(ci / b, 3) + "x the indexed CPU");
  }

  const std::string name_;
  const bool quick_;
  const Loaded sc_;
  const int dof_;
  const Checker cpu_;
  const GpuChecker gpu_;
  Request req_;
  int rc_ = 0;
  std::vector<double> pool_, free_q_, q_free_, q_hit_;
  int pool_n_ = 0;
  std::vector<std::uint8_t> cpu_verdict_;
};

/// GpuChecker::updatePointCloud (issue 15: goal <= 1 ms for 300,000 points including the
/// upload): scene 2 plus a 300,000-point cloud on a table top, two frames alternating so every
/// update moves every point; in the same run the CPU Checker's own update and the deferred CPU
/// index rebuild that the first CPU-answered request after an update pays (cpu() here);
/// verdicts after the update against a fresh checker.
int cloudUpdateRow(bool quick) {
  const Loaded sc = loadBuiltin("scene2");
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto frame = [&](double shift) {
    PointsSoA p;
    p.reserve(300000);
    for (int r = 0; r < 500; ++r)
      for (int c = 0; c < 600; ++c)
        p.push_back(Vec3(0.35 + 0.4 * c / 600 + shift + 0.0005 * u(rng), -0.4 + 0.8 * r / 500 + 0.0005 * u(rng),
                         0.05 + 0.001 * u(rng)));
    return p;
  };
  const PointsSoA frames[2] = {frame(0.0), frame(0.01)};
  Scene scene = sc.scene;
  scene.obstacles.push_back(makePointCloudObstacle("scan", frames[0], 0.0));
  const int cloud = static_cast<int>(scene.obstacles.size()) - 1;
  GpuChecker gpu(sc.robot, scene);
  Checker cpu(sc.robot, scene);
  const int reps = quick ? 10 : 50;
  std::vector<double> tg, tc, tl;
  for (int r = 0; r < reps + 2; ++r) {
    auto t0 = Clock::now();
    gpu.updatePointCloud(cloud, frames[r % 2]);
    const double ug = usSince(t0);
    t0 = Clock::now();
    (void)gpu.cpu();  // the deferred index rebuild
    const double ul = usSince(t0);
    t0 = Clock::now();
    cpu.updatePointCloud(cloud, frames[r % 2]);
    if (r >= 2) {  // the first two grow the buffers
      tg.push_back(ug);
      tl.push_back(ul);
      tc.push_back(usSince(t0));
    }
  }
  // Where the update's time goes: the host's flattening into float tiles, and the upload of
  // those floats from pageable memory (the rest is the checks and the copy of the doubles).
  detail::HostPoints flat;
  std::vector<double> tf, tu;
  detail::DeviceBuffer<float> dev_points;
  for (int r = 0; r < 7; ++r) {
    auto t0 = Clock::now();
    detail::flattenScene(gpu.cpu().scene(), detail::Tuning::kTilePoints, detail::Tuning::kWarpPoints, flat);
    tf.push_back(usSince(t0));
    dev_points.resize(flat.x.size());
    t0 = Clock::now();
    for (const std::vector<float>* a : {&flat.x, &flat.y, &flat.z})
      MANIPCD_CUDA_CHECK(cudaMemcpy(dev_points.get(), a->data(), a->size() * sizeof(float), cudaMemcpyHostToDevice));
    tu.push_back(usSince(t0));
  }
  Scene fresh_scene = sc.scene;
  fresh_scene.obstacles.push_back(makePointCloudObstacle("scan", frames[(reps + 1) % 2], 0.0));
  const Checker fresh(sc.robot, fresh_scene);
  Request pts;
  pts.method = Method::kPoints;
  const std::vector<double> q = randomConfigurations(sc.robot, 1000, 16);
  std::vector<std::uint8_t> v(1000);
  gpu.checkBatch(q, v, pts);
  const std::vector<std::uint8_t> ref = fresh.checkBatch(q, pts, 0);
  int same = 0;
  for (int i = 0; i < 1000; ++i) same += v[i] == ref[i];
  row("GpuChecker::updatePointCloud, scene 2 + 300,000 points", fmt(median(tg) / 1e3, 4) + " ms median",
      "p90 " + fmt(percentile(tg, 0.9) / 1e3, 4) + " ms; of which the host's flattening " + fmt(median(tf) / 1e3, 4) +
          " ms and the float upload from pageable memory " + fmt(median(tu) / 1e3, 4) + " ms (timed alone); not included, paid by the first CPU-answered request "
          "after it: the CPU index rebuild " + fmt(median(tl) / 1e3, 4) + " ms median (Checker::updatePointCloud " +
          fmt(median(tc) / 1e3, 4) + " ms) on one host core; points-method verdicts after it equal a fresh "
          "checker's " + std::to_string(same) + "/1000 (float kernel band); goal <= 1 ms; " + gpu.status());
  return gpu.usesGpu() ? 0 : 1;
}

/// Issue 15, contacts on the device: GpuChecker::check with contacts = kAll (the device classifies
/// the samples, the CPU decides what the mode needs) against Checker::check on one host thread,
/// scene 2's robot and one cloud of 1e5 or 1e6 points (the scale study's slab), at random
/// configurations whose links meet the cloud, self-collision off, the two interleaved; kPerPair
/// and the three-step compaction in the note. Every result is compared field by field (a
/// difference fails the run). Goal: the GPU at least as fast.
int cloudContactsRow(const std::string& name, bool quick) {
  if (name != "scene2") return 0;  // the cloud is placed for scene 2's robot
  const Loaded sc = loadBuiltin(name);
  auto same = [](const Result& a, const Result& b) {  // every field of every pair and contact
    auto pair_eq = [](const PairHit& x, const PairHit& y) { return x.link == y.link && x.obstacle == y.obstacle && x.other_link == y.other_link; };
    auto contact_eq = [](const Contact& x, const Contact& y) {
      return x.link == y.link && x.obstacle == y.obstacle && x.other_link == y.other_link && x.point == y.point && x.p_W == y.p_W &&
             x.normal_W == y.normal_W && x.depth == y.depth;
    };
    return a.colliding == b.colliding && std::ranges::equal(a.pairs, b.pairs, pair_eq) && std::ranges::equal(a.contacts, b.contacts, contact_eq);
  };
  int rc = 0;
  for (std::size_t n : {std::size_t{100000}, std::size_t{1000000}}) {
    std::mt19937_64 rng(20);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PointsSoA pts;
    for (std::size_t i = 0; i < n; ++i) pts.push_back(Vec3(0.2 + 0.5 * u(rng), -0.4 + 0.8 * u(rng), 0.3 * u(rng) * u(rng)));
    Scene scene = sc.scene;
    scene.obstacles = {makePointCloudObstacle("scan", std::move(pts), 0.0)};
    const Checker cpu(sc.robot, scene);
    const GpuChecker gpu(sc.robot, scene);
    setenv("MANIPCD_GPU_CLASSIFY", "three-step", 1);  // the other compaction, timed beside
    const GpuChecker gpu3(sc.robot, scene);
    unsetenv("MANIPCD_GPU_CLASSIFY");
    // Self-collision off: its CPU tests are the same code on both sides, and would only add to both.
    Request all, per_pair, verdict;
    all.method = per_pair.method = verdict.method = Method::kPoints;
    all.self_collision = per_pair.self_collision = verdict.self_collision = false;
    all.contacts = ContactMode::kAll;
    per_pair.contacts = ContactMode::kPerPair;
    const std::size_t dof = static_cast<std::size_t>(sc.robot.numDof());
    const std::vector<double> pool = randomConfigurations(sc.robot, 4000, 21);
    std::vector<std::vector<double>> qs;
    for (std::size_t i = 0; (i + 1) * dof <= pool.size() && qs.size() < (quick ? 16u : 48u); ++i) {
      std::vector<double> q(pool.begin() + static_cast<long>(i * dof), pool.begin() + static_cast<long>((i + 1) * dof));
      if (cpu.check(q, verdict).colliding) qs.push_back(std::move(q));
    }
    const int reps = quick ? 3 : 11;
    // Times[k]: GPU all, CPU all, GPU per pair, CPU per pair, GPU all with three steps.
    std::vector<double> t[5];
    std::vector<std::vector<double>> per_config_g(qs.size()), per_config_c(qs.size());
    int equal = 0, contacts = 0;
    for (int rep = 0; rep <= reps; ++rep)
      for (std::size_t i = 0; i < qs.size(); ++i) {
        double us[5];
        auto timed = [&](const auto& checker, const Request& r, double& out) {
          const auto t0 = Clock::now();
          Result res = checker.check(qs[i], r);
          out = usSince(t0);
          return res;
        };
        const Result a = timed(gpu, all, us[0]), b = timed(cpu, all, us[1]), a1 = timed(gpu, per_pair, us[2]),
                     b1 = timed(cpu, per_pair, us[3]), a3 = timed(gpu3, all, us[4]);
        if (rep == 0) {  // the first round warms up, and is the one compared
          equal += same(a, b) && same(a1, b1) && same(a3, b);
          contacts += static_cast<int>(b.contacts.size());
          continue;
        }
        for (int k = 0; k < 5; ++k) t[k].push_back(us[k]);
        per_config_g[i].push_back(us[0]);
        per_config_c[i].push_back(us[1]);
      }
    int gpu_wins = 0;
    for (std::size_t i = 0; i < qs.size(); ++i) gpu_wins += median(per_config_g[i]) <= median(per_config_c[i]);
    const int checks = static_cast<int>(qs.size());
    if (equal != checks || !gpu.usesGpu() || qs.empty()) rc = 1;
    row("scene 2 + " + std::to_string(n) + "-point cloud: check(), contacts = all, no self-collision, configurations "
            "meeting the cloud, GPU classification + CPU decision",
        qs.empty() ? std::string("no colliding configuration") : fmt(median(t[0]), 4) + " us median",
        qs.empty() ? "" : "CPU Checker::check (one thread, indexed) " + fmt(median(t[1]), 4) + " us median: GPU " +
            fmt(median(t[1]) / median(t[0]), 3) + "x the CPU's speed, faster on " + std::to_string(gpu_wins) + "/" +
            std::to_string(checks) + " configurations; per pair: GPU " + fmt(median(t[2]), 4) + " us, CPU " +
            fmt(median(t[3]), 4) + " us (" + fmt(median(t[3]) / median(t[2]), 3) + "x); three-step compaction "
            "(MANIPCD_GPU_CLASSIFY) " + fmt(median(t[4]), 4) + " us; " + std::to_string(checks) + " configurations x " +
            std::to_string(reps) + " rounds, " + fmt(static_cast<double>(contacts) / checks, 4) +
            " contacts per configuration on average; results equal field by field " + std::to_string(equal) + "/" +
            std::to_string(checks) + (gpu.usesGpu() ? "" : "; GPU NOT USED: " + gpu.status()));
  }
  return rc;
}

int runScene(const std::string& name, bool quick) {
  std::cout << "== " << name << " ==" << std::endl;
  const int rc = SceneRows(name, quick).run();
  return rc | cloudContactsRow(name, quick);  // after the scene's rows
}

}  // namespace

int manipcd::gpu::runGpuBench(const std::vector<std::string>& args) {
  bool synthetic = false, quick = false;
  std::vector<std::string> scenes;
  std::string out;
  CLI::App app("manipcd_gpu_bench: ceilings, kernels, end-to-end latencies and batches on the GPU", "manipcd_gpu_bench");
  app.add_flag("--synthetic", synthetic, "the built-in 6R arm and 18060 random box-surface points (no assets)");
  app.add_option("--scene", scenes, "a built-in scene (scene1, scene2, scene3); repeatable");
  app.add_flag("--quick", quick, "smaller batches and fewer repeats");
  app.add_flag("--exact-only", g_exact_only, "each scene's exact-mode rows alone");
  app.add_option("--out", out, "also write the table to this markdown file");
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is 0; a bad argument 2, as before CLI11
  }
  if (!synthetic && scenes.empty()) scenes = {"scene1", "scene2", "scene3"};
  std::string why;
  if (!gpuAvailable(&why)) {
    std::cerr << "manipcd_gpu_bench: " << why << "\n";
    return 1;
  }
  int rc = 0;
  try {
    cudaDeviceProp prop{};
    MANIPCD_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    int clock_khz = 0;
    cudaDeviceGetAttribute(&clock_khz, cudaDevAttrClockRate, 0);
    row("device", gpuDescription(), "max SM clock " + fmt(clock_khz / 1e6, 4) + " GHz");
    if (!g_exact_only) {
    std::cout << "== ceilings ==" << std::endl;
    const double ffma = bench::measureFfmaRate(prop.multiProcessorCount);
    row("FFMA issue rate (measured)", fmt(ffma / 1e12, 4) + "e12 FFMA/s",
        "datasheet-style count: SMs x 128 lanes x clock = " +
            fmt(prop.multiProcessorCount * 128.0 * clock_khz * 1e3 / 1e12, 4) + "e12");
    row("point-test ceiling from the count (12 instr/test: 9 FFMA + 3 FMNMX)", fmt(ffma / 12 / 1e12, 4) + "e12 tests/s");
    g_roofline = bench::measurePointTestRoofline(prop.multiProcessorCount, 6);
    row("point-test roofline (measured: inner loop alone, boxes in shared)", fmt(g_roofline / 1e12, 4) + "e12 tests/s",
        fmt(100.0 * g_roofline / (ffma / 12), 3) + "% of the count");
    const bench::LaunchLatency ll = bench::measureLaunchLatency();
    row("empty kernel: launch + cudaStreamSynchronize", fmt(ll.sync_us, 3) + " us median",
        "launch + spin on a mapped pinned flag: " + fmt(ll.flag_us, 3) + " us; graph launch + sync: " +
            fmt(ll.graph_us, 3) + " us");
    const bench::KernelProbes kp = bench::measureKernelProbes();
    row("kernel probes, device time (events), 9 blocks x 256",
        "empty " + fmt(kp.empty_us, 3) + " us",
        "1.5 KB argument " + fmt(kp.big_param_us, 3) + "; 1.6 KB stack " + fmt(kp.stack_us, 3) + "; 8 KB shared " +
            fmt(kp.shared_us, 3) + "; 500 unrolled FFMA " + fmt(kp.code_us, 3) + "; 7 double sincos " +
            fmt(kp.fk_us, 3) + " us");
    const double bw = bench::measureCopyBandwidth(std::size_t{1} << 30);
    row("copy bandwidth (measured, read + write)", fmt(bw / 1e12, 4) + " TB/s",
        "points of scene 2 are 217 KB: the kernel is compute-bound");
    }
    if (synthetic) rc |= runSynthetic();
    if (!scenes.empty()) rc |= cloudUpdateRow(quick);
    for (const std::string& s : scenes) {
      try {
        rc |= runScene(s, quick);
      } catch (const std::exception& e) {
        row(s, "failed", e.what());
        rc |= 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "manipcd_gpu_bench: " << e.what() << "\n";
    rc = 1;
  }
  std::ostringstream md;
  md << "| item | value | note |\n| --- | --- | --- |\n";
  for (const Row& r : g_rows) md << "| " << r.item << " | " << r.value << " | " << r.note << " |\n";
  std::cout << "\n" << md.str();
  if (!out.empty()) std::ofstream(out) << md.str();
  return rc;
}
