// Exact conversions between Eigen (double) and Bullet (float64 build) types.
#pragma once

#include <LinearMath/btTransform.h>

#include "manipcd/core/types.h"

static_assert(sizeof(btScalar) == sizeof(double),
              "manipcd's Bullet extension needs the float64 Bullet (BT_USE_DOUBLE_PRECISION)");

namespace manipcd::detail {

inline btVector3 toBt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform toBt(const Iso3& X) {
  const Mat3 R = X.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                    R(2, 2));
  return btTransform(basis, toBt(Vec3(X.translation())));
}

inline Iso3 toEigen(const btTransform& X) {
  Iso3 out = Iso3::Identity();
  const btMatrix3x3& B = X.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = B[r][c];
  out.translation() = toEigen(X.getOrigin());
  return out;
}

inline bool isIdentity(const btTransform& X) {
  const btMatrix3x3& B = X.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (B[r][c] != (r == c ? 1.0 : 0.0)) return false;
  return X.getOrigin().x() == 0 && X.getOrigin().y() == 0 && X.getOrigin().z() == 0;
}

}  // namespace manipcd::detail
