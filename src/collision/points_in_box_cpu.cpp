#include "collision/points_in_box_cpu.h"

#include <cmath>
#include <cstdint>

namespace manipcd::raw {

namespace {

// One block, branch free. GCC 12 does not vectorise a double compare feeding an integer OR
// reduction on its own ("no vectype"); the simd pragma (compiled with -fopenmp-simd, no OpenMP
// runtime) lets it.
[[gnu::always_inline]] inline bool anyInBlock(const BoxW<double>& b, const double* __restrict x, const double* __restrict y,
                const double* __restrict z, int len) {
  const double cx = b.c[0], cy = b.c[1], cz = b.c[2];
  const double a00 = b.axis[0][0], a01 = b.axis[0][1], a02 = b.axis[0][2];
  const double a10 = b.axis[1][0], a11 = b.axis[1][1], a12 = b.axis[1][2];
  const double a20 = b.axis[2][0], a21 = b.axis[2][1], a22 = b.axis[2][2];
  const double h0 = b.h[0], h1 = b.h[1], h2 = b.h[2];
  std::int64_t hits = 0;
#pragma omp simd reduction(| : hits)
  for (int i = 0; i < len; ++i) {
    const double dx = x[i] - cx, dy = y[i] - cy, dz = z[i] - cz;
    const double u0 = a00 * dx + a01 * dy + a02 * dz;
    const double u1 = a10 * dx + a11 * dy + a12 * dz;
    const double u2 = a20 * dx + a21 * dy + a22 * dz;
    hits |= (std::fabs(u0) <= h0) & (std::fabs(u1) <= h1) & (std::fabs(u2) <= h2);
  }
  return hits != 0;
}

}  // namespace

// A portable binary that still uses 256-bit vectors where the CPU has them.
__attribute__((target_clones("avx2", "default")))
std::size_t firstPointInBox(const BoxW<double>& b, const double* x, const double* y,
                            const double* z, std::size_t n) {
  constexpr std::size_t kBlock = 64;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const int len = static_cast<int>(start + kBlock < n ? kBlock : n - start);
    if (!anyInBlock(b, x + start, y + start, z + start, len)) continue;
    // Same predicate as the block test (pointInBox), so the found index agrees with it.
    for (std::size_t i = start; i < start + len; ++i)
      if (pointInBox(b, x[i], y[i], z[i])) return i;
  }
  return n;
}

}  // namespace manipcd::raw
