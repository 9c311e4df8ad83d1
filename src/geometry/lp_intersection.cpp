#include "manipcd/geometry/lp_intersection.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "geometry/simplex.h"
#include "manipcd/core/error.h"

namespace manipcd {
namespace detail {
namespace {

// Small fixed-capacity types keep the per-iteration basis work off the heap.
using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

// Tolerances of the simplex. The constraint matrices here hold unit normals and ones, so entries of
// B^-1 E are O(1): an entry below kPivotTol is treated as zero in the ratio test, so the round-off
// left by near-parallel planes never becomes a pivot.
constexpr double kPivotTol = 1e-11;
// Basic values at or below this are degenerate (w entries are O(1): 1^T w = 1).
constexpr double kZeroTol = 1e-14;
// A reduced cost d_j = c_j - pi^T E_j must exceed kOptTolRel (1 + |c_j| + |pi|_inf |E_j|_1) to
// enter (c is in metres), i.e. about 1e4 times its round-off.
constexpr double kOptTolRel = 1e-12;
// Phase 1 declares infeasibility when the artificials sum to more than this times max(1, |f|).
constexpr double kFeasTolRel = 1e-10;

// The revised simplex on [E | I] w = f with the rows flipped so that f >= 0 (the identity's
// columns n .. n + r - 1 are the artificials, whose basis starts feasible). Phase 1 maximises
// minus the artificials' sum, phase 2 c^T w; the basis (at most 4x4) is LU-factored afresh at
// every iteration, so no round-off accumulates across pivots.
class Simplex {
 public:
  Simplex(const Eigen::Ref<const Eigen::MatrixXd>& E, const Eigen::Ref<const VecX>& f,
          const Eigen::Ref<const VecX>& c, const char* source)
      : E_(E),
        c_(c),
        source_(source),
        r_(static_cast<int>(E.rows())),
        n_(static_cast<int>(E.cols())),
        max_iterations_(100 + 50 * (n_ + r_)),
        is_basic_(static_cast<std::size_t>(n_ + r_), 0),
        fs_(r_),
        B_(r_, r_),
        lu_(r_),
        wB_(r_),
        pi_(r_),
        cB_(r_),
        col_(r_),
        u_(r_),
        row_(r_),
        unit_(r_) {
    for (int i = 0; i < r_; ++i) {
      sign_[i] = f(i) < 0.0 ? -1.0 : 1.0;
      fs_(i) = sign_[i] * f(i);
      basis_[i] = n_ + i;
      is_basic_[n_ + i] = 1;
    }
  }

  // Pivots until no column improves the objective; false when it is unbounded. Counts the
  // iterations of both phases in `iterations`.
  bool runPhase(int& iterations) {
    for (;;) {
      if (++iterations > max_iterations_) {
        fail(source_, "simplex exceeded " + std::to_string(max_iterations_) + " iterations");
      }
      refactor();
      int enter = -1;
      int leave = -1;
      if (!choosePivot(enter, leave)) return false;
      if (leave < 0) return true;
      is_basic_[basis_[leave]] = 0;
      basis_[leave] = enter;
      is_basic_[enter] = 1;
    }
  }

  // After phase 1: whether the artificials still sum to more than round-off, i.e. E w = f,
  // w >= 0 has no solution.
  bool infeasible() {
    refactor();
    double infeasibility = 0.0;
    for (int i = 0; i < r_; ++i) {
      if (basis_[i] >= n_) infeasibility += std::max(wB_(i), 0.0);
    }
    return infeasibility > kFeasTolRel * std::max(1.0, fs_.maxCoeff());
  }

  // Drives the remaining (zero-valued) artificials out by degenerate pivots; one that cannot
  // leave marks a redundant row and stays basic at zero, never touched by later ratio tests.
  void driveOutArtificials() {
    for (int i = 0; i < r_; ++i) {
      if (basis_[i] < n_) continue;
      unit_.setZero();
      unit_(i) = 1.0;
      row_ = lu_.transpose().solve(unit_);
      int pick = -1;
      double pick_value = kPivotTol;
      for (int j = 0; j < n_; ++j) {
        if (is_basic_[j]) continue;
        column(j, col_);
        double v = 0.0;
        for (int k = 0; k < r_; ++k) v += row_(k) * col_(k);
        v = std::abs(v);
        if (v > pick_value) {
          pick = j;
          pick_value = v;
        }
      }
      if (pick >= 0) {
        is_basic_[basis_[i]] = 0;
        basis_[i] = pick;
        is_basic_[pick] = 1;
        refactor();
      }
    }
  }

  void startPhase2() { phase1_ = false; }

  // The optimum of phase 2: w, the multipliers of the original (unflipped) rows, c^T w.
  void optimum(StandardLpResult& result) {
    refactor();
    result.status = StandardLpResult::Status::kOptimal;
    result.w = VecX::Zero(n_);
    for (int i = 0; i < r_; ++i) {
      if (basis_[i] < n_) result.w(basis_[i]) = std::max(wB_(i), 0.0);
    }
    for (int i = 0; i < r_; ++i) result.pi(i) = sign_[i] * pi_(i);
    result.objective = c_.dot(result.w);
  }

 private:
  void column(int j, SmallVec& col) const {
    col.resize(r_);
    if (j < n_) {
      for (int i = 0; i < r_; ++i) col(i) = sign_[i] * E_(i, j);
    } else {
      col.setZero();
      col(j - n_) = 1.0;
    }
  }

  double cost(int j) const { return phase1_ ? (j >= n_ ? -1.0 : 0.0) : (j < n_ ? c_(j) : 0.0); }

  // Solves go through the LU factors rather than an explicit inverse: they are backward stable, so
  // E w = f holds to round-off even when near-parallel planes make the basis ill-conditioned.
  void refactor() {
    for (int i = 0; i < r_; ++i) {
      column(basis_[i], col_);
      B_.col(i) = col_;
      cB_(i) = cost(basis_[i]);
    }
    lu_.compute(B_);
    wB_ = lu_.solve(fs_);
    pi_ = lu_.transpose().solve(cB_);
  }

  // Bland: the first improving column enters, and the ratio test's first minimum (by basis index
  // on ties) leaves. leave < 0: no column improves. Returns false when an improving column has no
  // pivot in phase 2 (unbounded).
  bool choosePivot(int& enter, int& leave) {
    const double pi_norm = pi_.cwiseAbs().maxCoeff();
    const int candidates = phase1_ ? n_ + r_ : n_;
    for (int j = 0; j < candidates && leave < 0; ++j) {
      if (is_basic_[j]) continue;
      column(j, col_);
      // Round-off in d_j grows with |pi| (large for ill-conditioned bases), so the test is
      // relative: a column antiparallel to a basic one must not look improving.
      const double tol = kOptTolRel * (1.0 + std::abs(cost(j)) + pi_norm * col_.cwiseAbs().sum());
      if (cost(j) - pi_.dot(col_) <= tol) continue;
      enter = j;
      u_ = lu_.solve(col_);
      double best = 0.0;
      for (int i = 0; i < r_; ++i) {
        if (u_(i) <= kPivotTol) continue;
        // Snapping near-zero values to 0 makes degenerate ties exact, which Bland's rule needs.
        const double ratio = wB_(i) <= kZeroTol ? 0.0 : wB_(i) / u_(i);
        if (leave < 0 || ratio < best || (ratio == best && basis_[i] < basis_[leave])) {
          leave = i;
          best = ratio;
        }
      }
      // Phase 1 is bounded, so a column without a pivot only looked improving through round-off:
      // skip it.
      if (leave < 0 && !phase1_) return false;
    }
    return true;
  }

  const Eigen::Ref<const Eigen::MatrixXd>& E_;
  const Eigen::Ref<const VecX>& c_;
  const char* source_;
  const int r_, n_, max_iterations_;
  bool phase1_ = true;
  std::array<double, 4> sign_{1.0, 1.0, 1.0, 1.0};
  std::array<int, 4> basis_{};
  std::vector<char> is_basic_;
  SmallVec fs_;
  SmallMat B_;
  Eigen::PartialPivLU<SmallMat> lu_;
  SmallVec wB_, pi_, cB_, col_, u_, row_, unit_;  // basic values, multipliers, scratch
};

}  // namespace

StandardLpResult solveStandardLp(const Eigen::Ref<const Eigen::MatrixXd>& E,
                                 const Eigen::Ref<const VecX>& f, const Eigen::Ref<const VecX>& c,
                                 const char* source) {
  const int r = static_cast<int>(E.rows());
  const int n = static_cast<int>(E.cols());
  if (r < 1 || r > 4 || f.size() != r || c.size() != n || n < 1) {
    fail(source,
         "internal: LP of unsupported shape " + std::to_string(r) + "x" + std::to_string(n));
  }
  Simplex simplex(E, f, c, source);
  StandardLpResult result;
  simplex.runPhase(result.iterations);  // phase 1 is bounded
  if (simplex.infeasible()) {
    result.status = StandardLpResult::Status::kInfeasible;
    return result;
  }
  simplex.driveOutArtificials();
  simplex.startPhase2();
  if (!simplex.runPhase(result.iterations)) {
    result.status = StandardLpResult::Status::kUnbounded;
    return result;
  }
  simplex.optimum(result);
  return result;
}

}  // namespace detail

namespace {

// Solves eq. 4 with the origin moved to o_F: h - M o is then small for geometry far from the
// origin, which keeps t* from being a difference of large numbers.
IntersectionResult solveStacked(const MatX3& M, const VecX& h, const Vec3& o, double tolerance,
                                const char* source) {
  const auto m = M.rows();
  if (m != h.size()) {
    fail(source,
         "M has " + std::to_string(m) + " rows but h has " + std::to_string(h.size()) + " entries");
  }
  if (m < 4) fail(source, "the system has " + std::to_string(m) + " planes; it is unbounded");
  if (!M.allFinite() || !h.allFinite()) fail(source, "the system has non-finite entries");

  Eigen::MatrixXd E(4, m);
  E.topRows<3>() = M.transpose();
  E.row(3).setOnes();
  const Eigen::Vector4d f(0.0, 0.0, 0.0, 1.0);
  const VecX c = -(h - M * o);
  const detail::StandardLpResult lp = detail::solveStandardLp(E, f, c, source);
  if (lp.status != detail::StandardLpResult::Status::kOptimal) {
    fail(source,
         "the stacked system is unbounded (its dual LP is infeasible): "
         "a polyhedron is "
         "unbounded");
  }

  IntersectionResult result;
  // The multipliers of M^T w = 0 are -y and that of 1^T w = 1 is t (dual of max -h^T w).
  const Vec3 y = o - lp.pi.head<3>();
  // t is re-evaluated at y so that depth is the exact slack of the returned point.
  const double t = (M * y - h).maxCoeff();
  result.depth = t;
  // Within the simplex's optimality tolerance of touch_tolerance the primal may say "apart" while
  // h^T w >= 0 proves nothing; such a pair is reported as touching (the conservative verdict for
  // collision checking), with the witness's violation as residual.
  if (t <= tolerance || !(h.dot(lp.w) < 0.0)) {
    result.intersecting = true;
    result.witness = y;
    result.residual = std::max(0.0, t);
  } else {
    result.farkas = lp.w;
    result.residual = std::max({(M.transpose() * lp.w).cwiseAbs().maxCoeff(),
                                std::max(0.0, -lp.w.minCoeff()), std::abs(lp.w.sum() - 1.0)});
  }
  return result;
}

Vec3 vertexCentroid(const Polyhedron& P) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& v : P.vertices) sum += v;
  return sum / static_cast<double>(P.vertices.size());
}

}  // namespace

IntersectionResult intersectPolyhedra(const Polyhedron& P, const Polyhedron& Q,
                                      double touch_tolerance) {
  constexpr const char* kSource = "intersectPolyhedra";
  if (P.A.rows() != P.b.size() || Q.A.rows() != Q.b.size()) {
    fail(kSource, "a polyhedron's A and b have different row counts");
  }
  MatX3 M(P.A.rows() + Q.A.rows(), 3);
  M << P.A, Q.A;
  VecX h(M.rows());
  h << P.b, Q.b;
  Vec3 o = Vec3::Zero();
  if (!P.vertices.empty() && !Q.vertices.empty()) {
    o = 0.5 * (vertexCentroid(P) + vertexCentroid(Q));
  } else if (!P.vertices.empty()) {
    o = vertexCentroid(P);
  } else if (!Q.vertices.empty()) {
    o = vertexCentroid(Q);
  }
  if (!o.allFinite()) o.setZero();
  return solveStacked(M, h, o, touch_tolerance, kSource);
}

IntersectionResult solveStackedSystem(const MatX3& M, const VecX& h, double touch_tolerance) {
  return solveStacked(M, h, Vec3::Zero(), touch_tolerance, "solveStackedSystem");
}

bool verifyWitness(const MatX3& M, const VecX& h, const Vec3& y, double tol) {
  if (M.rows() != h.size() || !y.allFinite()) return false;
  if (M.rows() == 0) return true;
  return (M * y - h).maxCoeff() <= tol;
}

bool verifyFarkas(const MatX3& M, const VecX& h, const VecX& w, double tol) {
  if (M.rows() != h.size() || w.size() != h.size() || w.size() == 0 || !w.allFinite()) {
    return false;
  }
  if (w.minCoeff() < -tol) return false;
  if ((M.transpose() * w).cwiseAbs().maxCoeff() > tol) return false;
  return h.dot(w) < 0.0;
}

}  // namespace manipcd
