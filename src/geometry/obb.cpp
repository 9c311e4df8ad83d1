#include "manipcd/geometry/obb.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "geometry/convex_hull.h"
#include "manipcd/core/error.h"

namespace manipcd {
namespace {

constexpr double kGrowRelative = 1e-12;
constexpr double kGrowAbsolute = 1e-12;  // m
// Added to |R| in the SAT so that the cross-product axes of near-parallel edges (which are nearly
// zero and carry only round-off) never report a spurious separation.
constexpr double kParallelEps = 1e-12;

// |p in box coordinates| - half extents, per axis; contains() and the fit's final check share it so
// they round identically.
Vec3 faceExcess(const Obb& box, const Vec3& p_F) {
  const Vec3 p_B = box.X_FB.linear().transpose() * (p_F - box.X_FB.translation());
  return p_B.cwiseAbs() - box.half_extents;
}

struct Frame {
  Mat3 R_FB = Mat3::Identity();
  double volume = std::numeric_limits<double>::infinity();
};

double boxVolume(const Mat3& R_FB, std::span<const Vec3> points) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Vec3& p : points) {
    const Vec3 q = R_FB.transpose() * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return (hi - lo).prod();
}

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; collinear points are dropped. `pts` is sorted in place.
void convexHull2d(std::vector<Eigen::Vector2d>& pts, std::vector<Eigen::Vector2d>& hull) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  hull.assign(2 * pts.size(), Eigen::Vector2d::Zero());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
}

// Best box with one axis along n: the least-area rectangle around the projected hull has a side on
// an edge of the projected hull, and those edges are projections of 3-d hull edges, so this covers
// every (n, e x n, n x (e x n)) frame built from a hull edge e.
void tryNormal(const Vec3& n, std::span<const Vec3> vertices, Frame& best,
               std::vector<Eigen::Vector2d>& projected, std::vector<Eigen::Vector2d>& hull2d) {
  const Vec3 u = n.unitOrthogonal();
  const Vec3 v = n.cross(u);
  double lo_n = std::numeric_limits<double>::infinity();
  double hi_n = -lo_n;
  projected.clear();
  for (const Vec3& p : vertices) {
    const double h = n.dot(p);
    lo_n = std::min(lo_n, h);
    hi_n = std::max(hi_n, h);
    projected.emplace_back(u.dot(p), v.dot(p));
  }
  convexHull2d(projected, hull2d);
  const std::size_t m = hull2d.size();
  for (std::size_t i = 0; i < m; ++i) {
    Eigen::Vector2d d = hull2d[(i + 1) % m] - hull2d[i];
    const double len = d.norm();
    if (!(len > 0.0)) continue;
    d /= len;
    const Eigen::Vector2d e(-d.y(), d.x());
    double lo_d = std::numeric_limits<double>::infinity();
    double hi_d = -lo_d;
    double lo_e = lo_d;
    double hi_e = -lo_d;
    for (const auto& q : hull2d) {
      lo_d = std::min(lo_d, d.dot(q));
      hi_d = std::max(hi_d, d.dot(q));
      lo_e = std::min(lo_e, e.dot(q));
      hi_e = std::max(hi_e, e.dot(q));
    }
    const double volume = (hi_n - lo_n) * (hi_d - lo_d) * (hi_e - lo_e);
    if (volume < best.volume) {
      const Vec3 axis1 = (d.x() * u + d.y() * v).normalized();
      best.volume = volume;
      best.R_FB.col(0) = n;
      best.R_FB.col(1) = axis1;
      best.R_FB.col(2) = n.cross(axis1).normalized();
    }
  }
}

}  // namespace

std::array<Vec3, 8> Obb::corners() const {
  std::array<Vec3, 8> out;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p_B((i & 1) ? half_extents.x() : -half_extents.x(),
                   (i & 2) ? half_extents.y() : -half_extents.y(),
                   (i & 4) ? half_extents.z() : -half_extents.z());
    out[i] = X_FB * p_B;
  }
  return out;
}

bool Obb::contains(const Vec3& p_F, double tolerance) const {
  return faceExcess(*this, p_F).maxCoeff() <= tolerance;
}

Obb Obb::transformed(const Iso3& X_GF) const {
  Obb out;
  out.X_FB = X_GF * X_FB;
  out.half_extents = half_extents;
  return out;
}

ObbFit fitEnclosingObb(std::span<const Vec3> points, const std::string& what) {
  const detail::ConvexHull hull = detail::computeConvexHull(points, what);
  const std::span<const Vec3> vertices(hull.vertices);

  std::vector<Vec3> normals = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  Frame best;
  auto tryFrame = [&](const Mat3& R_FB) {
    const double volume = boxVolume(R_FB, vertices);
    if (volume < best.volume) {
      best.volume = volume;
      best.R_FB = R_FB;
    }
  };
  tryFrame(Mat3::Identity());

  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : vertices) mean += p;
  mean /= static_cast<double>(vertices.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : vertices) cov += (p - mean) * (p - mean).transpose();
  Mat3 R_pca = Eigen::SelfAdjointEigenSolver<Mat3>(cov).eigenvectors();
  R_pca.col(2) = R_pca.col(0).cross(R_pca.col(1)).normalized();
  tryFrame(R_pca);
  for (int k = 0; k < 3; ++k) normals.push_back(R_pca.col(k));

  // n and -n, or facets merged only up to round-off, give the same candidates: skip repeats.
  for (const Vec3& n : hull.normals) {
    const bool seen = std::any_of(normals.begin(), normals.end(),
                                  [&](const Vec3& m) { return std::abs(m.dot(n)) > 1.0 - 1e-12; });
    if (!seen) normals.push_back(n);
  }
  std::vector<Eigen::Vector2d> projected;
  std::vector<Eigen::Vector2d> hull2d;
  for (const Vec3& n : normals) tryNormal(n, vertices, best, projected, hull2d);

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Vec3& p : vertices) {
    const Vec3 q = best.R_FB.transpose() * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  ObbFit fit;
  fit.obb.X_FB.linear() = best.R_FB;
  fit.obb.X_FB.translation() = best.R_FB * (0.5 * (lo + hi));
  fit.obb.half_extents = (0.5 * (hi - lo)) * (1.0 + kGrowRelative) + Vec3::Constant(kGrowAbsolute);

  // Far from the origin, rounding in contains() can exceed the fixed growth; close any gap with the
  // exact test the caller will use.
  for (int pass = 0; pass < 16; ++pass) {
    Vec3 excess = Vec3::Constant(-std::numeric_limits<double>::infinity());
    for (const Vec3& p : points) excess = excess.cwiseMax(faceExcess(fit.obb, p));
    if (excess.maxCoeff() <= 0.0) break;
    fit.obb.half_extents +=
        2.0 * excess.cwiseMax(0.0) +
        Vec3::Constant(std::numeric_limits<double>::epsilon() * fit.obb.half_extents.maxCoeff());
  }
  fit.volume_ratio = fit.obb.volume() / hull.volume;
  return fit;
}

bool obbsOverlapSat(const Obb& a, const Obb& b, double tolerance) {
  const Mat3 R_Fa = a.X_FB.linear();
  // b's axes and centre in a's box frame.
  const Mat3 R = R_Fa.transpose() * b.X_FB.linear();
  const Vec3 t = R_Fa.transpose() * (b.X_FB.translation() - a.X_FB.translation());
  const Mat3 abs_R = (R.cwiseAbs().array() + kParallelEps).matrix();
  const Vec3& ea = a.half_extents;
  const Vec3& eb = b.half_extents;

  for (int i = 0; i < 3; ++i) {
    if (std::abs(t(i)) > ea(i) + eb.dot(abs_R.row(i)) + tolerance) return false;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(R.col(j))) > ea.dot(abs_R.col(j)) + eb(j) + tolerance) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3;
    const int i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3;
      const int j2 = (j + 2) % 3;
      const double ra = ea(i1) * abs_R(i2, j) + ea(i2) * abs_R(i1, j);
      const double rb = eb(j1) * abs_R(i, j2) + eb(j2) * abs_R(i, j1);
      const double dist = std::abs(t(i2) * R(i1, j) - t(i1) * R(i2, j));
      // The axis a_i x b_j is not unit; scale the tolerance by its length.
      const double axis_length = std::sqrt(std::max(0.0, 1.0 - R(i, j) * R(i, j)));
      if (dist > ra + rb + tolerance * axis_length) return false;
    }
  }
  return true;
}

}  // namespace manipcd
