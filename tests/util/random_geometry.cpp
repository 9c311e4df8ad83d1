#include "util/random_geometry.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <string>

namespace manipcd::test {

std::uint64_t testSeed() {
  std::uint64_t seed = 0;
  if (const char* env = std::getenv("MANIPCD_TEST_SEED")) {
    seed = std::strtoull(env, nullptr, 10);
  } else {
    std::random_device rd;
    seed = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  }
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  std::cout << "[ seed     ] MANIPCD_TEST_SEED=" << seed << "\n";
  return seed;
}

Eigen::Quaterniond Random::rotation() {
  // Uniform on SO(3): normalised 4D Gaussian.
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng_), n(rng_), n(rng_), n(rng_));
  q.normalize();
  return q;
}

Iso3 Random::pose(double translation_range) {
  Iso3 X = Iso3::Identity();
  X.linear() = rotation().toRotationMatrix();
  X.translation() = vec3(-translation_range, translation_range);
  return X;
}

Obb Random::obb(double translation_range, double min_half, double max_half) {
  Obb box;
  box.X_FB = pose(translation_range);
  box.half_extents = vec3(min_half, max_half);
  return box;
}

std::vector<Vec3> Random::convexCloud(const Vec3& centre, double r, int n) {
  std::vector<Vec3> pts;
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    Vec3 d(g(rng_), g(rng_), g(rng_));
    pts.push_back(centre + r * uniform(0.7, 1.0) * d.normalized());
  }
  return pts;
}

}  // namespace manipcd::test
