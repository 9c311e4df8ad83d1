// The link frame in an obstacle's frame, as btLinkObstacleCollisionAlgorithm tests the link box
// and as btGpuCollisionDispatcher sends it to the GPU (the box itself: toRawBox, the checker's
// own construction, so the verdicts agree bit for bit).
#pragma once

#include <LinearMath/btTransform.h>

#include "bullet/convert.h"
#include "collision/link_box_chain.h"
#include "collision/point_box_kernel.h"
#include "manipcd/geometry/obb.h"

namespace manipcd::detail {

/// X_OL: the link frame in the obstacle frame. With O = W (scene obstacles) it is X_WL itself,
/// so the box equals Checker's.
inline Iso3 linkInObstacle(const btTransform& X_WL, const btTransform& X_WO) {
  const Iso3 L = detail::toEigen(X_WL);
  if (detail::isIdentity(X_WO)) return L;
  return Iso3(detail::toEigen(X_WO).inverse() * L);
}

}  // namespace manipcd::detail
