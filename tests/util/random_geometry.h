// Seeded random generators shared by all tests. Every test draws from a fresh seed it prints, so a
// failure can be replayed with MANIPCD_TEST_SEED=<seed>.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/obb.h"
#include "manipcd/geometry/polyhedron.h"

namespace manipcd::test {

/// The seed for this test: MANIPCD_TEST_SEED if set, else from std::random_device. Logged via
/// gtest's RecordProperty and printed, so failures can be reproduced.
std::uint64_t testSeed();

class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int uniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  Vec3 vec3(double lo, double hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
  Eigen::Quaterniond rotation();
  Iso3 pose(double translation_range);
  Obb obb(double translation_range, double min_half, double max_half);
  /// Convex hull of `n` random points on a perturbed sphere of radius ~r around `centre`.
  std::vector<Vec3> convexCloud(const Vec3& centre, double r, int n);
  /// A uniformly random unit vector.
  Vec3 unitVector();
  /// A uniform point in `box` grown by `grow` metres on every face (frame F of the box).
  Vec3 pointInObb(const Obb& box, double grow = 0.0);
  /// The 8 corners of `box`, `n_face` points on its faces and `n_inside` strictly inside.
  std::vector<Vec3> boxCloud(const Obb& box, int n_face, int n_inside);
  /// `n` points from an anisotropic Gaussian (std. devs. `sigma` along random axes) around
  /// `centre`: thin, elongated clouds that stress fitting.
  std::vector<Vec3> gaussianCloud(const Vec3& centre, const Vec3& sigma, int n);
  /// Hull of convexCloud(centre, r, n): a random convex polytope with about 2n - 4 faces.
  Polyhedron convexPolytope(const Vec3& centre, double r, int n);
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

}  // namespace manipcd::test
