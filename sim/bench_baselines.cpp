#include "sim/bench_baselines.h"

#include <exception>

#include "manipcd/geometry/obb.h"

namespace manipcd::sim {

bool obstacleAsBox(const Obstacle& obstacle, Obb* box_W) {
  const Polyhedron& P = obstacle.polyhedron_W;
  if (!obstacle.convex || P.numPlanes() != 6 || P.vertices.size() != 8) return false;
  try {
    const ObbFit fit = fitEnclosingObb(P.vertices, obstacle.name);
    if (fit.volume_ratio > 1.0 + 1e-6) return false;
    *box_W = fit.obb;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace manipcd::sim
