// `manipcd bench --short` as CI runs it: exit 0, every method's verdicts agree with its reference,
// and the CSV, JSON and PNG outputs parse. No timing assertions.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "util/cli.h"

namespace {

namespace fs = std::filesystem;

using manipcd::test::slurp;

TEST(Bench, ShortModeRunsAndEveryVerdictAgrees) {
  const fs::path dir = fs::temp_directory_path() / ("manipcd_bench_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string(MANIPCD_CLI) + " bench --short --scenes 1,2,3 --out " +
                          dir.string() + " >" + (dir.string() + ".log") + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir.string() + ".log");

  const nlohmann::json doc = nlohmann::json::parse(slurp(dir / "bench.json"));
  EXPECT_TRUE(doc.at("agree").get<bool>()) << doc.at("failures").dump();
  ASSERT_EQ(doc.at("scenes").size(), 3u);
  for (const auto& scene : doc.at("scenes")) {
    std::set<std::string> methods;
    for (const auto& row : scene.at("rows")) {
      methods.insert(row.at("method").get<std::string>());
      if (!row.at("available").get<bool>()) continue;
      // Exact methods, points methods and baselines all have verdicts checked where a
      // reference exists; the strict ones (fast path, batch, certified misses) agree exactly.
      if (row.at("strict").get<bool>()) {
        EXPECT_EQ(row.at("mismatches").get<int>(), 0)
            << scene.at("scene") << " " << row.at("set") << " " << row.at("method");
        EXPECT_GT(row.at("verdicts_checked").get<int>(), 0) << row.at("method");
      }
      EXPECT_TRUE(row.at("median_us").is_number() || row.at("mean_us").is_number());
    }
    for (const char* m :
         {"naive", "lp", "gpu", "exact", "fast", "fast_mt", "certified", "bullet", "fcl_prim",
          "fcl_prim_fk", "fcl_mesh"})
      EXPECT_TRUE(methods.count(m)) << "no row for " << m;
    // The Fig.-4 plot is a PNG.
    const std::string png = slurp(dir / scene.at("plot").get<std::string>());
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }
  // CSV: a header and one line per (scene, set, method).
  std::stringstream csv(slurp(dir / "bench.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("scene,set,method,n,median_us", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) rows += !line.empty();
  EXPECT_GE(rows, 3 * 3 * 9);
  EXPECT_FALSE(doc.at("scaling").empty());
  fs::remove_all(dir);
}

}  // namespace
