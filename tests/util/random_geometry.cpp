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

Vec3 Random::unitVector() {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 d(g(rng_), g(rng_), g(rng_));
  while (d.norm() < 1e-9) d = Vec3(g(rng_), g(rng_), g(rng_));
  return d.normalized();
}

Vec3 Random::pointInObb(const Obb& box, double grow) {
  const Vec3 ext = box.half_extents + Vec3::Constant(grow);
  const Vec3 p_B(uniform(-ext.x(), ext.x()), uniform(-ext.y(), ext.y()),
                 uniform(-ext.z(), ext.z()));
  return box.X_FB * p_B;
}

std::vector<Vec3> Random::boxCloud(const Obb& box, int n_face, int n_inside) {
  const auto corners = box.corners();
  std::vector<Vec3> pts(corners.begin(), corners.end());
  const Vec3& h = box.half_extents;
  for (int i = 0; i < n_face; ++i) {
    Vec3 p_B(uniform(-h.x(), h.x()), uniform(-h.y(), h.y()), uniform(-h.z(), h.z()));
    const int axis = uniformInt(0, 2);
    p_B(axis) = uniformInt(0, 1) ? h(axis) : -h(axis);
    pts.push_back(box.X_FB * p_B);
  }
  for (int i = 0; i < n_inside; ++i) pts.push_back(pointInObb(box, -0.01 * h.minCoeff()));
  return pts;
}

std::vector<Vec3> Random::gaussianCloud(const Vec3& centre, const Vec3& sigma, int n) {
  const Mat3 R = rotation().toRotationMatrix();
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const Vec3 p_local(sigma.x() * g(rng_), sigma.y() * g(rng_), sigma.z() * g(rng_));
    pts.push_back(centre + R * p_local);
  }
  return pts;
}

Polyhedron Random::convexPolytope(const Vec3& centre, double r, int n) {
  const auto cloud = convexCloud(centre, r, n);
  return Polyhedron::fromConvexHull(cloud, "random polytope");
}

}  // namespace manipcd::test
