#include "scene/point_cloud.h"

#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"
#include "scene/mesh_reader/client.h"

namespace manipcd {

static_assert(mesh_reader::kMaxPoints == kMaxScenePoints,
              "the helper's cap on a cloud file is the scene's cap on points");

void checkPointCloud(const PointsSoA& p, const std::string& what) {
  if (p.y.size() != p.size() || p.z.size() != p.size())
    fail(what, "point cloud arrays x, y, z differ in length");
  if (p.size() > kMaxScenePoints)
    fail(what, "point cloud has " + std::to_string(p.size()) + " points, above the limit of " +
                   std::to_string(kMaxScenePoints));
  // One branch-free pass first (it vectorises: a frame of 300,000 points in about 0.1 ms);
  // !(|v| <= limit) holds for NaN and infinities too. Only a bad cloud takes the loop below,
  // which names the first bad point.
  bool ok = true;
  for (const std::vector<double>* c : {&p.x, &p.y, &p.z}) {
    const double* v = c->data();
    int good = 1;
    for (std::size_t i = 0, n = c->size(); i < n; ++i) good &= std::fabs(v[i]) <= kMaxCoordinate;
    ok = ok && good;
  }
  if (ok) return;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = std::fmax(std::fabs(p.x[i]), std::fmax(std::fabs(p.y[i]), std::fabs(p.z[i])));
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i]))
      fail(what, "point " + std::to_string(i) + " of the point cloud is not finite (NaN or infinite)");
    if (!(m <= kMaxCoordinate))
      fail(what, "point " + std::to_string(i) + " of the point cloud lies beyond " +
                     std::to_string(static_cast<long long>(kMaxCoordinate)) + " m");
  }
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
