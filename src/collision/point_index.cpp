#include "collision/point_index.h"

#include <immintrin.h>

#include <algorithm>
#include <limits>
#include <string>

#include "manipcd/geometry/obb.h"
#include "scene/point_cloud.h"

namespace manipcd {

// Sorted::orig and the trees' leaves index samples by int32.
static_assert(kMaxScenePoints < (std::size_t{1} << 31), "sample indices must fit int32");

bool boxesMayOverlap(const raw::BoxW<double>& a, const raw::BoxW<double>& b, double grow) {
  double R[3][3], AR[3][3], t[3];
  raw::toBoxFrame(a, b.c[0], b.c[1], b.c[2], t);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[i][j] =
          a.axis[i][0] * b.axis[j][0] + a.axis[i][1] * b.axis[j][1] + a.axis[i][2] * b.axis[j][2];
      AR[i][j] = std::fabs(R[i][j]) + 1e-12;
    }
  const double ea[3] = {a.h[0] + grow, a.h[1] + grow, a.h[2] + grow};
  const double eb[3] = {b.h[0] + grow, b.h[1] + grow, b.h[2] + grow};
  for (int i = 0; i < 3; ++i)
    if (std::fabs(t[i]) > ea[i] + eb[0] * AR[i][0] + eb[1] * AR[i][1] + eb[2] * AR[i][2])
      return false;
  for (int j = 0; j < 3; ++j) {
    const double d = t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j];
    if (std::fabs(d) > ea[0] * AR[0][j] + ea[1] * AR[1][j] + ea[2] * AR[2][j] + eb[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ea[i1] * AR[i2][j] + ea[i2] * AR[i1][j];
      const double rb = eb[j1] * AR[i][j2] + eb[j2] * AR[i][j1];
      // The axis is not unit; growing both boxes by `grow` is still a valid (looser) bound.
      if (std::fabs(t[i2] * R[i1][j] - t[i1] * R[i2][j]) > ra + rb) return false;
    }
  }
  return true;
}

void PointIndex::setAabb(std::size_t o, const ObstacleBound& b) {
  // World AABB of the bound (so of everything in it), grown by the slack.
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    double r = 0.0;
    for (int j = 0; j < 3; ++j) r += std::fabs(b.obb_W.axis[j][k]) * b.obb_W.h[j];
    lo[k] = b.obb_W.c[k] - r - b.slack;
    hi[k] = b.obb_W.c[k] + r + b.slack;
  }
  min_x_[o] = lo[0];
  min_y_[o] = lo[1];
  min_z_[o] = lo[2];
  max_x_[o] = hi[0];
  max_y_[o] = hi[1];
  max_z_[o] = hi[2];
}

void PointIndex::buildCloud(std::size_t o, const PointsSoA& pts, double radius, double slack,
                            const CloudBounds& bounds) {
  const std::size_t n = pts.size();
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  if (n > 0)
    for (int k = 0; k < 3; ++k) {
      lo[k] = bounds.lo[k];
      hi[k] = bounds.hi[k];
    }
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) extent = std::max({extent, std::fabs(lo[k]), std::fabs(hi[k])});
  ObstacleBound& b = obstacles_[o];
  b = ObstacleBound{};
  b.slack = std::max(slack, 1e-9 + 1e-12 * (extent + radius));
  for (int k = 0; k < 3; ++k) {
    b.obb_W.c[k] = 0.5 * (lo[k] + hi[k]);
    // The half extent rounded up past the farthest point, then the balls' radius.
    b.obb_W.h[k] = 0.5 * (hi[k] - lo[k]) * (1.0 + 1e-15) + radius;
    b.obb_W.axis[k][k] = 1.0;
  }
  if (n == 0) {
    // Meets nothing: stage 1 never lets a box through.
    min_x_[o] = min_y_[o] = min_z_[o] = std::numeric_limits<double>::infinity();
    max_x_[o] = max_y_[o] = max_z_[o] = -std::numeric_limits<double>::infinity();
  } else {
    setAabb(o, b);
  }
  Sorted& s = sorted_[o];
  trees_[o].buildPointGrid(pts.x.data(), pts.y.data(), pts.z.data(), n, lo, hi, kLeafSize, b.slack,
                           s.x, s.y, s.z, s.orig, grid_scratch_);
}

void PointIndex::updateCloud(int obstacle, const PointsSoA& points, double radius,
                             const CloudBounds& bounds) {
  buildCloud(static_cast<std::size_t>(obstacle), points, radius, slack_, bounds);
}

namespace {

// What a solid obstacle's bound must hold: every sample and every surface vertex, hence the
// polyhedron (their hull).
std::vector<Vec3> boundedPoints(const Obstacle& o) {
  const PointsSoA& pts = o.samples.points;
  std::vector<Vec3> cloud;
  cloud.reserve(pts.size() + o.surface_W.vertices.size() + o.polyhedron_W.vertices.size());
  for (std::size_t i = 0; i < pts.size(); ++i) cloud.push_back(pts[i]);
  cloud.insert(cloud.end(), o.surface_W.vertices.begin(), o.surface_W.vertices.end());
  cloud.insert(cloud.end(), o.polyhedron_W.vertices.begin(), o.polyhedron_W.vertices.end());
  return cloud;
}

// The tightest OBB of the points (fitEnclosingObb), or their AABB where it cannot be fitted
// (fewer than 4 points, flat or degenerate).
raw::BoxW<double> boundingBox(const std::vector<Vec3>& cloud, const std::string& name) {
  Obb obb;
  if (cloud.size() >= 4) {
    try {
      obb = fitEnclosingObb(cloud, "obstacle '" + name + "'").obb;
    } catch (const std::exception&) {
      obb = Obb{};  // flat or degenerate: fall back to the AABB below
    }
  }
  if (obb.volume() <= 0.0) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& p : cloud) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (cloud.empty()) lo = hi = Vec3::Zero();
    obb.X_FB = Iso3::Identity();
    obb.X_FB.translation() = 0.5 * (lo + hi);
    obb.half_extents = 0.5 * (hi - lo);
  }
  raw::BoxW<double> box{};
  const Vec3 c = obb.X_FB.translation();
  const Mat3 R = obb.X_FB.linear();
  for (int k = 0; k < 3; ++k) {
    box.c[k] = c[k];
    box.h[k] = obb.half_extents[k];
    for (int j = 0; j < 3; ++j) box.axis[k][j] = R(j, k);
  }
  return box;
}

}  // namespace

PointIndex::PointIndex(const Scene& scene) {
  const std::size_t no = scene.obstacles.size();
  // Scene size for the round-off slack.
  double extent = 0.0;
  for (const Obstacle& o : scene.obstacles)
    for (int k = 0; k < 3; ++k)
      extent = std::max({extent, std::fabs(o.aabb_min_W[k]), std::fabs(o.aabb_max_W[k])});

  std::vector<ObstacleBound> bounds(no);
  for (std::size_t oi = 0; oi < no; ++oi) {
    const Obstacle& o = scene.obstacles[oi];
    if (o.cloud_radius) continue;  // buildCloud below
    const std::vector<Vec3> cloud = boundedPoints(o);
    for (const Vec3& p : cloud)
      extent = std::max({extent, std::fabs(p.x()), std::fabs(p.y()), std::fabs(p.z())});
    bounds[oi].obb_W = boundingBox(cloud, o.name);
  }
  slack_ = 1e-9 + 1e-12 * extent;
  for (ObstacleBound& b : bounds) b.slack = slack_;
  obstacles_ = std::move(bounds);
  // Padded to a multiple of 4 with boxes that meet nothing.
  const std::size_t padded = (no + 3) / 4 * 4;
  const double inf = std::numeric_limits<double>::infinity();
  for (auto* v : {&min_x_, &min_y_, &min_z_}) v->assign(padded, inf);
  for (auto* v : {&max_x_, &max_y_, &max_z_}) v->assign(padded, -inf);
  trees_.resize(no);
  sorted_.resize(no);

  for (std::size_t oi = 0; oi < no; ++oi) {
    const Obstacle& o = scene.obstacles[oi];
    const PointsSoA& pts = o.samples.points;
    if (o.cloud_radius) {
      buildCloud(oi, pts, *o.cloud_radius, slack_, checkPointCloud(pts, "obstacle '" + o.name + "'"));
    } else {
      setAabb(oi, obstacles_[oi]);
      buildSampleTree(oi, pts);
    }
  }
}

void PointIndex::buildSampleTree(std::size_t o, const PointsSoA& pts) {
  std::vector<double> corners(3 * pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    corners[3 * i] = pts.x[i];
    corners[3 * i + 1] = pts.y[i];
    corners[3 * i + 2] = pts.z[i];
  }
  trees_[o] = narrow::BoxTree(obstacles_[o].obb_W, corners, 1, kLeafSize, slack_);
  Sorted& s = sorted_[o];
  for (int i : trees_[o].order()) {
    s.x.push_back(pts.x[i]);
    s.y.push_back(pts.y[i]);
    s.z.push_back(pts.z[i]);
    s.orig.push_back(i);
  }
}

void PointIndex::originalPoints(int obstacle, PointsSoA& out) const {
  const Sorted& s = sorted_[static_cast<std::size_t>(obstacle)];
  const std::size_t n = s.x.size();
  out.x.resize(n);
  out.y.resize(n);
  out.z.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = static_cast<std::size_t>(s.orig[j]);
    out.x[i] = s.x[j];
    out.y[i] = s.y[j];
    out.z[i] = s.z[j];
  }
}

narrow::Samples PointIndex::samples(const Scene& scene, int obstacle) const {
  const std::size_t o = static_cast<std::size_t>(obstacle);
  const SurfaceSamples& ss = scene.obstacles[o].samples;
  narrow::Samples s;
  s.points = &ss.points;
  s.covering_radius = ss.covering_radius;
  s.covering_radius_is_bound = ss.covering_radius_is_bound;
  s.tree = &trees_[o];
  s.x = sorted_[o].x.data();
  s.y = sorted_[o].y.data();
  s.z = sorted_[o].z.data();
  s.orig = sorted_[o].orig.data();
  return s;
}

namespace {

// Stage 1: bit i of mask[i / 64] is set when obstacle i's AABB meets [lo, hi]. The SoA arrays
// are padded to a multiple of 4 with empty boxes (min +inf, max -inf), which never meet.
void aabbStageScalar(const double* const* soa, const double* lo, const double* hi,
                     std::size_t n_padded, std::uint64_t* mask) {
  for (std::size_t start = 0; start < n_padded; start += 64) {
    std::uint64_t bits = 0;
    for (std::size_t i = start; i < std::min(n_padded, start + 64); ++i) {
      const bool meet = (soa[0][i] <= hi[0]) & (soa[3][i] >= lo[0]) & (soa[1][i] <= hi[1]) &
                        (soa[4][i] >= lo[1]) & (soa[2][i] <= hi[2]) & (soa[5][i] >= lo[2]);
      bits |= static_cast<std::uint64_t>(meet) << (i - start);
    }
    mask[start / 64] = bits;
  }
}

__attribute__((target("avx2"))) void aabbStageAvx2(const double* const* soa, const double* lo,
                                                   const double* hi, std::size_t n_padded,
                                                   std::uint64_t* mask) {
  const __m256d lx = _mm256_set1_pd(lo[0]), ly = _mm256_set1_pd(lo[1]), lz = _mm256_set1_pd(lo[2]);
  const __m256d hx = _mm256_set1_pd(hi[0]), hy = _mm256_set1_pd(hi[1]), hz = _mm256_set1_pd(hi[2]);
  for (std::size_t start = 0; start < n_padded; start += 64) {
    std::uint64_t bits = 0;
    for (std::size_t i = start; i < std::min(n_padded, start + 64); i += 4) {
      __m256d m = _mm256_cmp_pd(_mm256_loadu_pd(soa[0] + i), hx, _CMP_LE_OQ);
      m = _mm256_and_pd(m, _mm256_cmp_pd(_mm256_loadu_pd(soa[3] + i), lx, _CMP_GE_OQ));
      m = _mm256_and_pd(m, _mm256_cmp_pd(_mm256_loadu_pd(soa[1] + i), hy, _CMP_LE_OQ));
      m = _mm256_and_pd(m, _mm256_cmp_pd(_mm256_loadu_pd(soa[4] + i), ly, _CMP_GE_OQ));
      m = _mm256_and_pd(m, _mm256_cmp_pd(_mm256_loadu_pd(soa[2] + i), hz, _CMP_LE_OQ));
      m = _mm256_and_pd(m, _mm256_cmp_pd(_mm256_loadu_pd(soa[5] + i), lz, _CMP_GE_OQ));
      bits |= static_cast<std::uint64_t>(_mm256_movemask_pd(m)) << (i - start);
    }
    mask[start / 64] = bits;
  }
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2");

}  // namespace

void PointIndex::candidates(const raw::BoxW<double>& box_W, double grow,
                            std::uint64_t* mask) const {
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    double r = 0.0;
    for (int j = 0; j < 3; ++j) r += std::fabs(box_W.axis[j][k]) * (box_W.h[j] + grow);
    lo[k] = box_W.c[k] - r;
    hi[k] = box_W.c[k] + r;
  }
  const double* soa[6] = {min_x_.data(), min_y_.data(), min_z_.data(),
                          max_x_.data(), max_y_.data(), max_z_.data()};
  if (kHaveAvx2)
    aabbStageAvx2(soa, lo, hi, min_x_.size(), mask);
  else
    aabbStageScalar(soa, lo, hi, min_x_.size(), mask);
  for (std::size_t w = 0, words = numMaskWords(); w < words; ++w)
    for (std::uint64_t bits = mask[w]; bits != 0; bits &= bits - 1) {
      const int bit = __builtin_ctzll(bits);
      const ObstacleBound& ob = obstacles_[64 * w + static_cast<std::size_t>(bit)];
      if (!boxesMayOverlap(box_W, ob.obb_W, grow + ob.slack)) mask[w] &= ~(std::uint64_t{1} << bit);
    }
}

void PointIndex::candidatesAll(const raw::BoxW<double>* boxes_W, std::size_t n, double margin,
                               double grow, std::uint64_t* masks) const {
  const std::size_t words = numMaskWords();
  const double* soa[6] = {min_x_.data(), min_y_.data(), min_z_.data(),
                          max_x_.data(), max_y_.data(), max_z_.data()};
  for (std::size_t i = 0; i < n; ++i) {
    const raw::BoxW<double>& b = boxes_W[i];
    // h + margin first, then + grow: the same sums as candidates() on the grown box.
    const double h[3] = {(b.h[0] + margin) + grow, (b.h[1] + margin) + grow,
                         (b.h[2] + margin) + grow};
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      const double r = std::fabs(b.axis[0][k]) * h[0] + std::fabs(b.axis[1][k]) * h[1] +
                       std::fabs(b.axis[2][k]) * h[2];
      lo[k] = b.c[k] - r;
      hi[k] = b.c[k] + r;
    }
    std::uint64_t* mask = masks + i * words;
    if (kHaveAvx2) aabbStageAvx2(soa, lo, hi, min_x_.size(), mask);
    else aabbStageScalar(soa, lo, hi, min_x_.size(), mask);
    bool any = false;
    for (std::size_t w = 0; w < words; ++w) any |= mask[w] != 0;
    if (!any) continue;
    raw::BoxW<double> grown = b;
    for (double& e : grown.h) e += margin;
    for (std::size_t w = 0; w < words; ++w)
      for (std::uint64_t bits = mask[w]; bits != 0; bits &= bits - 1) {
        const int bit = __builtin_ctzll(bits);
        const ObstacleBound& ob = obstacles_[64 * w + static_cast<std::size_t>(bit)];
        if (!boxesMayOverlap(grown, ob.obb_W, grow + ob.slack))
          mask[w] &= ~(std::uint64_t{1} << bit);
      }
  }
}

}  // namespace manipcd
