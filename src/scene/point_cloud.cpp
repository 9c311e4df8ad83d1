#include "scene/point_cloud.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>
#include <unordered_set>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"
#include "geometry/mesh_reader/client.h"

namespace manipcd {

static_assert(mesh_reader::kMaxPoints == kMaxScenePoints,
              "the helper's cap on a cloud file is the scene's cap on points");

namespace {

// Bounds of v[0, n) and whether every |v_i| <= limit (false for NaN and infinities too), in one
// branch-free pass: four independent pairs of lanes, as a single running minimum would wait on
// each comparison (2.5 ms for 300,000 points against 0.2 ms). kCopy: v is also copied to out.
template <bool kCopy>
bool boundsWithin(const double* v, std::size_t n, double limit, double& lo, double& hi,
                  double* out = nullptr) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  if (n == 0) return true;
  const __m128d sign = _mm_set1_pd(-0.0), lim = _mm_set1_pd(limit);
  __m128d mn[4], mx[4], ok[4];
  for (int a = 0; a < 4; ++a) {
    mn[a] = _mm_set1_pd(lo);
    mx[a] = _mm_set1_pd(hi);
    ok[a] = _mm_castsi128_pd(_mm_set1_epi32(-1));
  }
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int a = 0; a < 4; ++a) {
      const __m128d x = _mm_loadu_pd(v + i + 2 * a);
      if constexpr (kCopy) _mm_storeu_pd(out + i + 2 * a, x);
      ok[a] = _mm_and_pd(ok[a], _mm_cmple_pd(_mm_andnot_pd(sign, x), lim));
      mn[a] = _mm_min_pd(mn[a], x);
      mx[a] = _mm_max_pd(mx[a], x);
    }
  const __m128d m = _mm_min_pd(_mm_min_pd(mn[0], mn[1]), _mm_min_pd(mn[2], mn[3]));
  const __m128d M = _mm_max_pd(_mm_max_pd(mx[0], mx[1]), _mm_max_pd(mx[2], mx[3]));
  const __m128d k = _mm_and_pd(_mm_and_pd(ok[0], ok[1]), _mm_and_pd(ok[2], ok[3]));
  bool good = _mm_movemask_pd(k) == 3;
  lo = std::min(_mm_cvtsd_f64(m), _mm_cvtsd_f64(_mm_unpackhi_pd(m, m)));
  hi = std::max(_mm_cvtsd_f64(M), _mm_cvtsd_f64(_mm_unpackhi_pd(M, M)));
  for (; i < n; ++i) {
    if constexpr (kCopy) out[i] = v[i];
    good = good && std::fabs(v[i]) <= limit;
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  return good;
}

}  // namespace

void checkPointCloudShape(const PointsSoA& p, const std::string& what) {
  if (p.y.size() != p.size() || p.z.size() != p.size())
    fail(what, "point cloud arrays x, y, z differ in length");
  if (p.size() > kMaxScenePoints)
    fail(what, "point cloud has " + std::to_string(p.size()) + " points, above the limit of " +
                   std::to_string(kMaxScenePoints));
}

bool copyPointCloud(const PointsSoA& p, PointsSoA& to, const std::string& what,
                    CloudBounds& b) {
  checkPointCloudShape(p, what);
  to.x.resize(p.size());
  to.y.resize(p.size());
  to.z.resize(p.size());
  bool ok = true;
  ok &= boundsWithin<true>(p.x.data(), p.size(), kMaxCoordinate, b.lo[0], b.hi[0], to.x.data());
  ok &= boundsWithin<true>(p.y.data(), p.size(), kMaxCoordinate, b.lo[1], b.hi[1], to.y.data());
  ok &= boundsWithin<true>(p.z.data(), p.size(), kMaxCoordinate, b.lo[2], b.hi[2], to.z.data());
  return ok;
}

CloudBounds checkPointCloud(const PointsSoA& p, const std::string& what) {
  checkPointCloudShape(p, what);
  CloudBounds b;
  bool ok = true;
  ok &= boundsWithin<false>(p.x.data(), p.size(), kMaxCoordinate, b.lo[0], b.hi[0]);
  ok &= boundsWithin<false>(p.y.data(), p.size(), kMaxCoordinate, b.lo[1], b.hi[1]);
  ok &= boundsWithin<false>(p.z.data(), p.size(), kMaxCoordinate, b.lo[2], b.hi[2]);
  if (ok) return b;
  // A bad cloud only: name its first bad point.
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i]))
      fail(what, "point " + std::to_string(i) + " of the point cloud is not finite (NaN or infinite)");
    const double m = std::fmax(std::fabs(p.x[i]), std::fmax(std::fabs(p.y[i]), std::fabs(p.z[i])));
    if (!(m <= kMaxCoordinate))
      fail(what, "point " + std::to_string(i) + " of the point cloud lies beyond " +
                     std::to_string(static_cast<long long>(kMaxCoordinate)) + " m");
  }
  return b;
}

namespace {
struct Cell {
  std::int64_t i, j, k;
  bool operator==(const Cell&) const = default;
};
struct CellHash {
  std::size_t operator()(const Cell& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.i) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c.j) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c.k) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
}  // namespace

PointsSoA voxelFilter(const PointsSoA& p, double voxel) {
  std::unordered_set<Cell, CellHash> seen;
  seen.reserve(p.size());
  PointsSoA out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Coordinates are within kMaxCoordinate and voxel > 0 is checked by the caller, but a tiny
    // voxel could still overflow int64: floor in double, clamp before converting.
    auto cell = [voxel](double v) {
      const double c = std::floor(v / voxel);
      return static_cast<std::int64_t>(std::fmax(-9e18, std::fmin(9e18, c)));
    };
    if (seen.insert({cell(p.x[i]), cell(p.y[i]), cell(p.z[i])}).second) out.push_back(p[i]);
  }
  return out;
}

PointsSoA readPointCloudFile(const std::filesystem::path& file, const std::string& what) {
  const mesh_reader::RawPoints raw = mesh_reader::readPointsIsolated(file, what);
  PointsSoA out;
  out.reserve(raw.xyz.size() / 3);
  for (std::size_t i = 0; i + 2 < raw.xyz.size(); i += 3)
    out.push_back(Vec3(raw.xyz[i], raw.xyz[i + 1], raw.xyz[i + 2]));
  return out;
}

}  // namespace manipcd
