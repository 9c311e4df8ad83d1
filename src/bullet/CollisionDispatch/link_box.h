// The link box in an obstacle's frame, as btLinkObstacleCollisionAlgorithm tests it and as
// btGpuCollisionDispatcher sends it to the GPU.
#pragma once

#include <LinearMath/btTransform.h>

#include "bullet/convert.h"
#include "collision/point_box_kernel.h"
#include "manipcd/geometry/obb.h"

namespace manipcd::bt_detail {

/// Same construction as Checker's toRawBox (margin 0), so the verdicts agree bit for bit.
inline raw::BoxW<double> rawBox(const Obb& box) {
  raw::BoxW<double> b{};
  const Vec3 c = box.X_FB.translation();
  const Mat3 R = box.X_FB.linear();
  for (int k = 0; k < 3; ++k) {
    b.c[k] = c[k];
    for (int j = 0; j < 3; ++j) b.axis[k][j] = R(j, k);
    b.h[k] = box.half_extents[k] + 0.0;
  }
  return b;
}

/// X_OL: the link frame in the obstacle frame. With O = W (scene obstacles) it is X_WL itself,
/// so the box equals Checker's.
inline Iso3 linkInObstacle(const btTransform& X_WL, const btTransform& X_WO) {
  const Iso3 L = bt_convert::toEigen(X_WL);
  if (bt_convert::isIdentity(X_WO)) return L;
  return Iso3(bt_convert::toEigen(X_WO).inverse() * L);
}

}  // namespace manipcd::bt_detail
