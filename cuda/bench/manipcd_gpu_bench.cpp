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
#include "manipcd/bullet/CollisionDispatch/btManipulatorWorld.h"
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
    auto up = []<typename T>(DeviceBuffer<T>& d, const std::vector<T>& s) {
      d.resize(s.size());
      MANIPCD_CUDA_CHECK(cudaMemcpy(d.get(), s.data(), d.bytes(), cudaMemcpyHostToDevice));
    };
    up(x_, pts.x);
    up(y_, pts.y);
    up(z_, pts.z);
    up(wb_, pts.warp_bounds);
    up(ob_, pts.obstacle_begin);
    up(obb_, pts.obstacle_bounds);
    scene_ = {x_.get(), y_.get(), z_.get(), wb_.get(), ob_.get(), obb_.get(), num_obstacles, pts.num_points,
              pts.num_tiles};
    detail::reserveKernelStack();
    ticket_.resize(1);
    MANIPCD_CUDA_CHECK(cudaMemset(ticket_.get(), 0, sizeof(unsigned)));
    host_keys_.resize(1);
  }

  void upload(const std::vector<double>& q) {
    n_ = static_cast<int>(q.size() / std::max(1, chain_.num_dof));
    q_.resize(q.size());
    MANIPCD_CUDA_CHECK(cudaMemcpy(q_.get(), q.data(), q_.bytes(), cudaMemcpyHostToDevice));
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
    auto up = []<typename T>(DeviceBuffer<T>& d, const std::vector<T>& v) {
      d.resize(v.size());
      if (!v.empty()) MANIPCD_CUDA_CHECK(cudaMemcpy(d.get(), v.data(), d.bytes(), cudaMemcpyHostToDevice));
    };
    up(obstacles_, ex_.obstacles);
    up(f_, ex_.data_f);
    up(d_, ex_.data_d);
    scene_ = {obstacles_.get(), static_cast<int>(ex_.obstacles.size()), {f_.get(), ex_.nv, ex_.nf, ex_.ne},
              {d_.get(), ex_.nv, ex_.nf, ex_.ne}};
    count_.resize(1);
  }
  const std::string& unsupported() const { return ex_.unsupported; }

  void upload(const std::vector<double>& q) {
    n_ = static_cast<int>(q.size() / std::max(1, chain_.num_dof));
    q_.resize(q.size());
    MANIPCD_CUDA_CHECK(cudaMemcpy(q_.get(), q.data(), q_.bytes(), cudaMemcpyHostToDevice));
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

/// Exact mode (issue 12): kernel-only throughput on distinct random configurations against the
/// sampled obstacle-culled kernel on the same configurations in the same run, then end to end
/// through GpuChecker::checkBatch against the CPU Checker (all host cores) in exact mode.
int exactRows(const std::string& name, const Loaded& sc, const GpuChecker& gpu, bool quick) {
  const RobotModel& robot = sc.robot;
  const int dof = robot.numDof();
  const Checker& cpu = gpu.cpu();
  const int big = quick ? (1 << 18) : (1 << 20);
  const std::vector<double> q = randomConfigurations(robot, static_cast<std::size_t>(big), 4242);
  Request req;  // kExact, kNone, self-collision on
  req.method = Method::kExact;
  const ChainModel chain = detail::flattenRobot(robot);
  int rc = 0;
  {
    ExactBenchDevice ed(chain, sc.scene);
    if (!ed.unsupported().empty()) {
      row(name + " exact kernel", "n/a", ed.unsupported());
      return 0;
    }
    ed.upload(q);
    unsigned long long doubles = 0;
    const double ms = ed.timeKernel(true, quick ? 5 : 11, &doubles);
    const double cps = big / (ms * 1e-3);
    // The keys against the CPU on a prefix (the CPU's first pair, in the same code order).
    const std::vector<std::uint64_t> keys = ed.keys();
    // The register-budget variants (exact_launch.h) on the same configurations: same keys, time.
    std::string variants;
    for (bool wc : {false, true})
      for (int mb : detail::kExactMinBlocksVariants) {
        unsigned long long dv = 0;
        const double msv = ed.timeKernel(true, quick ? 5 : 11, &dv, mb, wc);
        const bool same_keys = ed.keys() == keys && dv == doubles;
        if (!same_keys) rc = 1;
        variants += (variants.empty() ? "" : ", ") + std::to_string(mb) + (wc ? "w" : "s") + ": " +
                    fmt(big / (msv * 1e-3) / 1e6, 4) + (same_keys ? "" : " (KEYS DIFFER)");
      }
    row(name + " exact kernel variants, M configs/s (min blocks per SM 1/3/4; s: chain by lane 0, w: by the warp)",
        variants,
        "default " + std::to_string(detail::kExactDefaultMinBlocks) + (detail::kExactDefaultWarpChain ? "w" : "s") +
            "; keys and double passes compared with the default's on the same configurations");
    const int n_check = quick ? 5000 : 20000;
    const std::vector<double> qc(q.begin(), q.begin() + static_cast<long>(n_check) * dof);
    const std::vector<std::uint8_t> ref = cpu.checkBatch(qc, req, 0);
    int agree = 0, colliding = 0;
    for (int i = 0; i < n_check; ++i) {
      agree += (keys[i] != kNoHit) == (ref[i] != 0);
      colliding += ref[i];
    }
    if (agree != n_check) rc = 1;
    // First pairs too: the CPU's first colliding pair (Checker::check) as the kernel's pair code.
    int pair_agree = 0;
    {
      const int O = static_cast<int>(sc.scene.obstacles.size());
      const auto& links = robot.collisionLinks();
      const auto& I = robot.selfCollisionPairs();
      std::vector<std::uint32_t> cpu_code(n_check, 0xffffffffu);
      parallelChunks(static_cast<std::size_t>(n_check), 0, [&](std::size_t lo, std::size_t hi) {
          for (int i = static_cast<int>(lo); i < static_cast<int>(hi); ++i) {
            const Result r = cpu.check(std::span<const double>(&qc[static_cast<std::size_t>(i) * dof], dof), req);
            if (r.pairs.empty()) continue;
            const PairHit& p = r.pairs.front();
            if (p.obstacle >= 0) {
              const int slot = static_cast<int>(std::find(links.begin(), links.end(), p.link) - links.begin());
              cpu_code[i] = static_cast<std::uint32_t>(slot * O + p.obstacle);
            } else {
              const int k = static_cast<int>(std::find(I.begin(), I.end(), std::make_pair(p.link, p.other_link)) - I.begin());
              cpu_code[i] = static_cast<std::uint32_t>(static_cast<int>(links.size()) * O + k);
            }
          }
        });
      for (int i = 0; i < n_check; ++i) pair_agree += static_cast<std::uint32_t>(keys[i] >> 32) == cpu_code[i];
      if (pair_agree != n_check) rc = 1;
    }
    // Baseline in the same run: the sampled (kPoints) obstacle-culled kernel, first hit, on the
    // same distinct configurations.
    const HostPoints pts = detail::flattenScene(sc.scene, Tuning::kTilePoints, Tuning::kWarpPoints);
    BenchDevice dev(chain, pts, static_cast<int>(sc.scene.obstacles.size()));
    dev.upload(q);
    const double ms_pts = dev.timeKernel(true, 2, true, quick ? 5 : 11);
    const double cps_pts = big / (ms_pts * 1e-3);
    unsigned long long doubles_free = 0;
    row(name + " exact kernel (FK + cull + float SAT + double re-decision), random distinct configs, B=" +
            std::to_string(big),
        fmt(cps / 1e6, 4) + " M configs/s", fmt(ms, 4) + " ms median; " + fmt(cps / cps_pts, 3) +
            "x the sampled obstacle-culled kernel on the same configs (" + fmt(cps_pts / 1e6, 4) +
            " M configs/s, " + fmt(ms_pts, 4) + " ms); double passes " + std::to_string(doubles) + " (" +
            fmt(static_cast<double>(doubles) / big, 3) + " per config); goal >= 300 M configs/s");
    row(name + " exact kernel verdicts / first pairs vs CPU Checker kExact (prefix)",
        std::to_string(agree) + "/" + std::to_string(n_check) + " / " + std::to_string(pair_agree) + "/" +
            std::to_string(n_check),
        std::to_string(colliding) + " colliding on the CPU");
    // Free-space configurations only (every pair walked, no early exit), distinct.
    std::vector<double> free_q;
    for (int i = 0; i < n_check; ++i)
      if (!ref[i]) free_q.insert(free_q.end(), qc.begin() + static_cast<long>(i) * dof, qc.begin() + static_cast<long>(i + 1) * dof);
    if (!free_q.empty()) {
      const std::vector<double> fq = replicate(free_q, dof, big);
      ed.upload(fq);
      const double msf = ed.timeKernel(true, quick ? 5 : 11, &doubles_free);
      dev.upload(fq);
      const double msf_pts = dev.timeKernel(true, 2, true, quick ? 5 : 11);
      row(name + " exact kernel, free space (" + std::to_string(free_q.size() / dof) + " distinct, replicated to B=" +
              std::to_string(big) + ")",
          fmt(big / (msf * 1e-3) / 1e6, 4) + " M configs/s",
          fmt(msf, 4) + " ms; sampled obstacle-culled kernel " + fmt(big / (msf_pts * 1e-3) / 1e6, 4) +
              " M configs/s (" + fmt(msf_pts / msf, 3) + "x); double passes " + std::to_string(doubles_free));
    }
  }
  // End to end through the public API: exact-mode checkBatch and the points method's checkBatch
  // at B = 1e3 .. 1e6 against the CPU Checker in exact mode (its checkBatch on all host threads,
  // and one thread), all on the same random configurations.
  {
    const int n_cpu = quick ? 5000 : 20000;
    const std::vector<double> qc(q.begin(), q.begin() + static_cast<long>(n_cpu) * dof);
    auto t0 = Clock::now();
    const std::vector<std::uint8_t> ref = cpu.checkBatch(qc, req, 0);
    const double cpu_cps = n_cpu / (usSince(t0) * 1e-6);
    t0 = Clock::now();
    const std::vector<std::uint8_t> ref1 = cpu.checkBatch(qc, req, 1);
    const double cpu1_cps = n_cpu / (usSince(t0) * 1e-6);
    if (ref1 != ref) rc = 1;
    const std::size_t threads = hardwareThreads();
    row(name + " CPU Checker::checkBatch, exact, random", fmt(cpu_cps / 1e6, 4) + " M configs/s on " +
            std::to_string(threads) + " host threads",
        fmt(cpu1_cps / 1e6, 4) + " M configs/s on one thread (" + fmt(1e6 / cpu1_cps, 4) + " us/config); " +
            std::to_string(n_cpu) + " configurations");
    Request pts_req = req;
    pts_req.method = Method::kPoints;
    // One configuration through check(): the exact kernel's launch path against the CPU's check.
    {
      int k = 0;
      const std::vector<double> us = timeCalls(2000, [&] {
        (void)gpu.check(std::span<const double>(&q[static_cast<std::size_t>(k++ % 64) * dof], dof), req);
      });
      k = 0;
      const std::vector<double> us_cpu = timeCalls(2000, [&] {
        (void)cpu.check(std::span<const double>(&q[static_cast<std::size_t>(k++ % 64) * dof], dof), req);
      });
      row(name + " check(), one random configuration, exact, end to end", fmt(median(us), 4) + " us median",
          "p99 " + fmt(percentile(us, 0.99), 4) + " us; CPU Checker::check exact " + fmt(median(us_cpu), 4) +
              " us median (one thread)");
    }
    // PCIe's floor for the joint values: a pinned host-to-device copy of the largest batch's
    // double rows, as fast as the bus takes it (what no end-to-end path can beat).
    double h2d_gbs = 0.0;
    {
      const std::size_t bytes = static_cast<std::size_t>(std::min(big, 1000000)) * dof * sizeof(double);
      detail::PinnedBuffer<std::uint8_t> host(bytes);
      DeviceBuffer<std::uint8_t> devbuf(bytes);
      std::memset(host.get(), 0, bytes);
      const std::vector<double> us = timeCalls(10, [&] {
        MANIPCD_CUDA_CHECK(cudaMemcpy(devbuf.get(), host.get(), bytes, cudaMemcpyHostToDevice));
      });
      h2d_gbs = bytes / (median(us) * 1e-6) / 1e9;
      row(name + " PCIe host-to-device, pinned, " + fmt(bytes / 1e6, 4) + " MB", fmt(h2d_gbs, 4) + " GB/s",
          "median of 10 cudaMemcpy; the floor of a batch's upload: 1e6 configurations take " +
              fmt(1e6 * dof * sizeof(double) / (h2d_gbs * 1e9) * 1e3, 4) + " ms as double, " +
              fmt(1e6 * dof * sizeof(float) / (h2d_gbs * 1e9) * 1e3, 4) + " ms as float");
    }
    // The crossover checkBatchAuto goes by, and a check of its claim: both engines timed a
    // quarter of it below and four times above (the auto choice must be the faster there).
    {
      const GpuChecker::Crossover& c = gpu.crossover();
      std::string verify = "no crossover to verify";
      if (c.min_batch != SIZE_MAX) {
        verify.clear();
        for (std::size_t n : {std::max<std::size_t>(1, c.min_batch / 4), 4 * c.min_batch}) {
          if (n > static_cast<std::size_t>(big)) continue;
          const std::vector<double> qn(q.begin(), q.begin() + static_cast<long>(n) * dof);
          std::vector<std::uint8_t> vn(n);
          const double g = median(timeCalls(20, [&] { gpu.checkBatch(qn, vn, req); }));
          const double p = median(timeCalls(20, [&] { (void)cpu.checkBatch(qn, req, 0); }));
          const bool auto_gpu = n >= c.min_batch;
          const bool right = auto_gpu ? g <= p : p <= g;
          if (!right) rc = 1;
          verify += (verify.empty() ? "" : "; ") + std::string("B=") + std::to_string(n) + ": GPU " + fmt(g, 4) +
                    " us, CPU " + fmt(p, 4) + " us, auto takes the " + (auto_gpu ? "GPU" : "CPU") +
                    (right ? " (the faster)" : " (THE SLOWER)");
        }
      }
      row(name + " --backend auto crossover (GpuChecker::crossover), exact",
          c.min_batch == SIZE_MAX ? std::string("never") : "B >= " + std::to_string(c.min_batch), c.how + "; " + verify);
    }
    for (int n : {1000, 10000, 100000, 1000000}) {
      if (n > big) break;
      const std::vector<double> qb(q.begin(), q.begin() + static_cast<long>(n) * dof);
      std::vector<std::uint8_t> v(n), vp(n);
      const int reps = n >= 100000 ? 10 : 50;
      const std::vector<double> us = timeCalls(reps, [&] { gpu.checkBatch(qb, v, req); });
      // The same rows as float, and both in page-locked memory (HostPin): what the caller's
      // choice of input buys. The float rows are decided as their widened doubles, so their
      // verdicts are compared with the CPU's on those.
      {
        const std::vector<float> qf(qb.begin(), qb.end());
        std::vector<double> qpin = qb;
        std::vector<float> qfpin = qf;
        std::vector<std::uint8_t> vf(n), vpin(n, 2), vfpin(n, 2);
        const HostPin pin_q(qpin.data(), qpin.size() * sizeof(double)), pin_qf(qfpin.data(), qfpin.size() * sizeof(float)),
            pin_v(vpin.data(), vpin.size()), pin_vf(vfpin.data(), vfpin.size());
        const std::vector<double> us_f = timeCalls(reps, [&] { gpu.checkBatch(std::span<const float>(qf), vf, req); });
        const std::vector<double> us_pin = timeCalls(reps, [&] { gpu.checkBatch(qpin, vpin, req); });
        const std::vector<double> us_fpin =
            timeCalls(reps, [&] { gpu.checkBatch(std::span<const float>(qfpin), vfpin, req); });
        const int compared = std::min(n, n_cpu);
        const std::vector<double> widened(qf.begin(), qf.begin() + static_cast<long>(compared) * dof);
        const std::vector<std::uint8_t> ref_f = cpu.checkBatch(widened, req, 0);
        int same_f = 0, same_pin = 0;
        for (int i = 0; i < compared; ++i) {
          same_f += vf[i] == ref_f[i] && vfpin[i] == ref_f[i];
          same_pin += vpin[i] == ref[i];
        }
        if (same_f != compared || same_pin != compared || !pin_q.pinned() || !pin_qf.pinned()) rc = 1;
        auto rate = [&](const std::vector<double>& t) { return fmt(n / (median(t) * 1e-6) / 1e6, 4); };
        row(name + " checkBatch(" + std::to_string(n) + "), random, exact, end to end: double / float / pinned double / pinned float",
            fmt(median(us), 4) + " / " + fmt(median(us_f), 4) + " / " + fmt(median(us_pin), 4) + " / " +
                fmt(median(us_fpin), 4) + " us median",
            rate(us) + " / " + rate(us_f) + " / " + rate(us_pin) + " / " + rate(us_fpin) + " M configs/s; PCIe floor " +
                fmt(n * dof * sizeof(double) / (h2d_gbs * 1e3), 4) + " / " +
                fmt(n * dof * sizeof(float) / (h2d_gbs * 1e3), 4) + " us (double / float); verdicts equal to the CPU's " +
                std::to_string(same_pin) + "/" + std::to_string(compared) + " pinned, float (on the widened rows) " +
                std::to_string(same_f) + "/" + std::to_string(compared) + (pin_q.pinned() ? "" : "; NOT PINNED: " + pin_q.why()) +
                "; goal at 1e6: >= 300 M configs/s");
      }
      const std::uint64_t doubles = gpu.lastDoublePasses();
      const std::vector<double> us_pts = timeCalls(reps, [&] { gpu.checkBatch(qb, vp, pts_req); });
      int same = 0, same_pts = 0;
      const int compared = std::min(n, n_cpu);
      for (int i = 0; i < compared; ++i) {
        same += v[i] == ref[i];
        same_pts += vp[i] == ref[i];
      }
      if (same != compared) rc = 1;
      const double gcps = n / (median(us) * 1e-6), pcps = n / (median(us_pts) * 1e-6);
      row(name + " checkBatch(" + std::to_string(n) + "), random, end to end: exact / points",
          fmt(median(us), 4) + " / " + fmt(median(us_pts), 4) + " us median",
          "exact " + fmt(gcps / 1e6, 4) + " M configs/s = " + fmt(gcps / cpu_cps, 3) + "x the CPU exact on " +
              std::to_string(threads) + " threads, " + fmt(gcps / cpu1_cps, 3) + "x one thread; points kernel " +
              fmt(pcps / 1e6, 4) + " M configs/s; exact verdicts equal to the CPU's " + std::to_string(same) + "/" +
              std::to_string(compared) + " (points " + std::to_string(same_pts) + "/" + std::to_string(compared) +
              "); double passes " + std::to_string(doubles));
    }
  }
  return rc;
}

int runScene(const std::string& name, bool quick) {
  std::cout << "== " << name << " ==" << std::endl;
  const Loaded sc = loadBuiltin(name);
  const RobotModel& robot = sc.robot;
  const int dof = robot.numDof();
  const Checker cpu(robot, sc.scene);
  const GpuChecker gpu(robot, sc.scene);
  row(name + " points / link boxes / pairs in I",
      std::to_string(sc.scene.numPoints()) + " / " + std::to_string(robot.collisionLinks().size()) + " / " +
          std::to_string(robot.selfCollisionPairs().size()),
      std::to_string(sc.scene.obstacles.size()) + " obstacles");
  if (!gpu.usesGpu()) {
    row(name, "GPU unavailable", gpu.status());
    return 1;
  }
  if (g_exact_only) return exactRows(name, sc, gpu, quick);
  Request req;  // kPoints, kNone, self-collision on
  req.method = Method::kPoints;

  // Free-space configurations (CPU verdicts), and a random mixture.
  const std::vector<double> pool = randomConfigurations(robot, quick ? 4000 : 20000, 777);
  std::vector<double> free_q;
  int cpu_colliding = 0;
  const int pool_n = static_cast<int>(pool.size() / dof);
  std::vector<std::uint8_t> cpu_verdict(pool_n);
  for (int i = 0; i < pool_n; ++i) {
    const std::span<const double> qi(&pool[static_cast<std::size_t>(i) * dof], dof);
    const bool hit = cpu.check(qi, req).colliding;
    cpu_verdict[i] = hit;
    cpu_colliding += hit;
    if (!hit) free_q.insert(free_q.end(), qi.begin(), qi.end());
  }
  std::vector<std::uint8_t> gv(pool_n, 0xab);
  std::vector<BatchHit> hits(pool_n);
  gpu.checkBatch(pool, gv, req, hits);
  int agree = 0;
  for (int i = 0; i < pool_n; ++i) agree += gv[i] == cpu_verdict[i];
  row(name + " GPU vs CPU verdicts on random configs", std::to_string(agree) + "/" + std::to_string(pool_n),
      std::to_string(cpu_colliding) + " colliding on the CPU");

  // Kernel-only throughput.
  const ChainModel chain = detail::flattenRobot(robot);
  const HostPoints pts = detail::flattenScene(sc.scene, Tuning::kTilePoints, Tuning::kWarpPoints);
  {
    BenchDevice dev(chain, pts, static_cast<int>(sc.scene.obstacles.size()));
    kernelRows(name, dev, chain, pts.num_points, free_q, pool, quick ? 32768 : 262144);
  }

  // End to end through the public API.
  const std::vector<double> q_free = free_q.empty() ? std::vector<double>(pool.begin(), pool.begin() + dof)
                                                    : std::vector<double>(free_q.begin(), free_q.begin() + dof);
  {
    // One configuration always runs the fused brute-force kernel (setCulling does not apply).
    const std::vector<double> us = timeCalls(2000, [&] { (void)gpu.check(q_free, req); });
    row(name + " check(), one free configuration, end to end", fmt(median(us), 3) + " us median",
        "p99 " + fmt(percentile(us, 0.99), 3) + " us; captured graph (copy node + kernel)");
    {
      // The same check with the boxes in the kernel's arguments (a plain launch), in this run.
      setenv("MANIPCD_GPU_SINGLE_CHECK", "launch", 1);
      const GpuChecker by_launch(robot, sc.scene);
      unsetenv("MANIPCD_GPU_SINGLE_CHECK");
      bool same = true;
      const std::vector<double> ul =
          timeCalls(2000, [&] { same = !by_launch.check(q_free, req).colliding && same; });
      row(name + " check(), one free configuration, end to end, plain launch (boxes in the arguments)",
          fmt(median(ul), 3) + " us median",
          "p99 " + fmt(percentile(ul, 0.99), 3) + " us; the graph is " + fmt(median(ul) / median(us), 3) +
              "x faster; verdicts " + (same ? "free as on the CPU" : "DIFFER"));
    }
    // Where a check's time goes: without the self-pair block, and the host's FK alone.
    {
      Request no_self = req;
      no_self.self_collision = false;
      const std::vector<double> un = timeCalls(2000, [&] { (void)gpu.check(q_free, no_self); });
      detail::InlineBoxes boxes;
      const std::vector<double> uf = timeCalls(2000, [&] { detail::hostBoxes(chain, q_free.data(), 0.0, boxes); });
      row(name + " check() without self-collision (no self-pair block) / host FK and boxes alone",
          fmt(median(un), 3) + " us / " + fmt(median(uf), 3) + " us median",
          "the launched check above minus these: the self pairs' and the points' share");
    }
    // Resident mode: no launch per check.
    const_cast<GpuChecker&>(gpu).setResident(true);
    bool same = true;
    const std::vector<double> ur = timeCalls(5000, [&] { same = !gpu.check(q_free, req).colliding && same; });
    const std::vector<double> q_hit = [&] {
      for (int i = 0; i < pool_n; ++i)
        if (cpu_verdict[i]) return std::vector<double>(pool.begin() + static_cast<long>(i) * dof, pool.begin() + static_cast<long>(i + 1) * dof);
      return q_free;
    }();
    const Result rh = gpu.check(q_hit, req), ch = cpu.check(q_hit, req);
    same = same && rh.colliding == ch.colliding;
    const_cast<GpuChecker&>(gpu).setResident(false);
    row(name + " check(), one free configuration, end to end, resident kernel (setResident)",
        fmt(median(ur), 3) + " us median",
        "p99 " + fmt(percentile(ur, 0.99), 3) + " us; " + fmt(median(us) / median(ur), 3) + "x the launched check; verdicts " +
            (same ? "as the CPU" : "DIFFER") + (gpu.resident() ? "" : "") + "; " + gpu.status());
  }
  const_cast<GpuChecker&>(gpu).setCulling(true);
  for (int kind = 0; kind < 2; ++kind) {
    const std::vector<double>& src = (kind == 0 && !free_q.empty()) ? free_q : pool;
    const std::vector<double> qb = replicate(src, dof, 1024);
    std::vector<std::uint8_t> v(1024);
    for (bool cull : {true, false}) {
      const_cast<GpuChecker&>(gpu).setCulling(cull);
      const std::vector<double> us = timeCalls(300, [&] { gpu.checkBatch(qb, v, req); });
      row(name + " checkBatch(1024), " + (kind == 0 ? "free space" : "random") + ", verdicts, end to end" +
              (cull ? ", culling" : ", brute force"),
          fmt(median(us), 3) + " us median", "p99 " + fmt(percentile(us, 0.99), 3) + " us");
    }
  }
  const_cast<GpuChecker&>(gpu).setCulling(true);

  // Contacts and certified mode: the device filters, the CPU decides (results equal the CPU's).
  {
    std::vector<double> hit_q;
    for (int i = 0; i < pool_n && hit_q.empty(); ++i)
      if (cpu_verdict[i]) hit_q.assign(pool.begin() + static_cast<long>(i) * dof, pool.begin() + static_cast<long>(i + 1) * dof);
    if (hit_q.empty()) hit_q = q_free;
    for (int mode = 0; mode < 3; ++mode) {
      Request r = req;
      r.contacts = mode == 0 ? ContactMode::kAll : ContactMode::kNone;
      r.certified = mode >= 1;
      if (mode == 2) r.contacts = ContactMode::kAll;
      const std::vector<double>& qq = mode == 1 ? q_free : hit_q;
      std::vector<double> tg, tc;
      bool same = true;
      for (int c = 0; c < 510; ++c) {
        auto t0 = Clock::now();
        const Result a = gpu.check(qq, r);
        const double ug = usSince(t0);
        t0 = Clock::now();
        const Result b = cpu.check(qq, r);
        const double uc = usSince(t0);
        if (c >= 10) {
          tg.push_back(ug);
          tc.push_back(uc);
        }
        same = same && a.colliding == b.colliding && a.pairs.size() == b.pairs.size() && a.contacts.size() == b.contacts.size();
      }
      const char* what[] = {"colliding config, all contacts", "free config, certified verdict",
                            "colliding config, certified, all contacts"};
      row(name + " check(), " + what[mode] + ", GPU filter + CPU decision", fmt(median(tg), 3) + " us median",
          "CPU indexed " + fmt(median(tc), 3) + " us (" + fmt(median(tc) / median(tg), 3) + "x); results " +
              (same ? "equal" : "DIFFER"));
    }
    Request r = req;
    r.certified = true;
    const int nb = quick ? 2048 : 8192;
    const std::vector<double> qb(pool.begin(), pool.begin() + static_cast<long>(std::min(nb, pool_n)) * dof);
    const int n = static_cast<int>(qb.size() / dof);
    std::vector<std::uint8_t> v(n);
    std::vector<double> tg;
    for (int c = 0; c < 6; ++c) {
      const auto t0 = Clock::now();
      gpu.checkBatch(qb, v, r);
      if (c >= 1) tg.push_back(usSince(t0));
    }
    auto t0 = Clock::now();
    const std::vector<std::uint8_t> vc = cpu.checkBatch(qb, r, 1);
    const double uc = usSince(t0);
    int cert_agree = 0, cert_hits = 0;
    for (int i = 0; i < n; ++i) {
      cert_agree += v[i] == vc[i];
      cert_hits += vc[i];
    }
    row(name + " checkBatch(" + std::to_string(n) + "), random, certified", fmt(median(tg) / 1e3, 4) + " ms",
        "CPU indexed, one thread: " + fmt(uc / 1e3, 4) + " ms (" + fmt(uc / median(tg), 3) + "x); verdicts equal " +
            std::to_string(cert_agree) + "/" + std::to_string(n) + ", " + std::to_string(cert_hits) +
            " colliding (CPU confirms those)");
  }

  // Bullet: one collision step of btManipulatorWorld, plain vs batched GPU dispatcher.
  {
    btManipulatorWorld w_cpu(robot, sc.scene);
    btManipulatorWorldOptions o;
    o.gpu_dispatch = true;
    btManipulatorWorld w_gpu(robot, sc.scene, o);
    std::vector<double> tc, tg;
    int same = 0, steps = 0;
    std::size_t pairs = 0;
    for (int i = 0; i < std::min(pool_n, 400); ++i) {
      const std::span<const double> qi(&pool[static_cast<std::size_t>(i) * dof], dof);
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
    row(name + " btManipulatorWorld::step(), btGpuCollisionDispatcher (one launch per step)",
        fmt(median(tg), 3) + " us median",
        "plain dispatcher " + fmt(median(tc), 3) + " us (" + fmt(median(tc) / median(tg), 3) + "x); " +
            fmt(static_cast<double>(pairs) / steps, 3) + " pairs/step on the GPU; contacts equal " + std::to_string(same) +
            "/" + std::to_string(steps) + (w_gpu.gpuDispatcher()->usesGpu() ? "" : "; GPU NOT USED"));
  }

  // The paper's loop: 100 iterations over the scene's trajectory (or random configurations).
  std::vector<double> loop;
  std::string loop_src = "random configurations";
  if (sc.scene.trajectory) {
    try {
      const std::vector<double> t = loadTrajectoryRows(*sc.scene.trajectory, robot);
      const std::size_t rows = t.size() / dof;
      for (std::size_t i = 0; i < 100; ++i)
        loop.insert(loop.end(), t.begin() + (i % rows) * dof, t.begin() + (i % rows + 1) * dof);
      loop_src = "trajectory " + sc.scene.trajectory->filename().string();
    } catch (const std::exception& e) {
      std::cout << "  (trajectory not used: " << e.what() << ")" << std::endl;
      loop.clear();
    }
  }
  if (loop.empty()) loop = randomConfigurations(robot, 100, 778);
  std::vector<double> t_cpu, t_cpu_index, t_gpu, t_batch;
  int loop_agree = 0, loop_hits = 0;
  std::vector<std::uint8_t> lv(100);
  Request naive = req;
  naive.use_index = false;  // Algorithm 1 as written: every sample against every link box
  for (int rep = 0; rep < 11; ++rep) {
    std::vector<int> cv(100), gvv(100);
    auto t0 = Clock::now();
    for (int i = 0; i < 100; ++i) cv[i] = cpu.check(std::span<const double>(&loop[i * dof], dof), naive).colliding;
    t_cpu.push_back(usSince(t0));
    t0 = Clock::now();
    for (int i = 0; i < 100; ++i) cv[i] &= cpu.check(std::span<const double>(&loop[i * dof], dof), req).colliding;
    t_cpu_index.push_back(usSince(t0));
    t0 = Clock::now();
    for (int i = 0; i < 100; ++i) gvv[i] = gpu.check(std::span<const double>(&loop[i * dof], dof), req).colliding;
    t_gpu.push_back(usSince(t0));
    t0 = Clock::now();
    gpu.checkBatch(loop, lv, req);
    t_batch.push_back(usSince(t0));
    if (rep == 0)
      for (int i = 0; i < 100; ++i) {
        loop_agree += cv[i] == gvv[i] && cv[i] == lv[i];
        loop_hits += cv[i];
      }
  }
  const double c = median(t_cpu), ci = median(t_cpu_index), g = median(t_gpu), b = median(t_batch);
  row(name + " paper loop, 100 iterations, CPU Checker kPoints naive (use_index = false)", fmt(c / 1e3, 4) + " ms",
      loop_src + ", " + std::to_string(loop_hits) + " colliding; one core");
  row(name + " paper loop, 100 iterations, CPU Checker kPoints with its point index", fmt(ci / 1e3, 4) + " ms",
      "for reference: not Algorithm 1");
  row(name + " paper loop, 100 iterations, GPU check() each", fmt(g / 1e3, 4) + " ms",
      fmt(c / g, 3) + "x the naive CPU; verdicts equal " + std::to_string(loop_agree) + "/100");
  row(name + " paper loop, 100 iterations, GPU checkBatch(100)", fmt(b / 1e3, 4) + " ms",
      fmt(c / b, 3) + "x the naive CPU, " + fmt(ci / b, 3) + "x the indexed CPU");
  return exactRows(name, sc, gpu, quick);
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
