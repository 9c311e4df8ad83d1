// `manipcd bench`: the paper's methods, our fast CPU path and the baselines a user would pick
// instead (Bullet's pipeline, FCL), timed in one run on the same geometry and configurations,
// every verdict checked against a reference.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"
#include "manipcd/core/parallel.h"
#include "manipcd/core/statistics.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/kinematics.h"
#if defined(MANIPCD_HAVE_GPU_BENCH)
#include "gpu_bench.h"
#endif
#include "render/line_plot.h"
#include "sim/bench_baselines.h"
#include "sim/commands.h"
#include "sim/scenario.h"
#include "sim/trajectory.h"

namespace manipcd::sim {

namespace {

struct BenchOptions {
  std::string scenes = "1,2,3";
  int iterations = 100;
  int configs = 20000;
  int lp_configs = 0;  // 0: all
  int threads = 0;
  std::uint64_t seed = 1;
  std::string out = "bench-out";
  bool short_mode = false;
  bool no_scaling = false;
  bool scale = false;
  bool gpu = false;
};

using Clock = std::chrono::steady_clock;

double usSince(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::micro>(t1 - t0).count();
}

struct Stats {
  std::size_t n = 0;
  double median = std::numeric_limits<double>::quiet_NaN();
  double p99 = std::numeric_limits<double>::quiet_NaN();
  double mean = std::numeric_limits<double>::quiet_NaN();
};


// One method over one configuration set: per-configuration times and verdicts.
struct Measured {
  std::vector<double> us;  // per configuration; empty for batch-only methods
  std::vector<std::uint8_t> verdict;
  double mean_us = 0.0;  // one pass over the set, divided by its size
  int reps = 1;
};

volatile int g_sink = 0;

// Per configuration, `reps` back-to-back calls are timed together (so the clock's own cost, tens
// of ns, is amortised) with reps chosen from a pilot pass to make each timed block >= 5 us. The
// mean comes from one separate pass in order, where caches and branch predictors see changing
// configurations.
template <typename F>
Measured measure(std::size_t n, F&& f) {
  Measured m;
  m.verdict.assign(n, 0);
  m.us.assign(n, 0.0);
  if (n == 0) return m;
  const std::size_t pilot = std::min<std::size_t>(n, 64);
  auto t0 = Clock::now();
  for (std::size_t i = 0; i < pilot; ++i) g_sink = g_sink + f(i);
  const double est = usSince(t0, Clock::now()) / static_cast<double>(pilot);
  m.reps = std::clamp(static_cast<int>(std::ceil(5.0 / std::max(est, 1e-3))), 1, 64);
  t0 = Clock::now();
  for (std::size_t i = 0; i < n; ++i) m.verdict[i] = f(i) ? 1 : 0;
  m.mean_us = usSince(t0, Clock::now()) / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    int acc = 0;
    const auto a = Clock::now();
    for (int r = 0; r < m.reps; ++r) acc += f(i);
    const auto b = Clock::now();
    g_sink = g_sink + acc;
    m.us[i] = usSince(a, b) / m.reps;
  }
  return m;
}

// A batch call timed as a user pays it: mean microseconds per row of the fastest of `rounds`
// calls after one warm-up (the minimum drops preemptions); `run` returns the verdicts.
template <typename F>
double timeBatch(std::size_t rows, int rounds, F&& run, std::vector<std::uint8_t>* verdicts) {
  std::vector<std::uint8_t> v = run();  // warm-up
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    v = run();
    best = std::min(best, usSince(t0, Clock::now()));
  }
  if (verdicts) *verdicts = std::move(v);
  return best / static_cast<double>(std::max<std::size_t>(1, rows));
}

// Several methods timed together: per configuration, `rounds` rounds over all methods, each
// method's block of reps back to back, and the fastest round kept. Interleaving at this grain
// lets a changing machine load hit every method alike (ratios stay fair), and the minimum drops
// preemptions. Verdicts and means come from one plain pass per method first.
struct Job {
  Measured* out;
  std::size_t n;
  std::function<bool(std::size_t)> f;
};

void measureJoint(std::vector<Job>& jobs, int rounds) {
  std::size_t n_max = 0;
  for (Job& j : jobs) {
    Measured& m = *j.out;
    m.verdict.assign(j.n, 0);
    m.us.assign(j.n, std::numeric_limits<double>::infinity());
    n_max = std::max(n_max, j.n);
    if (j.n == 0) continue;
    const std::size_t pilot = std::min<std::size_t>(j.n, 64);
    auto t0 = Clock::now();
    for (std::size_t i = 0; i < pilot; ++i) g_sink = g_sink + j.f(i);
    const double est = usSince(t0, Clock::now()) / static_cast<double>(pilot);
    m.reps = std::clamp(static_cast<int>(std::ceil(5.0 / std::max(est, 1e-3))), 1, 64);
    t0 = Clock::now();
    for (std::size_t i = 0; i < j.n; ++i) m.verdict[i] = j.f(i) ? 1 : 0;
    m.mean_us = usSince(t0, Clock::now()) / static_cast<double>(j.n);
  }
  for (std::size_t i = 0; i < n_max; ++i)
    for (int r = 0; r < rounds; ++r)
      for (Job& j : jobs) {
        if (i >= j.n) continue;
        int acc = 0;
        const int reps = j.out->reps;
        const auto a = Clock::now();
        for (int k = 0; k < reps; ++k) acc += j.f(i);
        const auto b = Clock::now();
        g_sink = g_sink + acc;
        j.out->us[i] = std::min(j.out->us[i], usSince(a, b) / reps);
      }
}

Stats statsOf(const Measured& m, const std::vector<std::size_t>& subset) {
  Stats s;
  s.n = subset.size();
  if (subset.empty()) return s;
  if (m.us.empty()) {
    s.mean = m.mean_us;
    return s;
  }
  std::vector<double> v;
  v.reserve(subset.size());
  double sum = 0.0;
  for (std::size_t i : subset) {
    v.push_back(m.us[i]);
    sum += m.us[i];
  }
  s.median = percentile(v, 0.5);
  s.p99 = percentile(v, 0.99);
  s.mean = sum / static_cast<double>(v.size());
  return s;
}

// A method's row: what it is, its reference, whether it must agree exactly.
struct MethodRun {
  std::string name;
  std::string key;  // short id for CSV/JSON and the plot
  std::string reference;
  bool strict = false;       // verdicts must equal the reference (else the bench fails)
  bool misses_only = false;  // strict on misses only (certified: false positives are allowed)
  // A baseline: a mismatch where the exact verdict changes with the link boxes grown by
  // kBaselineBand is in the band (counted and printed, not a failure).
  bool band_checked = false;
  bool available = true;
  std::string note;
  Measured traj, random;
};

// manipcd::randomConfigurations as one vector per configuration.
std::vector<std::vector<double>> randomConfigurationRows(const RobotModel& robot, std::size_t n,
                                                         std::uint64_t seed) {
  const std::vector<double> flat = randomConfigurations(robot, n, seed);
  const std::size_t dof = static_cast<std::size_t>(robot.numDof());
  std::vector<std::vector<double>> qs(n);
  for (std::size_t i = 0; i < n; ++i) qs[i].assign(flat.begin() + i * dof, flat.begin() + (i + 1) * dof);
  return qs;
}

// The scene's trajectory resampled to `iterations` steps (piecewise linear over its rows).
std::vector<std::vector<double>> trajectoryIterations(const Scenario& world, int iterations) {
  if (!world.scene.trajectory) return {};
  const Trajectory t = loadTrajectoryCsv(*world.scene.trajectory, world.robot, false);
  if (t.q.empty()) return {};
  if (static_cast<int>(t.q.size()) == iterations || t.q.size() == 1) return t.q;
  std::vector<std::vector<double>> out;
  for (int k = 0; k < iterations; ++k) {
    const double s = iterations == 1
                         ? 0.0
                         : static_cast<double>(k) * static_cast<double>(t.q.size() - 1) /
                               static_cast<double>(iterations - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(s), t.q.size() - 2);
    const double f = s - static_cast<double>(i);
    std::vector<double> q(t.q[i].size());
    for (std::size_t j = 0; j < q.size(); ++j) q[j] = (1 - f) * t.q[i][j] + f * t.q[i + 1][j];
    out.push_back(q);
  }
  return out;
}

std::vector<double> rowMajor(const std::vector<std::vector<double>>& qs) {
  std::vector<double> r;
  for (const auto& q : qs) r.insert(r.end(), q.begin(), q.end());
  return r;
}

// Threads of the batched rows: --threads, or every hardware thread.
int benchThreads(const BenchOptions& o) {
  return o.threads > 0 ? o.threads : static_cast<int>(hardwareThreads());
}

std::string machineDescription() {
  std::string model = "unknown CPU";
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(hardwareThreads()) + " hardware threads";
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  if (v != 0.0 && std::fabs(v) < 1.0)
    std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  else
    std::snprintf(buf, sizeof buf, "%.*g", prec + 1, v);
  return buf;
}

nlohmann::json numOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

// The band of the baselines' verdicts (metres): validate's and the exact method's.
constexpr double kBaselineBand = 1e-9;

std::size_t countMismatch(const std::vector<std::uint8_t>& v, const std::vector<std::uint8_t>& ref,
                          bool misses_only, std::size_t* extra) {
  std::size_t bad = 0, fp = 0;
  for (std::size_t i = 0; i < v.size() && i < ref.size(); ++i) {
    if (ref[i] && !v[i]) ++bad;
    if (!ref[i] && v[i]) (misses_only ? fp : bad)++;
  }
  if (extra) *extra = fp;
  return bad;
}

void writePlot(const std::filesystem::path& file, const std::string& scene,
               const std::vector<MethodRun>& runs, const std::vector<std::uint8_t>& colliding) {
  render::LinePlot p;
  p.title = scene + ": time per iteration (log10 us), red = colliding iterations";
  p.x_label = "iteration";
  p.y_label = "log10 us";
  p.width = 1000;
  p.height = 600;
  const render::Rgb8 palette[] = {{31, 119, 180},  {44, 160, 44},  {148, 103, 189},
                                  {255, 127, 14},  {140, 86, 75},  {23, 190, 207},
                                  {127, 127, 127}, {188, 189, 34}, {227, 119, 194}};
  double lowest = std::numeric_limits<double>::infinity();
  std::size_t c = 0;
  for (const MethodRun& r : runs) {
    if (!r.available || r.traj.us.empty() || r.key == "fk_eigen") continue;
    render::Series s;
    s.label = r.key;
    s.color = palette[c++ % std::size(palette)];
    for (std::size_t i = 0; i < r.traj.us.size(); ++i) {
      s.x.push_back(static_cast<double>(i));
      s.y.push_back(std::log10(std::max(r.traj.us[i], 1e-3)));
      lowest = std::min(lowest, s.y.back());
    }
    p.series.push_back(std::move(s));
  }
  if (p.series.empty()) return;
  // Colliding iterations: red markers below the lowest curve, one series per run of steps.
  const double y_mark = std::floor(lowest) - 0.25;
  bool first = true;
  for (std::size_t i = 0; i < colliding.size();) {
    if (!colliding[i]) {
      ++i;
      continue;
    }
    render::Series s;
    s.label = first ? "colliding" : "";
    s.color = {214, 39, 40};
    for (; i < colliding.size() && colliding[i]; ++i) {
      s.x.push_back(static_cast<double>(i));
      s.y.push_back(y_mark);
    }
    first = false;
    p.series.push_back(std::move(s));
  }
  render::writePngAtomic(file, render::rasterise(p));
}

struct SceneReport {
  nlohmann::json json;
  std::string csv;
  std::vector<std::string> failures;
};

void printRow(const std::string& scene, const std::string& set, const MethodRun& r, const Stats& s,
              double naive_median, double bullet_median, std::size_t bad, std::size_t fp) {
  const double t = std::isfinite(s.median) ? s.median : s.mean;
  std::printf("%-7s %-10s %-30s %6zu %10s %10s %10s %9s %9s  %s%s\n", scene.c_str(), set.c_str(),
              r.name.c_str(), s.n, fmt(s.median).c_str(), fmt(s.p99).c_str(), fmt(s.mean).c_str(),
              fmt(naive_median / t, 2).c_str(), fmt(bullet_median / t, 2).c_str(),
              r.reference.empty() ? "" : (std::to_string(bad) + " vs " + r.reference).c_str(),
              r.misses_only ? (" (+" + std::to_string(fp) + " conservative)").c_str() : "");
}

// One scene's bench, in stages: the configuration sets, the rows (our methods, then the
// baselines) with their timing jobs, the interleaved timing, the table per set and the JSON.
// Rows and jobs refer to the sets, the checker and each other by reference, so the object is
// built in place and never moved or copied.
class SceneBench {
 public:
  SceneBench(const std::string& scene_arg, const BenchOptions& o)
      : o_(o), world_(loadSolidScenario(scene_arg)), checker_(world_.robot, world_.scene),
        robot_(checker_.robot()), scene_(checker_.scene()),
        dof_(static_cast<std::size_t>(robot_.numDof())),
        traj_(trajectoryIterations(world_, o.iterations)),
        rnd_(randomConfigurationRows(robot_, static_cast<std::size_t>(o.configs), o.seed)) {
    std::printf(
        "\nscene %s: %zu obstacles, %zu points, %zu trajectory iterations, %zu random "
        "configurations\n",
        scene_.name.c_str(), scene_.obstacles.size(), scene_.numPoints(), traj_.size(),
        rnd_.size());
    // Link boxes for the baselines, computed outside their timed region (no FK in their times).
    for (int l : robot_.collisionLinks()) obb_L_.push_back(*robot_.links()[l].obb_L);
    traj_boxes_ = boxesOf(traj_);
    rnd_boxes_ = boxesOf(rnd_);
    lp_n_ = o.lp_configs > 0 ? static_cast<std::size_t>(o.lp_configs) : rnd_.size();
    runs_.reserve(16);  // rows refer to each other by reference
  }

  SceneReport run() {
    addOurRows();
    addBaselineRows();
    // Cheap methods interleaved per configuration (3 rounds, fastest kept); method 1 on its own.
    measureJoint(traj_jobs_, 3);
    measureJoint(rnd_jobs_, 3);
    measureJoint(slow_jobs_, 1);
    splitSets();
    nlohmann::json rows = nlohmann::json::array();
    std::printf("%-7s %-10s %-30s %6s %10s %10s %10s %9s %9s  %s\n", "scene", "set", "method",
                "n", "median us", "p99 us", "mean us", "x naive", "x Bullet",
                "verdict mismatches");
    for (const char* set : {"trajectory", "free", "colliding"}) tableForSet(set, rows);
    finish(rows);
    return std::move(rep_);
  }

 private:
  // Every row is compared with method 1, which needs solids; clouds have their own row.
  static Scenario loadSolidScenario(const std::string& scene_arg) {
    Scenario world = loadScenario(scene_arg);
    requireSolidObstacles(world.scene,
                          "the method comparison needs solids (the cloud update has its own row)");
    return world;
  }

  std::vector<std::vector<Obb>> boxesOf(const std::vector<std::vector<double>>& qs) const {
    std::vector<std::vector<Obb>> out;
    for (const auto& q : qs) {
      std::vector<Obb> b;
      withFk(q, b);
      out.push_back(std::move(b));
    }
    return out;
  }

  // What a caller of a baseline pays in all: FK with Eigen, the link boxes in W, the query.
  void withFk(const std::vector<double>& q, std::vector<Obb>& boxes) const {
    const std::vector<Iso3> X_WL = forwardKinematics(robot_, q);
    boxes.resize(obb_L_.size());
    for (std::size_t i = 0; i < obb_L_.size(); ++i)
      boxes[i] = obb_L_[i].transformed(X_WL[robot_.collisionLinks()[i]]);
  }

  // A Checker row: its timing is deferred, its jobs collected and run interleaved later.
  MethodRun& addCheckerRow(const std::string& name, const std::string& key, Request req,
                           std::size_t max_random, bool slow) {
    runs_.emplace_back();
    MethodRun& r = runs_.back();
    r.name = name;
    r.key = key;
    const std::size_t n = std::min(rnd_.size(), max_random);
    (slow ? slow_jobs_ : traj_jobs_).push_back({&r.traj, traj_.size(), [this, req](std::size_t i) {
                                                  return checker_.check(traj_[i], req).colliding;
                                                }});
    (slow ? slow_jobs_ : rnd_jobs_).push_back({&r.random, n, [this, req](std::size_t i) {
                                                 return checker_.check(rnd_[i], req).colliding;
                                               }});
    return r;
  }

  void addOurRows() {
    Request naive_req;
    naive_req.method = Method::kPoints;
    naive_req.use_index = false;
    addCheckerRow("method 2 naive (Alg. 1)", "naive", naive_req, rnd_.size(), false);

    Request lp_req;
    lp_req.method = Method::kLp;
    addCheckerRow("method 1 LP/Farkas", "lp", lp_req, lp_n_, true).reference =
        "naive";  // informative: sampling gaps, not errors
    obstacleReferences(lp_req);
    runs_.push_back(gpuRow());

    // The default: exact verdicts (narrow phase), against method 1 on the same configurations.
    const Request exact_req;
    MethodRun& exact = addCheckerRow("exact (default), 1 core", "exact", exact_req, rnd_.size(), false);
    exact.reference = "lp";
    exact.strict = true;

    Request fast_req;
    fast_req.method = Method::kPoints;
    MethodRun& fast = addCheckerRow("fast points, 1 core", "fast", fast_req, rnd_.size(), false);
    fast.reference = "naive";
    fast.strict = true;

    runs_.push_back(threadsRow(exact_req));
    addCertifiedRow(fast_req);
  }

  // Exact link-obstacle verdicts (LP, untimed) for the baselines.
  void obstacleReferences(const Request& lp_req) {
    Request lp_obst = lp_req;
    lp_obst.self_collision = false;
    exact_obst_.self_collision = false;  // exact, link-obstacle pairs: the band test of the baselines
    for (const auto& q : traj_) exact_obst_traj_.push_back(checker_.check(q, lp_obst).colliding);
    for (std::size_t i = 0; i < std::min(lp_n_, rnd_.size()); ++i)
      exact_obst_rnd_.push_back(checker_.check(rnd_[i], lp_obst).colliding);
  }

  MethodRun gpuRow() const {
    MethodRun g;
    g.name = "method 3 GPU";
    g.key = "gpu";
    g.reference = "exact";  // GpuChecker's default request is the exact one too
    std::string why;
    if (!gpu::gpuAvailable(&why)) {
      g.available = false;
      g.note = "no GPU: " + why;
      return g;
    }
    gpu::GpuChecker gc(robot_, scene_);
    g.traj = measure(traj_.size(), [&](std::size_t i) { return gc.check(traj_[i]).colliding; });
    const std::vector<double> rows = rowMajor(rnd_);
    std::vector<std::uint8_t> v(rnd_.size());
    gc.checkBatch(rows, v);  // warm-up
    const auto t0 = Clock::now();
    gc.checkBatch(rows, v);
    g.random.mean_us =
        usSince(t0, Clock::now()) / static_cast<double>(std::max<std::size_t>(1, rnd_.size()));
    g.random.verdict = v;
    g.note = "batch of " + std::to_string(rnd_.size()) + " (mean only); " + gc.status();
    return g;
  }

  MethodRun threadsRow(const Request& exact_req) const {
    const int hw = benchThreads(o_);
    MethodRun mt;
    mt.name = "exact, " + std::to_string(hw) + " threads";
    mt.key = "fast_mt";
    mt.reference = "exact";
    mt.strict = true;
    mt.note = "checkBatch, mean only";
    const std::vector<double> trows = rowMajor(traj_), rrows = rowMajor(rnd_);
    auto batch = [&](const std::vector<double>& rows, Measured& m) {
      m.mean_us = timeBatch(rows.size() / dof_, 1,
                            [&] { return checker_.checkBatch(rows, exact_req, hw); }, &m.verdict);
    };
    batch(trows, mt.traj);
    batch(rrows, mt.random);
    return mt;
  }

  void addCertifiedRow(const Request& fast_req) {
    bool certifiable = true;
    for (const Obstacle& ob : scene_.obstacles)
      certifiable &=
          ob.samples.covering_radius_is_bound && std::isfinite(ob.samples.covering_radius);
    if (!certifiable) {
      MethodRun c;
      c.name = "fast certified, 1 core";
      c.key = "certified";
      c.available = false;
      c.note = "an obstacle has no covering-radius bound";
      runs_.push_back(std::move(c));
      return;
    }
    Request cert = fast_req;
    cert.certified = true;
    cert.method = Method::kPoints;
    MethodRun& r = addCheckerRow("fast certified, 1 core", "certified", cert, rnd_.size(), false);
    r.reference = "lp";
    r.strict = true;
    r.misses_only = true;
  }

  MethodRun& baselineRow(const std::string& name, const std::string& key,
                         const std::string& note) {
    runs_.emplace_back();
    MethodRun& r = runs_.back();
    r.name = name;
    r.key = key;
    r.reference = "lp-obst";
    r.strict = true;
    r.band_checked = true;
    r.note = note;
    return r;
  }

  void addBaseline(const std::string& name, const std::string& key, std::unique_ptr<Baseline> b,
                   const std::string& missing) {
    MethodRun& r = baselineRow(name, key, "link-obstacle pairs only, FK excluded");
    if (!b) {
      r.available = false;
      r.note = missing;
      return;
    }
    Baseline* raw_b = b.get();
    baselines_.push_back(std::move(b));
    traj_jobs_.push_back({&r.traj, traj_.size(), [this, raw_b](std::size_t i) {
                            return raw_b->collides(traj_boxes_[i]);
                          }});
    rnd_jobs_.push_back({&r.random, rnd_.size(), [this, raw_b](std::size_t i) {
                           return raw_b->collides(rnd_boxes_[i]);
                         }});
  }

  void addBaselineWithFk(const std::string& name, const std::string& key, Baseline* b) {
    MethodRun& r = baselineRow(name, key, "link-obstacle pairs only, FK included");
    auto job = [this, b](const std::vector<std::vector<double>>* qs) {
      return [this, b, qs](std::size_t i) {
        thread_local std::vector<Obb> boxes;
        withFk((*qs)[i], boxes);
        return b->collides(boxes);
      };
    };
    traj_jobs_.push_back({&r.traj, traj_.size(), job(&traj_)});
    rnd_jobs_.push_back({&r.random, rnd_.size(), job(&rnd_)});
  }

  // What the baselines' callers add on top: FK with Eigen and the link boxes in W.
  void addFkRow() {
    MethodRun fk;
    fk.name = "FK + link boxes (Eigen), for ref.";
    fk.key = "fk_eigen";
    fk.note = "not a collision check: what a baseline's caller adds per configuration";
    auto fkOnce = [this](const std::vector<double>& q) {
      thread_local std::vector<Obb> boxes;
      withFk(q, boxes);
      double acc = 0.0;
      for (const Obb& b : boxes) acc += b.X_FB.translation().x();
      return acc > 1e300;
    };
    runs_.push_back(std::move(fk));
    MethodRun& r = runs_.back();
    traj_jobs_.push_back(
        {&r.traj, traj_.size(), [this, fkOnce](std::size_t i) { return fkOnce(traj_[i]); }});
    rnd_jobs_.push_back(
        {&r.random, rnd_.size(), [this, fkOnce](std::size_t i) { return fkOnce(rnd_[i]); }});
  }

  void addBaselineRows() {
    addFkRow();
    addBaseline("Bullet pipeline (hulls, GJK)", "bullet", makeBulletBaseline(scene_, obb_L_), "");
    addBaseline("FCL primitives (AABB tree)", "fcl_prim", makeFclBaseline(scene_, obb_L_, false),
                "FCL not built");
    if (runs_.back().available)
      addBaselineWithFk("FCL primitives + the same FK", "fcl_prim_fk", baselines_.back().get());
    addBaseline("FCL meshes (OBBRSS)", "fcl_mesh", makeFclBaseline(scene_, obb_L_, true),
                "FCL not built");
  }

  // Subsets: trajectory, and random split by the naive verdict (self-collision included).
  void splitSets() {
    all_traj_.resize(traj_.size());
    for (std::size_t i = 0; i < traj_.size(); ++i) all_traj_[i] = i;
    for (std::size_t i = 0; i < rnd_.size(); ++i)
      (runs_[0].random.verdict[i] ? coll_set_ : free_set_).push_back(i);
    for (const MethodRun& r : runs_) {
      if (r.key == "lp") lp_run_ = &r;
      if (r.key == "bullet") bullet_run_ = &r;
    }
  }

  // The configurations of `set` that `m` has verdicts for.
  std::vector<std::size_t> subsetFor(const std::string& set, const Measured& m) const {
    std::vector<std::size_t> s;
    for (std::size_t i : set == "trajectory" ? all_traj_ : (set == "free" ? free_set_ : coll_set_))
      if (i < m.verdict.size()) s.push_back(i);
    return s;
  }

  void tableForSet(const char* set, nlohmann::json& rows) {
    const bool is_traj = std::string(set) == "trajectory";
    const Measured& naive_m = is_traj ? runs_[0].traj : runs_[0].random;
    const double naive_median = statsOf(naive_m, subsetFor(set, naive_m)).median;
    double bullet_median = std::numeric_limits<double>::quiet_NaN();
    if (bullet_run_) {
      const Measured& bm = is_traj ? bullet_run_->traj : bullet_run_->random;
      bullet_median = statsOf(bm, subsetFor(set, bm)).median;
    }
    for (const MethodRun& r : runs_) {
      nlohmann::json row = {{"scene", scene_.name},     {"set", set},
                            {"method", r.key},          {"name", r.name},
                            {"available", r.available}, {"note", r.note}};
      if (!r.available) {
        std::printf("%-7s %-10s %-30s  %s\n", scene_.name.c_str(), set, r.name.c_str(),
                    r.note.c_str());
        rows.push_back(row);
        rep_.csv += scene_.name + "," + set + "," + r.key + ",,,,,,,," + r.reference + ",,\"" +
                    r.note + "\"\n";
        continue;
      }
      tableRow(set, r, naive_median, bullet_median, row);
      rows.push_back(row);
    }
  }

  // The verdicts r is checked against on the trajectory or the random set; null for none.
  // (method 1 runs on the first --lp-configs random configurations: exact references exist for
  // those only)
  const std::vector<std::uint8_t>* referenceVerdicts(const MethodRun& r, bool is_traj) const {
    const std::vector<std::uint8_t>* exact = nullptr;
    if (r.reference == "naive")
      exact = &(is_traj ? runs_[0].traj : runs_[0].random).verdict;
    else if (r.reference == "lp" && lp_run_)
      exact = &(is_traj ? lp_run_->traj : lp_run_->random).verdict;
    else if (r.reference == "lp-obst")
      exact = is_traj ? &exact_obst_traj_ : &exact_obst_rnd_;
    else
      for (const MethodRun& other : runs_)
        if (other.key == r.reference && other.available)
          exact = &(is_traj ? other.traj : other.random).verdict;
    return exact;
  }

  // Mismatches of a baseline where the exact verdict changes with the link boxes grown by
  // kBaselineBand: in the band, counted apart.
  std::size_t countInBand(bool is_traj, const std::vector<std::size_t>& sub,
                          const std::vector<std::uint8_t>* exact,
                          const std::vector<std::uint8_t>& v,
                          const std::vector<std::uint8_t>& ref) const {
    Request grown = exact_obst_;
    grown.margin = kBaselineBand;
    std::size_t in_band = 0, k = 0;
    for (std::size_t i : sub) {
      if (!exact || i >= exact->size()) continue;
      if (v[k] != ref[k]) {
        const std::vector<double>& q = is_traj ? traj_[i] : rnd_[i];
        in_band += checker_.check(q, grown).colliding != checker_.check(q, exact_obst_).colliding;
      }
      ++k;
    }
    return in_band;
  }

  void tableRow(const char* set, const MethodRun& r, double naive_median, double bullet_median,
                nlohmann::json& row) {
    const bool is_traj = std::string(set) == "trajectory";
    const Measured& m = is_traj ? r.traj : r.random;
    const std::vector<std::size_t> sub = subsetFor(set, m);
    const Stats s = statsOf(m, sub);
    // Verdicts against the reference on this subset.
    const std::vector<std::uint8_t>* exact = referenceVerdicts(r, is_traj);
    std::vector<std::uint8_t> v, ref;
    for (std::size_t i : sub)
      if (exact && i < exact->size()) {
        v.push_back(m.verdict[i]);
        ref.push_back((*exact)[i]);
      }
    std::size_t fp = 0;
    std::size_t bad = r.reference.empty() ? 0 : countMismatch(v, ref, r.misses_only, &fp);
    std::size_t in_band = 0;
    if (r.band_checked && bad > 0) {
      in_band = countInBand(is_traj, sub, exact, v, ref);
      bad -= in_band;
    }
    if (r.strict && bad > 0)
      rep_.failures.push_back(scene_.name + "/" + set + "/" + r.key + ": " + std::to_string(bad) +
                              " verdicts differ from " + r.reference +
                              (r.band_checked ? " outside the band" : ""));
    if (in_band > 0)
      std::printf("%s %s %s: %zu verdicts differ within %.0e m of contact (in the band)\n",
                  scene_.name.c_str(), set, r.key.c_str(), in_band, kBaselineBand);
    const double t = std::isfinite(s.median) ? s.median : s.mean;
    printRow(scene_.name, set, r, s, naive_median, bullet_median, bad, fp);
    row.update({{"n", s.n},
                {"verdicts_checked", v.size()},
                {"median_us", numOrNull(s.median)},
                {"p99_us", numOrNull(s.p99)},
                {"mean_us", numOrNull(s.mean)},
                {"reps", m.reps},
                {"speedup_vs_naive", numOrNull(naive_median / t)},
                {"speedup_vs_bullet", numOrNull(bullet_median / t)},
                {"reference", r.reference},
                {"strict", r.strict},
                {"mismatches", bad},
                {"mismatches_in_band", in_band},
                {"conservative_extra", fp},
                {"agree", !r.strict || bad == 0}});
    rep_.csv += scene_.name + "," + set + "," + r.key + "," + std::to_string(s.n) + "," +
                fmt(s.median, 5) + "," + fmt(s.p99, 5) + "," + fmt(s.mean, 5) + "," +
                fmt(naive_median / t, 4) + "," + fmt(bullet_median / t, 4) + "," + r.reference +
                "," + std::to_string(bad) + "," + std::to_string(fp) + ",\"" + r.note + "\"\n";
  }

  // The Fig.-4 style plot and the per-iteration series.
  void finish(const nlohmann::json& rows) {
    nlohmann::json series = nlohmann::json::object();
    for (const MethodRun& r : runs_)
      if (r.available && !r.traj.us.empty()) series[r.key] = r.traj.us;
    const std::vector<std::uint8_t>& coll_traj = runs_[0].traj.verdict;
    const std::filesystem::path png =
        std::filesystem::path(o_.out) / ("fig4_" + scene_.name + ".png");
    writePlot(png, scene_.name, runs_, coll_traj);
    rep_.json = {
        {"scene", scene_.name},
        {"obstacles", scene_.obstacles.size()},
        {"points", scene_.numPoints()},
        {"random_configs", rnd_.size()},
        {"random_colliding", coll_set_.size()},
        {"rows", rows},
        {"trajectory",
         {{"iterations", traj_.size()}, {"colliding", coll_traj}, {"time_us", series}}},
        {"plot", png.filename().string()}};
  }

  const BenchOptions& o_;
  const Scenario world_;
  const Checker checker_;
  const RobotModel& robot_;
  const Scene& scene_;
  const std::size_t dof_;
  const std::vector<std::vector<double>> traj_, rnd_;
  std::vector<Obb> obb_L_;
  std::vector<std::vector<Obb>> traj_boxes_, rnd_boxes_;
  std::size_t lp_n_ = 0;
  std::vector<MethodRun> runs_;
  std::vector<Job> traj_jobs_, rnd_jobs_, slow_jobs_;
  Request exact_obst_;
  std::vector<std::uint8_t> exact_obst_traj_, exact_obst_rnd_;
  std::vector<std::unique_ptr<Baseline>> baselines_;
  std::vector<std::size_t> all_traj_, free_set_, coll_set_;
  const MethodRun* lp_run_ = nullptr;
  const MethodRun* bullet_run_ = nullptr;
  SceneReport rep_;
};

SceneReport benchScene(const std::string& scene_arg, const BenchOptions& o) {
  return SceneBench(scene_arg, o).run();
}

// Time per configuration against the number of scene points: scene 2's obstacles resampled.
nlohmann::json scalingStudy(const BenchOptions& o, std::string& csv,
                            std::vector<std::string>& failures) {
  const Scenario world = loadScenario("scene2");
  std::vector<int> subdivisions = {2, 7, 23, 72};
  if (o.short_mode) subdivisions = {2, 7};
  const std::size_t n_fast = std::min<std::size_t>(static_cast<std::size_t>(o.configs), 5000);
  const std::size_t n_naive = std::min<std::size_t>(n_fast, o.short_mode ? 50 : 300);
  const auto qs = randomConfigurationRows(world.robot, n_fast, o.seed + 7);
  nlohmann::json out = nlohmann::json::array();
  std::printf("\nscaling (scene 2 boxes resampled; %zu random configurations, %zu for naive)\n",
              n_fast, n_naive);
  std::printf("%10s %12s %12s %12s %12s %12s %9s\n", "points", "fast med us", "fast free",
              "fast coll", "naive med us", "build ms", "mismatch");
  for (int n : subdivisions) {
    Scene scene = world.scene;
    SamplingOptions so;
    so.subdivisions = n;
    for (Obstacle& ob : scene.obstacles) ob.samples = sampleSurface(ob.surface_W, so, ob.name);
    const auto t0 = Clock::now();
    const Checker checker(world.robot, scene);
    const double build_ms = usSince(t0, Clock::now()) / 1000.0;
    Request fast_req, naive_req;  // the points method: how its cost grows with the samples
    fast_req.method = naive_req.method = Method::kPoints;
    naive_req.use_index = false;
    const Measured fast =
        measure(qs.size(), [&](std::size_t i) { return checker.check(qs[i], fast_req).colliding; });
    const Measured naive =
        measure(n_naive, [&](std::size_t i) { return checker.check(qs[i], naive_req).colliding; });
    std::vector<std::size_t> all, fr, co, first;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      all.push_back(i);
      (fast.verdict[i] ? co : fr).push_back(i);
    }
    for (std::size_t i = 0; i < n_naive; ++i) first.push_back(i);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < n_naive; ++i) bad += fast.verdict[i] != naive.verdict[i];
    if (bad)
      failures.push_back("scaling/" + std::to_string(scene.numPoints()) + ": " +
                         std::to_string(bad) + " verdicts differ from naive");
    const Stats sa = statsOf(fast, all), sf = statsOf(fast, fr), sc = statsOf(fast, co),
                sn = statsOf(naive, first);
    std::printf("%10zu %12s %12s %12s %12s %12s %9zu\n", scene.numPoints(), fmt(sa.median).c_str(),
                fmt(sf.median).c_str(), fmt(sc.median).c_str(), fmt(sn.median).c_str(),
                fmt(build_ms, 1).c_str(), bad);
    csv += std::to_string(scene.numPoints()) + "," + fmt(sa.median, 5) + "," + fmt(sf.median, 5) +
           "," + fmt(sc.median, 5) + "," + fmt(sa.p99, 5) + "," + fmt(sn.median, 5) + "," +
           fmt(build_ms, 4) + "," + std::to_string(bad) + "\n";
    out.push_back({{"points", scene.numPoints()},
                   {"subdivisions", n},
                   {"fast_median_us", numOrNull(sa.median)},
                   {"fast_free_median_us", numOrNull(sf.median)},
                   {"fast_colliding_median_us", numOrNull(sc.median)},
                   {"fast_p99_us", numOrNull(sa.p99)},
                   {"naive_median_us", numOrNull(sn.median)},
                   {"naive_configs", n_naive},
                   {"index_build_ms", build_ms},
                   {"mismatches", bad}});
  }
  return out;
}

// The camera frames of the point-cloud update study: two scans of a table top with clutter
// (each "pixel" lands on the table or on a box above it), 1 cm apart, in raster order and
// shuffled.
struct CloudFrames {
  PointsSoA raster[2], mixed[2];
};

CloudFrames tableScanFrames(std::uint64_t seed) {
  constexpr int kCols = 600, kRows = 500;  // 300,000 points
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto frame = [&](double shift) {
    PointsSoA p;
    p.reserve(static_cast<std::size_t>(kCols) * kRows);
    for (int r = 0; r < kRows; ++r)
      for (int c = 0; c < kCols; ++c) {
        const double x = 0.35 + 0.4 * c / kCols + shift, y = -0.4 + 0.8 * r / kRows;
        const bool clutter = std::fabs(x - 0.5) < 0.05 && std::fabs(y - 0.1) < 0.08;
        p.push_back(Vec3(x + 0.0005 * u(rng), y + 0.0005 * u(rng),
                         (clutter ? 0.2 : 0.05) + 0.001 * u(rng)));
      }
    return p;
  };
  auto shuffled = [&](const PointsSoA& p) {
    std::vector<std::size_t> perm(p.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    PointsSoA q;
    q.reserve(p.size());
    for (std::size_t i : perm) q.push_back(p[i]);
    return q;
  };
  // One generator for all four, in this order: the frames are the bench's seeded inputs.
  CloudFrames f;
  f.raster[0] = frame(0.0);
  f.raster[1] = frame(0.01);
  f.mixed[0] = shuffled(f.raster[0]);
  f.mixed[1] = shuffled(f.raster[1]);
  return f;
}

// One way of handing frames to Checker::updatePointCloud, and its times per frame.
struct CloudUpdateRow {
  const char* name;
  const char* key;
  const PointsSoA* frames;  ///< two, alternated
  bool move;                ///< moved in (&&) rather than copied (const&)
  std::vector<double> ms;
};

// reps timed updates per row after two untimed ones (they grow the buffers).
void timeCloudUpdates(Checker& checker, int cloud, int reps, std::span<CloudUpdateRow> rows) {
  for (CloudUpdateRow& row : rows)
    for (int r = 0; r < reps + 2; ++r) {
      const PointsSoA& next = row.frames[r % 2];
      PointsSoA moved;
      if (row.move) moved = next;  // outside the timed region: the caller's own buffer
      const auto t0 = Clock::now();
      if (row.move) checker.updatePointCloud(cloud, std::move(moved));
      else checker.updatePointCloud(cloud, next);
      const double ms = usSince(t0, Clock::now()) / 1000.0;
      if (r >= 2) row.ms.push_back(ms);
    }
}

// GpuChecker::updatePointCloud: the CPU's update plus the upload (goal <= 1 ms on the GPU's
// side; the CPU's part is the rows above). Prints its row and adds it to `out`.
void timeGpuCloudUpdate(const Scenario& world, const Scene& scene, int cloud,
                        const PointsSoA (&raster)[2], int reps, nlohmann::json& out) {
  std::string why;
  if (!gpu::gpuAvailable(&why)) {
    std::printf("%-36s  no GPU: %s\n", "GpuChecker", why.c_str());
    return;
  }
  gpu::GpuChecker gc(world.robot, scene);
  std::vector<double> ms;
  for (int r = 0; r < reps + 2; ++r) {
    const auto g0 = Clock::now();
    gc.updatePointCloud(cloud, raster[r % 2]);
    if (r >= 2) ms.push_back(usSince(g0, Clock::now()) / 1000.0);
  }
  std::printf("%-36s %10s %10s  (%s)\n", "GpuChecker, raster, copied in", fmt(percentile(ms, 0.5), 3).c_str(),
              fmt(percentile(ms, 0.9), 3).c_str(), gc.status().c_str());
  out["gpu_raster_copy_median_ms"] = percentile(ms, 0.5);
  out["gpu_raster_copy_p90_ms"] = percentile(ms, 0.9);
}

// Checker::updatePointCloud (issue 15): a camera-sized cloud replaced every frame, index rebuild
// included, one core. Goal: <= 2 ms for 300,000 points. Frames come in raster order, as a depth
// camera delivers them (neighbours in the array are neighbours in space), and shuffled (the worst
// case for the rebuild's memory access). Two frames alternate so every update moves every point;
// the updated checker's verdicts are then checked against a fresh one.
nlohmann::json cloudUpdateStudy(const BenchOptions& o, std::vector<std::string>& failures) {
  const Scenario world = loadScenario("scene2");
  const CloudFrames frames = tableScanFrames(o.seed + 15);
  const std::size_t n = frames.raster[0].size();
  Scene scene = world.scene;
  scene.obstacles.push_back(makePointCloudObstacle("scan", frames.raster[0], 0.0));
  const int cloud = static_cast<int>(scene.obstacles.size()) - 1;
  Checker checker(world.robot, scene);
  const int reps = o.short_mode ? 10 : 100;
  CloudUpdateRow rows[] = {
      {"raster order, copied in (const&)", "raster_copy", frames.raster, false, {}},
      {"raster order, moved in (&&)", "raster_move", frames.raster, true, {}},
      {"shuffled, copied in (const&)", "shuffled_copy", frames.mixed, false, {}}};
  timeCloudUpdates(checker, cloud, reps, rows);
  // The updated checker against one built from the same cloud.
  const auto t0 = Clock::now();
  Scene fresh_scene = world.scene;
  fresh_scene.obstacles.push_back(makePointCloudObstacle("scan", frames.mixed[1], 0.0));
  const Checker fresh(world.robot, fresh_scene);
  const double build_ms = usSince(t0, Clock::now()) / 1000.0;
  checker.updatePointCloud(cloud, frames.mixed[1]);
  std::size_t bad = 0;
  const auto qs = randomConfigurationRows(world.robot, o.short_mode ? 200 : 2000, o.seed + 16);
  for (const auto& q : qs) bad += checker.check(q).colliding != fresh.check(q).colliding;
  if (bad)
    failures.push_back("cloud update: " + std::to_string(bad) +
                       " verdicts differ from a fresh checker");
  std::printf("\npoint-cloud update (scene 2 + a %zu-point cloud, 1 core, %d frames; goal <= 2 ms)\n",
              n, reps);
  std::printf("%-36s %10s %10s\n", "updatePointCloud", "median ms", "p90 ms");
  nlohmann::json out = {{"points", n}, {"frames", reps}, {"goal_ms", 2.0}};
  for (const CloudUpdateRow& row : rows) {
    std::printf("%-36s %10s %10s\n", row.name, fmt(percentile(row.ms, 0.5), 3).c_str(),
                fmt(percentile(row.ms, 0.9), 3).c_str());
    out[std::string(row.key) + "_median_ms"] = percentile(row.ms, 0.5);
    out[std::string(row.key) + "_p90_ms"] = percentile(row.ms, 0.9);
  }
  std::printf("%-36s %10s\n", "fresh Checker (whole scene)", fmt(build_ms, 3).c_str());
  std::printf("verdicts after update vs fresh checker: %zu of %zu differ\n", bad, qs.size());
  timeGpuCloudUpdate(world, scene, cloud, frames.raster, reps, out);
  out["fresh_checker_ms"] = build_ms;
  out["verdicts_checked"] = qs.size();
  out["mismatches"] = bad;
  return out;
}

// Checker::checkBatch on scene 2's random configurations, per lane width (issue 15): one core
// per width (every width's verdicts against one check() per row), then the widest on every
// hardware thread. Widths are timed in alternation, best of several rounds, so load hits all.
nlohmann::json batchStudy(const BenchOptions& o, std::vector<std::string>& failures) {
  const Scenario world = loadScenario("scene2");
  const Checker checker(world.robot, world.scene);
  const std::size_t n = o.short_mode ? 4000 : 100000;
  const std::vector<double> rows = randomConfigurations(world.robot, n, o.seed + 17);
  const BatchLanes lanes = batchLanes();
  const int hw = benchThreads(o);
  constexpr int kRounds = 3;
  struct Row {
    int lanes, threads;
    double us = std::numeric_limits<double>::infinity();
    std::vector<std::uint8_t> v{};  // initialised here: {lanes, threads} below leaves it out
  };
  std::vector<Row> table;
  for (int w : lanes.widths) table.push_back({w, 1});
  table.push_back({lanes.best, hw});
  for (int round = 0; round < kRounds; ++round)
    for (Row& r : table) {
      std::vector<std::uint8_t> v;
      r.us = std::min(r.us, timeBatch(n, 1, [&] { return checker.checkBatch(rows, {}, r.threads, r.lanes); },
                                      &v));
      r.v = std::move(v);
    }
  const Row& scalar = table.front();
  const Row* one_core_best = &scalar;
  std::printf("\nbatch path (scene 2, %zu random configurations, exact, self-collision; %s)\n", n,
              lanes.description.c_str());
  std::printf("%-34s %9s %12s %10s %11s\n", "checkBatch", "us/config", "M configs/s", "vs 1 lane",
              "mismatches");
  nlohmann::json out = {{"configs", n}, {"best", lanes.description}, {"goal_us", 0.125}};
  for (const Row& r : table) {
    std::size_t bad = 0;
    for (std::size_t i = 0; i < n; ++i) bad += r.v[i] != scalar.v[i];
    if (bad)
      failures.push_back("batch path: " + std::to_string(r.lanes) + " lanes, " +
                         std::to_string(r.threads) + " threads: " + std::to_string(bad) +
                         " verdicts differ from check()");
    if (r.threads == 1 && r.us < one_core_best->us) one_core_best = &r;
    const std::string name = (r.lanes == 1 ? std::string("check() per row") : std::to_string(r.lanes) + " lanes") +
                             ", " + std::to_string(r.threads) + (r.threads == 1 ? " thread" : " threads");
    std::printf("%-34s %9s %12s %9sx %11zu\n", name.c_str(), fmt(r.us, 3).c_str(),
                fmt(1.0 / r.us, 2).c_str(), fmt(scalar.us / r.us, 2).c_str(), bad);
    out["rows"].push_back({{"lanes", r.lanes}, {"threads", r.threads}, {"us", r.us}, {"mismatches", bad}});
  }
  const double scaling = one_core_best->us / table.back().us;
  std::printf("goal >= 8 M configs/s per core (<= 0.125 us): %s at %s us; %d threads scale %sx "
              "(goal >= 1.8x on 2 cores)\n",
              one_core_best->us <= 0.125 ? "met" : "not met", fmt(one_core_best->us, 3).c_str(), hw,
              fmt(scaling, 2).c_str());
  out["one_core_us"] = one_core_best->us;
  out["thread_scaling"] = scaling;
  out["threads"] = hw;
  return out;
}

// Issue 15's scale table: one point-cloud obstacle of 1e3 .. 5e6 points (kMaxScenePoints) in
// front of scene 2's robot, single checks and batches of random configurations, on one core,
// on every core and on the GPU where one is usable. A cloud is the workload where the points are
// the geometry, so every backend answers the same question: the CPU's exact method, the GPU's
// points method (equal verdicts for clouds: narrow_phase.h), compared row by row.
nlohmann::json scaleStudy(const BenchOptions& o, std::vector<std::string>& failures) {
  const Scenario world = loadScenario("scene2");
  const std::size_t batch = o.short_mode ? 2000 : 100000;
  const std::size_t singles = o.short_mode ? 200 : 2000;
  const std::vector<double> rows = randomConfigurations(world.robot, batch, o.seed + 18);
  const auto qs = randomConfigurationRows(world.robot, singles, o.seed + 19);
  const int hw = benchThreads(o);
  std::mt19937_64 rng(o.seed + 20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::printf("\nscale (scene 2's robot, one point cloud; %zu single checks, batches of %zu; "
              "us per configuration)\n",
              singles, batch);
  std::printf("%9s %10s %12s %12s %12s %12s %12s %10s\n", "points", "colliding", "check 1 core",
              "check GPU", "batch 1 core", "batch all", "batch GPU", "mismatch");
  nlohmann::json out = nlohmann::json::array();
  std::vector<std::size_t> sizes = {1000, 10000, 100000, 1000000, kMaxScenePoints};
  if (o.short_mode) sizes = {1000, 100000};
  for (std::size_t n : sizes) {
    // A slab in the arm's reach (x 0.2 .. 0.7 m, y -0.4 .. 0.4, z 0 .. 0.3): a cluttered scan.
    PointsSoA pts;
    pts.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      pts.push_back(Vec3(0.2 + 0.5 * u(rng), -0.4 + 0.8 * u(rng), 0.3 * u(rng) * u(rng)));
    Scene scene = world.scene;
    scene.obstacles.clear();
    scene.obstacles.push_back(makePointCloudObstacle("scan", std::move(pts), 0.0));
    const Checker checker(world.robot, scene);
    Request cpu_req;  // exact
    Request gpu_req;
    gpu_req.method = Method::kPoints;  // a cloud's points are the geometry: the same verdicts
    const Measured one =
        measure(qs.size(), [&](std::size_t i) { return checker.check(qs[i], cpu_req).colliding; });
    std::vector<std::uint8_t> v1, vall;
    const double b1 = timeBatch(batch, 1, [&] { return checker.checkBatch(rows, cpu_req, 1); }, &v1);
    const double ball = timeBatch(batch, 2, [&] { return checker.checkBatch(rows, cpu_req, hw); }, &vall);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < batch; ++i) bad += v1[i] != vall[i];
    double g_one = std::numeric_limits<double>::quiet_NaN(), g_batch = g_one;
    std::string why;
    if (gpu::gpuAvailable(&why)) {
      gpu::GpuChecker gc(world.robot, scene);
      const Measured g = measure(qs.size(), [&](std::size_t i) { return gc.check(qs[i], gpu_req).colliding; });
      g_one = percentile(g.us, 0.5);
      for (std::size_t i = 0; i < qs.size(); ++i) bad += g.verdict[i] != one.verdict[i];
      std::vector<std::uint8_t> vg(batch);
      g_batch = timeBatch(batch, 2, [&] {
        gc.checkBatch(rows, vg, gpu_req);
        return vg;
      }, &vg);
      for (std::size_t i = 0; i < batch; ++i) bad += vg[i] != v1[i];
    }
    const double c_one = percentile(one.us, 0.5);
    if (bad)
      failures.push_back("scale/" + std::to_string(n) + ": " + std::to_string(bad) +
                         " verdicts differ between backends");
    std::size_t hits = 0;
    for (std::uint8_t v : v1) hits += v;
    const double frac = static_cast<double>(hits) / static_cast<double>(batch);
    std::printf("%9zu %9.1f%% %12s %12s %12s %12s %12s %10zu\n", n, 100.0 * frac, fmt(c_one).c_str(),
                fmt(g_one).c_str(),
                fmt(b1).c_str(), fmt(ball).c_str(), fmt(g_batch).c_str(), bad);
    out.push_back({{"points", n},
                   {"colliding_fraction", frac},
                   {"check_cpu_median_us", numOrNull(c_one)},
                   {"check_gpu_median_us", numOrNull(g_one)},
                   {"batch_cpu_1_us", b1},
                   {"batch_cpu_all_us", ball},
                   {"batch_gpu_us", numOrNull(g_batch)},
                   {"threads", hw},
                   {"mismatches", bad}});
  }
  std::printf("points above %zu are refused (kMaxScenePoints)\n", kMaxScenePoints);
  return out;
}

// The GPU benchmark (the same code as manipcd_gpu_bench) on the built-in scenes named in --scenes.
void runGpuBenchFor(const BenchOptions& o) {
#if defined(MANIPCD_HAVE_GPU_BENCH)
  std::string why;
  if (!gpu::gpuAvailable(&why)) fail("manipcd bench --gpu", "no usable GPU: " + why);
  std::vector<std::string> args = {"--synthetic"};
  std::stringstream list(o.scenes);
  for (std::string item; std::getline(list, item, ',');) {
    if (item.empty()) continue;
    const std::filesystem::path p = resolveScene(item);
    if (p.parent_path() != assetsDir() / "scenes")
      fail("manipcd bench --gpu", "'" + item + "': the GPU benchmark runs the built-in scenes only");
    args.insert(args.end(), {"--scene", p.stem().string()});
  }
  if (o.short_mode) args.push_back("--quick");
  std::filesystem::create_directories(o.out);
  args.insert(args.end(), {"--out", (std::filesystem::path(o.out) / "gpu.md").string()});
  const int rc = gpu::runGpuBench(args);
  if (rc != 0) throw ExitStatus{rc};
#else
  (void)o;
  fail("manipcd bench --gpu", "this manipcd was built without CUDA (MANIPCD_WITH_CUDA)");
#endif
}

void runBench(BenchOptions o) {
  if (o.gpu) {
    runGpuBenchFor(o);
    return;
  }
  if (o.short_mode) {
    o.configs = std::min(o.configs, 200);
    o.iterations = std::min(o.iterations, 20);
  }
  if (o.configs < 1 || o.iterations < 1)
    fail("manipcd bench", "--configs and --iterations must be >= 1");
  std::filesystem::create_directories(o.out);
  std::vector<std::string> scenes;
  std::stringstream ss(o.scenes);
  for (std::string s; std::getline(ss, s, ',');)
    if (!s.empty()) scenes.push_back(s.size() <= 2 ? "scene" + s : s);

  const std::string command =
      "manipcd bench --scenes " + o.scenes + " --iterations " + std::to_string(o.iterations) +
      " --configs " + std::to_string(o.configs) +
      (o.lp_configs ? " --lp-configs " + std::to_string(o.lp_configs) : "") +
      (o.short_mode ? " --short" : "") + (o.scale ? " --scale" : "") + " --out " + o.out;
  std::printf("manipcd bench on %s, %s\n%s\n", machineDescription().c_str(), utcNow().c_str(),
              command.c_str());
  std::printf(
      "Times per configuration (us). FK is included for manipcd's methods, excluded for the "
      "baselines.\n");

  std::string csv =
      "scene,set,method,n,median_us,p99_us,mean_us,speedup_vs_naive,speedup_vs_bullet,reference,"
      "mismatches,conservative_extra,note\n";
  nlohmann::json scene_json = nlohmann::json::array();
  std::vector<std::string> failures;
  for (const std::string& s : scenes) {
    SceneReport r = benchScene(s, o);
    csv += r.csv;
    scene_json.push_back(r.json);
    failures.insert(failures.end(), r.failures.begin(), r.failures.end());
  }
  nlohmann::json scaling = nlohmann::json::array();
  std::string scaling_csv =
      "points,fast_median_us,fast_free_median_us,fast_colliding_median_us,fast_p99_us,"
      "naive_median_us,index_build_ms,mismatches\n";
  if (!o.no_scaling) scaling = scalingStudy(o, scaling_csv, failures);
  const nlohmann::json cloud_update = cloudUpdateStudy(o, failures);
  const nlohmann::json batch = batchStudy(o, failures);
  const nlohmann::json scale = o.scale ? scaleStudy(o, failures) : nlohmann::json();

  const std::filesystem::path dir(o.out);
  writeFileAtomic(dir / "bench.csv", csv);
  if (!o.no_scaling) writeFileAtomic(dir / "scaling.csv", scaling_csv);
  const nlohmann::json doc = {{"machine", machineDescription()},
                              {"date", utcNow()},
                              {"command", command},
                              {"gpu", gpu::gpuDescription()},
                              {"fcl", fclBuilt()},
                              {"scenes", scene_json},
                              {"scaling", scaling},
                              {"cloud_update", cloud_update},
                              {"batch", batch},
                              {"scale", scale},
                              {"failures", failures},
                              {"agree", failures.empty()}};
  writeFileAtomic(dir / "bench.json", doc.dump(1) + "\n");
  std::printf("\nwrote %s/bench.csv, bench.json, fig4_*.png%s\n", o.out.c_str(),
              o.no_scaling ? "" : ", scaling.csv");
  if (!failures.empty()) {
    std::fprintf(stderr, "manipcd bench: verdicts disagree:\n");
    for (const std::string& f : failures) std::fprintf(stderr, "  %s\n", f.c_str());
    throw ExitStatus{1};
  }
  std::printf("all verdicts agree with their references\n");
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the paper's methods, the fast CPU path, Bullet and FCL; check every verdict");
  cmd->add_option("--scenes", o->scenes, "Comma-separated scenes (1,2,3 or YAML paths)")
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "Trajectory iterations (the scene's, resampled)")
      ->capture_default_str();
  cmd->add_option("--configs", o->configs, "Random configurations per scene")
      ->capture_default_str();
  cmd->add_option("--lp-configs", o->lp_configs,
                  "Random configurations for method 1 and the baselines (0: all)")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the batched row (0: all cores)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the random configurations")->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory (CSV, JSON, PNG)")->capture_default_str();
  cmd->add_flag("--short", o->short_mode, "Smoke mode: 200 configurations, 20 iterations");
  cmd->add_flag("--no-scaling", o->no_scaling, "Skip the points scaling study");
  cmd->add_flag("--scale", o->scale,
                "Also the scale table: one point cloud of 1e3 .. 5e6 points, single checks and "
                "batches on one core, every core and the GPU");
  cmd->add_flag("--gpu", o->gpu,
                "The GPU benchmark instead (ceilings, kernels, latencies, Bullet dispatch, paper loop "
                "vs the CPU); writes <out>/gpu.md. Needs a CUDA build and a GPU");
  cmd->callback([o] { runBench(*o); });
}

}  // namespace manipcd::sim
