#include "manipcd/geometry/polyhedron.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "geometry/convex_hull.h"
#include "geometry/simplex.h"
#include "manipcd/core/error.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace manipcd {
namespace {

// One expression for a_i . p so that offsets fitted to points and later containment tests round
// identically.
inline double planeValue(const MatX3& A, Eigen::Index i, const Vec3& p) {
  return A(i, 0) * p.x() + A(i, 1) * p.y() + A(i, 2) * p.z();
}

// Hull volume below this fraction of diameter^3 counts as flat.
constexpr double kFlatVolumeRatio = 1e-12;
// Rows must be unit to this tolerance: depths and Chebyshev radii are then true distances.
constexpr double kUnitRowTol = 1e-9;

std::string firstLine(const char* text, std::size_t size) {
  std::string s(text, size);
  const auto start = s.find_first_not_of(" \n\r\t");
  if (start == std::string::npos) return "unknown qhull error";
  const auto end = s.find('\n', start);
  return s.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

}  // namespace

namespace detail {

ConvexHull computeConvexHull(std::span<const Vec3> points, const std::string& what) {
  if (points.size() < 4) {
    fail(what, "convex hull needs at least 4 points, got " + std::to_string(points.size()));
  }
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  std::vector<coordT> coords;
  coords.reserve(3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) fail(what, "point " + std::to_string(i) + " is not finite");
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
    coords.insert(coords.end(), {points[i].x(), points[i].y(), points[i].z()});
  }
  ConvexHull hull;
  hull.diameter = (hi - lo).norm();

  // Default options in 3-d merge coplanar facets (C-0), which is what turns a box into 6 faces.
  char command[] = "qhull";
  char* err_text = nullptr;
  std::size_t err_size = 0;
  FILE* err_file = open_memstream(&err_text, &err_size);
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err_file);
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False,
                                     command, nullptr, err_file);
  std::string problem;
  if (exit_code == 0) {
    qh_getarea(qh, qh->facet_list);
    hull.volume = qh->totvol;
    for (facetT* facet = qh->facet_list; facet && facet->next; facet = facet->next) {
      Vec3 n(facet->normal[0], facet->normal[1], facet->normal[2]);
      hull.normals.push_back(n.normalized());
    }
    for (vertexT* vertex = qh->vertex_list; vertex && vertex->next; vertex = vertex->next) {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && id < static_cast<int>(points.size())) hull.vertices.push_back(points[id]);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int cur_long = 0;
  int tot_long = 0;
  qh_memfreeshort(qh, &cur_long, &tot_long);
  if (err_file) std::fclose(err_file);
  if (exit_code != 0) problem = firstLine(err_text ? err_text : "", err_text ? err_size : 0);
  std::free(err_text);

  if (exit_code != 0) fail(what, "points are flat or degenerate (" + problem + ")");
  if (!(hull.volume > kFlatVolumeRatio * std::pow(hull.diameter, 3)) || hull.vertices.size() < 4) {
    fail(what, "points are flat: hull volume " + std::to_string(hull.volume) + " m^3");
  }
  return hull;
}

}  // namespace detail

double Polyhedron::maxSlack(const Vec3& p) const {
  double slack = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < A.rows(); ++i) slack = std::max(slack, planeValue(A, i, p) - b(i));
  return slack;
}

Polyhedron Polyhedron::transformed(const Iso3& X_WF) const {
  const Mat3 R_WF = X_WF.linear();
  const Vec3 p_WF = X_WF.translation();
  Polyhedron out;
  out.A = A * R_WF.transpose();
  out.b = b + out.A * p_WF;
  out.vertices.reserve(vertices.size());
  for (const Vec3& v_F : vertices) out.vertices.push_back(X_WF * v_F);
  return out;
}

Polyhedron Polyhedron::fromObb(const Obb& box) {
  const Mat3 R_FB = box.X_FB.linear();
  const Vec3 p_FB = box.X_FB.translation();
  Polyhedron out;
  out.A.resize(6, 3);
  out.b.resize(6);
  for (int k = 0; k < 3; ++k) {
    const Vec3 axis = R_FB.col(k);
    const double centre = axis.dot(p_FB);
    out.A.row(2 * k) = axis.transpose();
    out.b(2 * k) = centre + box.half_extents(k);
    out.A.row(2 * k + 1) = -axis.transpose();
    out.b(2 * k + 1) = -centre + box.half_extents(k);
  }
  const auto corners = box.corners();
  out.vertices.assign(corners.begin(), corners.end());
  return out;
}

Polyhedron Polyhedron::fromConvexHull(std::span<const Vec3> points, const std::string& what) {
  const detail::ConvexHull hull = detail::computeConvexHull(points, what);
  Polyhedron out;
  out.A.resize(static_cast<Eigen::Index>(hull.normals.size()), 3);
  out.b.resize(out.A.rows());
  for (Eigen::Index i = 0; i < out.A.rows(); ++i) {
    out.A.row(i) = hull.normals[i].transpose();
    // Offsets are refitted to the points: merged facets are only coplanar up to round-off, and this
    // way every input point passes contains(p, 0).
    double offset = -std::numeric_limits<double>::infinity();
    for (const Vec3& p : points) offset = std::max(offset, planeValue(out.A, i, p));
    out.b(i) = offset;
  }
  out.vertices = hull.vertices;
  return out;
}

void Polyhedron::validate(const std::string& what, double min_radius) const {
  using Status = detail::StandardLpResult::Status;
  const auto p = A.rows();
  if (p != b.size()) {
    fail(what,
         "A has " + std::to_string(p) + " rows but b has " + std::to_string(b.size()) + " entries");
  }
  if (p < 4) {
    fail(what, "unbounded: only " + std::to_string(p) + " planes (a bounded polyhedron needs 4)");
  }
  for (Eigen::Index i = 0; i < p; ++i) {
    if (!A.row(i).allFinite() || !std::isfinite(b(i))) {
      fail(what, "plane " + std::to_string(i) + " is not finite");
    }
    const double norm = A.row(i).norm();
    if (norm < 1e-12) fail(what, "plane " + std::to_string(i) + " has a zero normal");
    if (std::abs(norm - 1.0) > kUnitRowTol) {
      fail(what, "plane " + std::to_string(i) + " normal is not unit (norm " +
                     std::to_string(norm) + ")");
    }
  }

  // Chebyshev centre: min t s.t. A y - t <= b, solved through its dual like method 1.
  Eigen::MatrixXd E(4, p);
  E.topRows<3>() = A.transpose();
  E.row(3).setOnes();
  const Eigen::Vector4d f(0.0, 0.0, 0.0, 1.0);
  const VecX c = -b;
  const auto cheb = detail::solveStandardLp(E, f, c, what.c_str());
  if (cheb.status != Status::kOptimal) {
    fail(what,
         "unbounded: the planes do not enclose a bounded region (it "
         "holds balls of any "
         "radius)");
  }
  const Vec3 y = -cheb.pi.head<3>();
  const double t = (A * y - b).maxCoeff();
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  if (t > 1e-12 * scale) {
    fail(what,
         "empty: the half-spaces have no common point (violated by " + std::to_string(t) + " m)");
  }
  if (-t < min_radius) {
    fail(what, "degenerate: encloses almost no volume (Chebyshev radius " + std::to_string(-t) +
                   " m < " + std::to_string(min_radius) + " m)");
  }

  // Bounded iff the support function is finite along +-x, +-y, +-z (any recession direction has a
  // nonzero coordinate). max s y_k over A y <= b has the dual min b^T w, A^T w = s e_k, w >= 0,
  // which is infeasible exactly when the (nonempty) polyhedron is unbounded along s e_k.
  const Eigen::MatrixXd At = A.transpose();
  for (int k = 0; k < 3; ++k) {
    for (const double s : {1.0, -1.0}) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      dir(k) = s;
      const auto support = detail::solveStandardLp(At, dir, c, what.c_str());
      if (support.status == Status::kInfeasible) {
        fail(what, std::string("unbounded: no plane bounds the direction ") + (s > 0 ? "+" : "-") +
                       "xyz"[k]);
      }
    }
  }
}

}  // namespace manipcd
