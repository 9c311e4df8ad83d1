// The cost of reading meshes in the helper (issue 16): the same binary STL read in this process
// with assimp, and through the helper (posix_spawn, pipe, decode), then through loadMeshFile
// (helper plus the joining and checks). Not a test: it prints medians, documented in
// docs/reliability.md. Without an argument it writes a 66,000-triangle torus first.
//   build/tests/scene/bench_mesh_reader [FILE.stl] [RUNS]
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "manipcd/scene/scene.h"
#include "geometry/mesh_reader/assimp_reader.h"
#include "geometry/mesh_reader/client.h"

namespace {

namespace fs = std::filesystem;

// A torus of 300 x 110 quads, two triangles each: 66,000 triangles.
void writeTorus(const fs::path& file) {
  constexpr int kU = 300, kV = 110;
  auto point = [](int u, int v) {
    const double a = 2 * M_PI * u / kU, b = 2 * M_PI * v / kV;
    return std::array<float, 3>{static_cast<float>((1 + 0.3 * std::cos(b)) * std::cos(a)),
                                static_cast<float>((1 + 0.3 * std::cos(b)) * std::sin(a)),
                                static_cast<float>(0.3 * std::sin(b))};
  };
  std::ofstream out(file, std::ios::binary);
  const std::string header(80, ' ');
  out.write(header.data(), 80);
  const std::uint32_t count = 2 * kU * kV;
  out.write(reinterpret_cast<const char*>(&count), 4);
  auto triangle = [&](const std::array<float, 3>& a, const std::array<float, 3>& b,
                      const std::array<float, 3>& c) {
    const float normal[3] = {0, 0, 0};
    out.write(reinterpret_cast<const char*>(normal), 12);
    for (const auto* p : {&a, &b, &c}) out.write(reinterpret_cast<const char*>(p->data()), 12);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  };
  for (int u = 0; u < kU; ++u) {
    for (int v = 0; v < kV; ++v) {
      const auto p00 = point(u, v), p10 = point(u + 1, v), p01 = point(u, v + 1),
                 p11 = point(u + 1, v + 1);
      triangle(p00, p10, p11);
      triangle(p00, p11, p01);
    }
  }
}

// CPU time (user + system) of this process and of its reaped children (the helper), in ms.
double cpuMs() {
  double ms = 0;
  for (const int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    ::getrusage(who, &u);
    for (const timeval& t : {u.ru_utime, u.ru_stime}) ms += t.tv_sec * 1e3 + t.tv_usec * 1e-3;
  }
  return ms;
}

struct Timing {
  double wall_ms, cpu_ms;  ///< medians over the runs
};

// Medians of the wall-clock time and of the CPU time (both processes): on a shared, loaded
// machine the wall clock mostly measures waiting for a core, the CPU time what the work costs.
template <class F>
Timing median(int runs, F&& f) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < runs; ++i) {
    const double c0 = cpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    wall.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(cpuMs() - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace manipcd;
  fs::path file =
      argc > 1 ? fs::path(argv[1]) : fs::temp_directory_path() / "manipcd_torus_66k.stl";
  if (argc <= 1) writeTorus(file);
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 21;
  try {
    std::size_t triangles = 0;
    const Timing in_process = median(
        runs, [&] { triangles = mesh_reader::readWithAssimp(file.string()).triangles.size() / 3; });
    const Timing helper =
        median(runs, [&] { (void)mesh_reader::readIsolated(file, file.string()); });
    const Timing loader = median(runs, [&] { (void)loadMeshFile(file); });
    std::printf("%s: %zu triangles, %ju bytes, median of %d runs\n", file.c_str(), triangles,
                static_cast<std::uintmax_t>(fs::file_size(file)), runs);
    std::printf("                                         wall ms   CPU ms (both processes)\n");
    std::printf("  assimp in this process                %8.1f %8.1f\n", in_process.wall_ms,
                in_process.cpu_ms);
    std::printf("  through the helper                    %8.1f %8.1f   (+%.1f ms wall, +%.1f ms CPU)\n",
                helper.wall_ms, helper.cpu_ms, helper.wall_ms - in_process.wall_ms,
                helper.cpu_ms - in_process.cpu_ms);
    std::printf("  loadMeshFile (helper, joining, checks) %7.1f %8.1f\n", loader.wall_ms,
                loader.cpu_ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  if (argc <= 1) fs::remove(file);
  return 0;
}
