// Scalar and vector types shared by every stage (one place, as coal's data_types).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace manipcd {

/// All geometry on the CPU is computed in double precision; the GPU path converts at its boundary.
using Scalar = double;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using VecX = Eigen::VectorXd;
/// Rigid transform. Monogram notation: X_AB is the pose of frame B expressed in frame A.
using Iso3 = Eigen::Isometry3d;
/// Half-space normals, one row per plane.
using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Points stored as structure of arrays so that inner loops over points vectorise.
struct PointsSoA {
  std::vector<double> x, y, z;

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void reserve(std::size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
  }
  void push_back(const Vec3& p) {
    x.push_back(p.x());
    y.push_back(p.y());
    z.push_back(p.z());
  }
  Vec3 operator[](std::size_t i) const { return {x[i], y[i], z[i]}; }
};

}  // namespace manipcd
