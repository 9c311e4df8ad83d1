// `manipcd validate`: every method against Bullet's GJK + EPA on random configurations.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"
#include "render/line_plot.h"
#include "sim/commands.h"
#include "sim/scenario.h"
#include "sim/validation.h"

namespace manipcd::sim {

namespace {

struct ValidateCliOptions {
  std::string scene;
  std::size_t configs = 2000;
  std::uint64_t seed = 1;
  int threads = 1;
  double band = 1e-9;
  std::string out;
  std::vector<int> density;
  std::size_t density_configs = 0;
  bool quiet = false;
};

double rate(std::uint64_t n, std::uint64_t d) { return d == 0 ? 0.0 : static_cast<double>(n) / d; }

// Configuration-level rates: FN over colliding configurations, FP over all of them.
double fnRate(const Confusion& c) { return rate(c.fn, c.tp + c.fn); }
double fpRate(const Confusion& c) { return rate(c.fp, c.total()); }

nlohmann::json toJson(const Confusion& c) {
  return {{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"tn", c.tn}, {"in_band", c.in_band}};
}

nlohmann::json toJson(const MethodStats& m) {
  return {{"method", m.name},
          {"pairs", toJson(m.pairs)},
          {"configs", toJson(m.configs)},
          {"max_disagreement_distance", m.max_disagreement_distance},
          {"max_fn_depth", m.max_fn_depth},
          {"mean_fn_depth", m.pairs.fn ? m.sum_fn_depth / m.pairs.fn : 0.0},
          {"max_fp_distance", m.max_fp_distance},
          {"config_fn_rate", fnRate(m.configs)},
          {"config_fp_rate", fpRate(m.configs)}};
}

void csvRow(std::ostringstream& os, const std::string& scope, const MethodStats& m,
            const char* level, const Confusion& c) {
  os << scope << ',' << m.name << ',' << level << ',' << c.tp << ',' << c.fp << ',' << c.fn << ','
     << c.tn << ',' << c.in_band << ',' << m.max_disagreement_distance << ',' << m.max_fn_depth
     << ',' << (m.pairs.fn ? m.sum_fn_depth / m.pairs.fn : 0.0) << ',' << m.max_fp_distance << '\n';
}

void printMethod(const std::string& scope, const MethodStats& m) {
  for (int k = 0; k < 2; ++k) {
    const Confusion& c = k == 0 ? m.pairs : m.configs;
    std::printf("%-9s %-10s %-6s %9llu %8llu %8llu %10llu %7llu", k == 0 ? scope.c_str() : "",
                k == 0 ? m.name.c_str() : "", k == 0 ? "pair" : "config",
                static_cast<unsigned long long>(c.tp), static_cast<unsigned long long>(c.fp),
                static_cast<unsigned long long>(c.fn), static_cast<unsigned long long>(c.tn),
                static_cast<unsigned long long>(c.in_band));
    if (k == 0)
      std::printf("  %10.3g  %9.3g %9.3g\n", m.max_disagreement_distance, m.max_fn_depth,
                  m.pairs.fn ? m.sum_fn_depth / m.pairs.fn : 0.0);
    else
      std::printf("  FN %.3f %% of colliding, FP %.3f %% of all\n", 100 * fnRate(c),
                  100 * fpRate(c));
  }
}

// The run's counts, the confusion tables and the density study on the terminal.
void printReport(const ValidationReport& r) {
  std::printf("scene %s: %zu configurations, %zu links x %zu obstacles, %zu self pairs (set I); "
              "reference GJK+EPA (margins 0, both orders): %llu pairs queried, %llu order "
              "conflicts settled by certificates, %llu unsettled; band %.0e m; %.1f s\n",
              r.scene.c_str(), r.configs, r.links, r.obstacles, r.self_pairs,
              static_cast<unsigned long long>(r.gjk_calls),
              static_cast<unsigned long long>(r.reference_conflicts),
              static_cast<unsigned long long>(r.reference_failures), r.band, r.seconds);
  if (!r.mesh_reference.empty()) {
    const MeshReferenceCounts& m = r.mesh;
    if (r.mesh_reference == "referee")
      std::printf("mesh obstacles: reference = the referee alone (built without FCL): %llu pairs\n",
                  static_cast<unsigned long long>(m.referee_calls));
    else
      std::printf("mesh obstacles: reference FCL 0.7 box vs OBBRSS BVH: %llu pairs queried, %llu "
                  "disagreements with exact settled by the referee (%llu by containment in a closed "
                  "mesh; FCL overruled in %llu)\n",
                  static_cast<unsigned long long>(m.fcl_calls),
                  static_cast<unsigned long long>(m.settled),
                  static_cast<unsigned long long>(m.containment),
                  static_cast<unsigned long long>(m.fcl_overruled));
    if (m.inconsistent)
      std::printf("mesh obstacles: %llu pairs where the referee contradicts FCL and exact together\n",
                  static_cast<unsigned long long>(m.inconsistent));
  }
  std::printf("%-9s %-10s %-6s %9s %8s %8s %10s %7s  %10s  %9s %9s\n", "pairs", "method", "level",
              "TP", "FP", "FN", "TN", "in-band", "max|d|dis", "FNdepth", "FNmean");
  for (const MethodStats& m : r.obstacle) printMethod("obstacle", m);
  for (const MethodStats& m : r.self) printMethod("self", m);
  if (!r.density.empty()) {
    std::printf("density study (%s): n = subdivisions per edge (10 = the paper's 11x11 grid)\n",
                r.scene.c_str());
    std::printf("%4s %8s %8s  %12s %12s  %12s %12s %12s\n", "n", "points", "rho[mm]",
                "pts FN%col", "pts FP%all", "cert FN", "cert FP%all", "cert FPpairs");
    for (const DensityRow& d : r.density)
      std::printf("%4d %8zu %8.3f  %12.3f %12.3f  %12llu %12.3f %12llu\n", d.subdivisions, d.points,
                  1000 * d.covering_radius, 100 * fnRate(d.points_method.configs),
                  100 * fpRate(d.points_method.configs),
                  static_cast<unsigned long long>(d.certified.pairs.fn),
                  100 * fpRate(d.certified.configs),
                  static_cast<unsigned long long>(d.certified.pairs.fp));
  }
}

void writeValidationJson(const std::filesystem::path& out_dir, const Scenario& world,
                         const ValidationReport& r) {
  nlohmann::json doc = {{"scene", r.scene},
                        {"scene_file", world.scene.source.string()},
                        {"configs", r.configs},
                        {"seed", r.seed},
                        {"links", r.links},
                        {"obstacles", r.obstacles},
                        {"self_pairs", r.self_pairs},
                        {"band", r.band},
                        {"reference",
                         "btGjkPairDetector + btVoronoiSimplexSolver + btGjkEpaPenetrationDepthSolver,"
                         " margins 0, m_maximumDistanceSquared = BT_LARGE_FLOAT, both argument "
                         "orders; order conflicts settled by a checked common point or Farkas "
                         "vector"},
                        {"gjk_calls", r.gjk_calls},
                        {"reference_conflicts", r.reference_conflicts},
                        {"reference_failures", r.reference_failures},
                        {"mesh_reference", r.mesh_reference},
                        {"mesh_fcl_calls", r.mesh.fcl_calls},
                        {"mesh_settled_by_referee", r.mesh.settled},
                        {"mesh_settled_by_containment", r.mesh.containment},
                        {"mesh_fcl_overruled", r.mesh.fcl_overruled},
                        {"mesh_referee_calls", r.mesh.referee_calls},
                        {"mesh_inconsistent", r.mesh.inconsistent},
                        {"seconds", r.seconds}};
  doc["obstacle_pairs"] = nlohmann::json::array();
  for (const MethodStats& m : r.obstacle) doc["obstacle_pairs"].push_back(toJson(m));
  doc["self_pairs_methods"] = nlohmann::json::array();
  for (const MethodStats& m : r.self) doc["self_pairs_methods"].push_back(toJson(m));
  doc["density"] = nlohmann::json::array();
  for (const DensityRow& d : r.density)
    doc["density"].push_back({{"subdivisions", d.subdivisions},
                              {"points", d.points},
                              {"covering_radius", d.covering_radius},
                              {"points_method", toJson(d.points_method)},
                              {"certified", toJson(d.certified)}});
  writeFileAtomic(out_dir / ("validation-" + r.scene + ".json"), doc.dump(1) + "\n");
}

void writeConfusionCsv(const std::filesystem::path& out_dir, const ValidationReport& r) {
  std::ostringstream csv;
  csv.precision(9);
  csv << "scope,method,level,tp,fp,fn,tn,in_band,max_disagreement_distance,max_fn_depth,"
         "mean_fn_depth,max_fp_distance\n";
  for (const MethodStats& m : r.obstacle) {
    csvRow(csv, "obstacle", m, "pair", m.pairs);
    csvRow(csv, "obstacle", m, "config", m.configs);
  }
  for (const MethodStats& m : r.self) {
    csvRow(csv, "self", m, "pair", m.pairs);
    csvRow(csv, "self", m, "config", m.configs);
  }
  writeFileAtomic(out_dir / ("confusion-" + r.scene + ".csv"), csv.str());
}

// The density study as CSV and as a plot of both error rates against the covering radius.
void writeDensityStudy(const std::filesystem::path& out_dir, const ValidationReport& r) {
  if (r.density.empty()) return;
  std::ostringstream d;
  d.precision(9);
  d << "subdivisions,points,covering_radius,method,pair_tp,pair_fp,pair_fn,pair_tn,"
       "config_tp,config_fp,config_fn,config_tn,config_fn_rate,config_fp_rate,max_fn_depth\n";
  render::LinePlot lp;
  lp.title = r.scene + ": sampling density (" + std::to_string(r.configs) +
             " configurations)";
  lp.x_label = "Covering radius rho of the samples (mm)";
  lp.y_label = "% of configurations";
  render::Series fn{"points: false negatives (% of colliding)", {}, {}, {200, 30, 30}};
  render::Series fp{"certified: false positives (% of all)", {}, {}, {30, 80, 200}};
  for (const DensityRow& row : r.density) {
    for (const MethodStats* m : {&row.points_method, &row.certified})
      d << row.subdivisions << ',' << row.points << ',' << row.covering_radius << ','
        << m->name << ',' << m->pairs.tp << ',' << m->pairs.fp << ',' << m->pairs.fn << ','
        << m->pairs.tn << ',' << m->configs.tp << ',' << m->configs.fp << ','
        << m->configs.fn << ',' << m->configs.tn << ',' << fnRate(m->configs) << ','
        << fpRate(m->configs) << ',' << m->max_fn_depth << '\n';
    fn.x.push_back(1000 * row.covering_radius);
    fn.y.push_back(100 * fnRate(row.points_method.configs));
    fp.x.push_back(1000 * row.covering_radius);
    fp.y.push_back(100 * fpRate(row.certified.configs));
  }
  lp.series = {fn, fp};
  writeFileAtomic(out_dir / ("density-" + r.scene + ".csv"), d.str());
  render::writePngAtomic(out_dir / ("density-" + r.scene + ".png"), render::rasterise(lp));
}

// Exit 1 where a guarantee fails, after every output is written.
void checkGuarantees(const ValidationReport& r) {
  // The guarantee of certified mode: any false negative is a bug, not a statistic.
  std::uint64_t missed = r.obstacleMethod("certified").pairs.fn;
  double deepest = r.obstacleMethod("certified").max_fn_depth;
  for (const DensityRow& d : r.density) {
    missed += d.certified.pairs.fn;
    deepest = std::max(deepest, d.certified.max_fn_depth);
  }
  if (missed > 0) {
    std::fprintf(stderr,
                 "manipcd validate: certified mode missed %llu colliding pair%s (deepest %.3g m "
                 "inside): its zero-false-negative guarantee does not hold\n",
                 static_cast<unsigned long long>(missed), missed == 1 ? "" : "s", deepest);
    throw ExitStatus{1};
  }
  if (r.mesh.inconsistent > 0) {
    std::fprintf(stderr,
                 "manipcd validate: on %llu mesh pairs the referee contradicts FCL and the exact "
                 "method together: a reference is wrong\n",
                 static_cast<unsigned long long>(r.mesh.inconsistent));
    throw ExitStatus{1};
  }
  // The guarantee of the exact method (the default): no miss, and no false alarm outside the
  // band, for link-obstacle and self pairs alike.
  for (const MethodStats* m : {&r.obstacleMethod("exact"), &r.self.front()}) {
    if (m->pairs.fn == 0 && m->pairs.fp == 0) continue;
    std::fprintf(stderr,
                 "manipcd validate: the exact method disagrees with the reference outside the "
                 "%.3g m band: %llu missed and %llu false colliding pairs\n",
                 r.band, static_cast<unsigned long long>(m->pairs.fn),
                 static_cast<unsigned long long>(m->pairs.fp));
    throw ExitStatus{1};
  }
}

void runValidate(const ValidateCliOptions& o) {
  ValidationOptions opts;
  opts.configs = o.configs;
  opts.seed = o.seed;
  opts.threads = o.threads;
  opts.band = o.band;
  opts.density_subdivisions = o.density;
  opts.density_configs = o.density_configs;
  // The scene first: an input that does not load leaves no output directory behind (issue 16).
  // The directory is still made before the (long) validation run, so that an unwritable one fails
  // at once.
  const Scenario world = loadScenario(o.scene);
  // The references are Bullet's GJK and method 1 on solids; a cloud has none (its exactness is
  // tested against brute force in tests/collision/test_point_cloud.cpp).
  requireSolidObstacles(world.scene, "validate compares solids (check a cloud with manipcd check)");
  std::filesystem::path out_dir;
  if (!o.out.empty()) {
    out_dir = o.out;
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || !std::filesystem::is_directory(out_dir))
      fail(o.out, "cannot create output directory: " + ec.message());
  }
  if (!o.quiet)
    std::printf("validating %s: %zu configurations (seed %llu, %d thread%s)...\n",
                world.scene.name.c_str(), o.configs, static_cast<unsigned long long>(o.seed),
                o.threads, o.threads == 1 ? "" : "s");
  const ValidationReport r = runValidation(world.robot, world.scene, opts);

  printReport(r);
  if (!out_dir.empty()) {
    writeValidationJson(out_dir, world, r);
    writeConfusionCsv(out_dir, r);
    writeDensityStudy(out_dir, r);
    if (!o.quiet) std::printf("wrote %s/{validation,confusion%s}-%s.*\n", out_dir.c_str(),
                              r.density.empty() ? "" : ",density", r.scene.c_str());
  }

  checkGuarantees(r);
}

}  // namespace

void addValidateCommand(CLI::App& app) {
  auto o = std::make_shared<ValidateCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Compare the exact method, method 1, method 2 and certified mode with Bullet's GJK+EPA on "
      "random configurations (exit 1 if the exact method disagrees outside the band or certified "
      "mode misses a contact)");
  cmd->add_option("--scene", o->scene, "Scene YAML or built-in name (default scene1)");
  cmd->add_option("--configs", o->configs, "Random configurations (uniform in joint limits)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the configurations")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (results do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--band", o->band,
                  "Tolerance band (m): disagreements with |d_ref| below it are counted apart")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Directory for JSON, CSV and PNG outputs (created)");
  cmd->add_option("--density", o->density,
                  "Sampling-density study at these subdivision levels, e.g. 10,15,20,30,40")
      ->delimiter(',');
  cmd->add_option("--density-configs", o->density_configs,
                  "Configurations for the density study (default: all)");
  cmd->add_flag("--quiet", o->quiet, "Print only the tables");
  cmd->callback([o] { runValidate(*o); });
}

}  // namespace manipcd::sim
