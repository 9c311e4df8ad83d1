// A btCollisionDispatcher that evaluates every link–sampled-obstacle pair of a step in one GPU
// launch before the narrow phase runs.
#pragma once

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

class btCollisionObject;
class btCollisionShape;

namespace manipcd {

namespace gpu {
class PointSetQuery;
}

/// dispatchAllCollisionPairs first walks the overlapping pairs, collects every pair of a box
/// btLinkPolyhedronShape and a btSampledObstacleShape that needsCollision lets through, and asks
/// the GPU (gpu::PointSetQuery, one launch for the whole step) which samples may lie in each
/// link box. Then the usual dispatch runs, and btLinkObstacleCollisionAlgorithm tests only those
/// candidates, in double, with its own code: contacts and manifolds are the same as with a plain
/// btCollisionDispatcher, only faster when there are many samples.
///
/// The candidates live only during dispatchAllCollisionPairs: contactTest and contactPairTest
/// (which do not dispatch all pairs) run the algorithm's CPU path, as do pairs of non-box links,
/// continuous dispatch and every pair when no GPU is usable (one line on stderr at construction
/// when a device exists but fails; usesGpu() says which).
///
/// Obstacle samples are uploaded once, on first sight of a shape; a shape must stay unchanged
/// (and alive) while this dispatcher can see it.
class btGpuCollisionDispatcher : public btCollisionDispatcher {
 public:
  explicit btGpuCollisionDispatcher(btCollisionConfiguration* configuration);
  ~btGpuCollisionDispatcher() override;

  bool usesGpu() const;
  /// The device description, or why the CPU answers.
  const std::string& status() const;

  void dispatchAllCollisionPairs(btOverlappingPairCache* pairCache, const btDispatcherInfo& dispatchInfo,
                                 btDispatcher* dispatcher) override;

  /// During dispatchAllCollisionPairs: the sorted candidate sample indices of (link, obstacle)
  /// for this step, or nullptr (test every sample).
  const std::vector<std::int64_t>* stepCandidates(const btCollisionObject* link,
                                                  const btCollisionObject* obstacle) const;

  struct StepStats {
    std::size_t pairs = 0;        ///< pairs evaluated on the GPU in the last step
    std::size_t launches = 0;     ///< GPU query calls in the last step (0 or 1)
    std::size_t candidates = 0;   ///< candidate samples handed to the algorithms
    std::uint64_t tests = 0;      ///< point tests the GPU did
  };
  const StepStats& lastStep() const { return m_stats; }

 private:
  std::unique_ptr<gpu::PointSetQuery> m_query;
  std::map<const btCollisionShape*, int> m_sets;  // obstacle shape -> point set id
  using PairKey = std::pair<const btCollisionObject*, const btCollisionObject*>;
  std::map<PairKey, std::size_t> m_pairIndex;  // (link, obstacle) -> m_candidates index
  std::vector<std::vector<std::int64_t>> m_candidates;
  bool m_inDispatch = false;
  StepStats m_stats;
};

}  // namespace manipcd
