// Built when FCL is not found: the bench reports its rows as "FCL not built", validate uses its
// referee alone.
#include "sim/bench_baselines.h"

namespace manipcd::sim {

bool fclBuilt() { return false; }

std::unique_ptr<SurfaceCollider> makeFclSurfaceCollider(const PolygonMesh&) { return nullptr; }

std::unique_ptr<Baseline> makeFclBaseline(const Scene&, std::span<const Obb>, bool) {
  return nullptr;
}

}  // namespace manipcd::sim
