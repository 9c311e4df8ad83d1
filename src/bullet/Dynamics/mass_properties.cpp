#include "bullet/Dynamics/mass_properties.h"

#include <Eigen/Eigenvalues>

namespace manipcd::detail {

MassProperties solidMassProperties(const PolygonMesh& surface_W) {
  MassProperties mp;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // ∫ x xᵀ dV
  for (const std::vector<int>& f : surface_W.faces)
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3& a = surface_W.vertices[f[0]];
      const Vec3& b = surface_W.vertices[f[k]];
      const Vec3& c = surface_W.vertices[f[k + 1]];
      const double v = a.dot(b.cross(c)) / 6.0;
      mp.volume += v;
      first += v * (a + b + c) / 4.0;
      const Vec3 s = a + b + c;
      second += v / 20.0 *
                (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  if (!(mp.volume > 0.0)) return mp;
  mp.c_W = first / mp.volume;
  const Mat3 C = second - mp.volume * mp.c_W * mp.c_W.transpose();
  mp.inertia_W = C.trace() * Mat3::Identity() - C;
  return mp;
}

PrincipalFrame principalFrame(const MassProperties& mp, double mass) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(mp.inertia_W);
  Mat3 R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  PrincipalFrame frame;
  frame.X_WO.linear() = R;
  frame.X_WO.translation() = mp.c_W;
  frame.inertia_O = eig.eigenvalues() * (mass / mp.volume);
  return frame;
}

}  // namespace manipcd::detail
