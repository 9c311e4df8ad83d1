// What btSampledObstacleShape keeps for the narrow phase: the obstacle's sample index and its
// exact shape, both in the obstacle's own frame O, so a moving obstacle keeps them valid.
#pragma once

#include "collision/narrow_phase/narrow_phase.h"
#include "collision/point_index.h"
#include "manipcd/bullet/CollisionShapes/btSampledObstacleShape.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

struct btSampledObstacleShape::NarrowData {
  Scene scene;       ///< one obstacle, everything in O (the index reads its samples)
  PointIndex index;  ///< over scene
  narrow::ObstacleShape shape;

  narrow::Samples samples() const { return index.samples(scene, 0); }
};

}  // namespace manipcd
