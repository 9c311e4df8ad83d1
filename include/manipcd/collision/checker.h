// The facade: one configuration in, a verdict and contacts out, whichever method runs underneath.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

namespace detail {
struct CandidateAccess;
}

enum class Method {
  /// The default: the verdict of the exact geometry, the link box (grown by the margin) against
  /// the obstacle's solid: never a miss, and a false alarm only for solids closer than the band,
  /// 1e-9 m as tested (separation is claimed above 1e-12 m + 1e-14 of the coordinates' size;
  /// docs/validation.md has the measurement). Box and convex obstacles by separating
  /// axes (the LP for hulls of more than 64 vertices), non-convex meshes by their samples as a
  /// filter, box-triangle tests and containment for closed meshes (open meshes are surfaces).
  /// Self pairs by the 15-axis box SAT. Exact for the link model (the fitted OBB), not for the
  /// link's mesh. The full argument is in src/collision/narrow_phase/narrow_phase.h.
  kExact,
  kLp,          ///< method 1: polyhedron vs polyhedron feasibility (Farkas), obstacles as polyhedra
  kPoints,      ///< method 2, IV-B: obstacle sample points vs link OBBs (the paper's choice)
  kLinkPoints,  ///< method 2, IV-A: link mesh points vs obstacle polyhedra (misses obstacles
                ///< wholly inside a link: the paper's documented blind spot)
};

const char* methodName(Method m);
/// Parses "exact", "lp", "points", "link-points"; throws Error otherwise.
Method parseMethod(const std::string& name);

enum class ContactMode {
  kNone,     ///< verdict only: stops at the first colliding pair, no contacts
  kPerPair,  ///< every pair examined; for each colliding pair its deepest contact
  kAll,      ///< every contact of every pair (up to Request::max_contacts)
};

struct Request {
  Method method = Method::kExact;
  /// Links are grown by this distance (metres) before testing: a safety margin.
  double margin = 0.0;
  bool self_collision = true;
  ContactMode contacts = ContactMode::kNone;
  std::size_t max_contacts = 1u << 20;  ///< cap for kAll
  /// Certified mode (method kPoints only; Checker::check throws Error for other methods, and for
  /// an obstacle whose SurfaceSamples::covering_radius_is_bound is false). Guarantees no false
  /// negative against the exact solids (link box grown by `margin`, obstacle solid), at the price
  /// of false positives within ρ of an obstacle (docs/validation.md measures them). A pair
  /// (link L, obstacle O) is reported when
  ///   (a) some sample s of O has Euclidean distance <= ρ_O to L (s lies in the Minkowski sum
  ///       L ⊕ B(ρ_O), a subset of "every half-space of L pushed out by ρ_O"), or
  ///   (b) L's centre lies in O's polyhedron (polyhedron_W: the hull for a non-convex obstacle).
  /// Why this catches every intersection: L and O are closed, L is convex (so connected). If L
  /// meets O and contains no point of O's surface ∂O, then L ∩ ∂O = ∅ splits L into the disjoint
  /// relatively open parts L ∩ int O (non-empty) and L \ O, so L \ O is empty and L lies inside
  /// O: its centre is in O and (b) fires. Otherwise some x ∈ ∂O lies in L; ρ_O bounds the distance
  /// from every surface point to its nearest sample (covering_radius_is_bound), so a sample s has
  /// |s - x| <= ρ_O, hence dist(s, L) <= ρ_O and (a) fires. An obstacle wholly inside L is the
  /// first case (its surface is in L). Distances carry a 1e-12 m slack against round-off.
  /// Contacts (kPerPair/kAll): samples inside L as in plain kPoints; a pair found only by (a)
  /// reports its closest sample with depth = its smallest face slack sign-flipped (> 0: outside
  /// L, by at most ρ); a pair found only by (b) reports p_W = the link centre, depth = the
  /// centre's largest obstacle face slack (<= 0), normal_W = zero.
  bool certified = false;
  /// Methods kPoints (plain and certified) and kExact: use the static index built by the Checker
  /// (obstacle AABBs, obstacle OBBs by separating axes, a BVH of point cells; link bounding
  /// spheres before self-collision SAT). Culling is conservative and the surviving samples meet
  /// the same predicate, so verdicts, pairs and contacts equal those of use_index = false, which
  /// for kPoints is Algorithm 1 as written (every sample against every link box), the naive
  /// baseline, and for kExact every pair through the exact tests. Only Result::tests differs.
  /// Ignored by other methods.
  bool use_index = true;
};

/// One contact, in Bullet's convention (manifold body A = link, body B = obstacle): the point lies
/// on the obstacle, the unit normal points from the obstacle toward the link, depth < 0 means
/// penetration, and the point on the link is p_W + normal_W * depth.
///  - kPoints and kExact: for each sample inside the link, p_W is the sample, -depth its smallest
///    slack to the link's faces, normal_W = -(outward normal of that face), point = its index.
///  - kExact, a colliding pair with no sample inside: one contact from the exact test (point =
///    -1): normal_W the least-overlap separating axis (from the obstacle toward the link), depth
///    = -(overlap on it), the point on the link the box corner deepest along -normal_W. A link
///    wholly inside a closed mesh: p_W = the link centre, normal zero, depth 0. Self pairs: the
///    same least-overlap contact of link against other_link.
///  - kLinkPoints: the link surface point lies inside the obstacle; p_W is its projection on the
///    nearest obstacle face, normal_W that face's outward normal.
///  - kLp, and self pairs under methods other than kExact: p_W is the LP witness, depth = t*
///    (minus the radius of the largest ball inside both solids), normal_W is zero (the LP gives
///    no direction).
struct Contact {
  int link = -1;      ///< link index in RobotModel::links
  int obstacle = -1;  ///< obstacle index; -1 for a self-collision contact
  int other_link = -1;  ///< for self-collision
  std::int64_t point = -1;  ///< sample index within the obstacle (or link mesh point for IV-A)
  Vec3 p_W = Vec3::Zero();
  Vec3 normal_W = Vec3::Zero();
  double depth = 0.0;
};

struct PairHit {
  int link = -1;
  int obstacle = -1;    ///< -1 for self-collision
  int other_link = -1;  ///< >= 0 for self-collision
};

struct Result {
  bool colliding = false;
  /// Colliding pairs: only the first one with ContactMode::kNone, all of them otherwise.
  std::vector<PairHit> pairs;
  std::vector<Contact> contacts;
  std::uint64_t tests = 0;  ///< point or LP tests performed (for benchmarks)
};

/// What Checker::checkBatch can run on this CPU.
struct BatchLanes {
  std::vector<int> widths;  ///< 1 (check() per row), then 2, 4, 8 as SSE2, AVX2, AVX-512F allow
  int best = 1;             ///< the default: the widest, unless MANIPCD_BATCH_LANES names another
  std::string description;  ///< of `best`, e.g. "AVX2, 4 lanes"
};
BatchLanes batchLanes();

/// Checks configurations of one robot against one static scene. Construction precomputes
/// everything static (points, polyhedra, link surface points); check() is const and thread-safe.
class Checker {
 public:
  Checker(const RobotModel& robot, const Scene& scene);
  ~Checker();
  Checker(Checker&&) noexcept;
  Checker& operator=(Checker&&) noexcept;

  /// q must already be validated (RobotModel::checkConfiguration).
  Result check(std::span<const double> q, const Request& request = {}) const;

  /// Verdicts of B configurations stored row-major (q_rowmajor.size() == B * numDof(), rows
  /// validated by the caller as for check()): out[i] = 1 when row i collides, else 0, equal to
  /// check(row, request).colliding (request.contacts is treated as kNone). `threads` <= 0 uses
  /// std::thread::hardware_concurrency(); rows are split in contiguous chunks of at least 256
  /// rows, one per thread of a persistent pool (manipcd/core/parallel.h), so a batch of fewer
  /// than 512 rows runs on the calling thread alone. Throws Error on a size that is not a
  /// multiple of numDof().
  ///
  /// Method kExact runs `lanes` configurations at a time in SIMD lanes (forward kinematics, the
  /// AABB cull and the box SAT, computed by the same templates as check(), so every verdict is
  /// bit for bit check()'s; a configuration that meets a non-box obstacle is finished by
  /// check()). lanes: 0 = batchLanes().best, 1 = check() per row, 2/4/8 = that width (Error
  /// if this CPU lacks it). Other methods run check() per row.
  std::vector<std::uint8_t> checkBatch(std::span<const double> q_rowmajor,
                                       const Request& request = {}, int threads = 0,
                                       int lanes = 0) const;
  /// checkBatch, and first[i] = the first colliding pair of row i as check(row) reports it with
  /// ContactMode::kNone (pairs.front()); PairHit{} (link -1) for a free row. first.size() must
  /// be B (Error otherwise).
  std::vector<std::uint8_t> checkBatch(std::span<const double> q_rowmajor,
                                       std::span<PairHit> first, const Request& request = {},
                                       int threads = 0, int lanes = 0) const;

  /// Replaces the points of point-cloud obstacle `obstacle` (index into scene().obstacles, whose
  /// cloud_radius is set) by `points_W` (world frame, taken as they are: the scene's voxel
  /// filter applies to files only), and rebuilds its part of the index in O(n), so that every
  /// later check() equals that of a Checker built from the scene with this cloud (contacts
  /// name points by their index in points_W). For a camera's cloud each frame: the goal is 2 ms
  /// for 300,000 points on one core (`manipcd bench` times it; docs/benchmarks.md). The const&
  /// overload copies into the previous frame's buffers (no allocation once they are large
  /// enough); the && one takes the caller's and leaves points_W empty but holding the previous
  /// frame's buffers (freed by the caller, or reused without page faults when it fills them
  /// again). Not safe concurrently with check() or checkBatch()
  /// on this Checker. An empty cloud meets nothing. Throws Error, leaving the checker unchanged,
  /// for an obstacle that is not a cloud, a non-finite coordinate, one beyond kMaxCoordinate, or
  /// a scene total above kMaxScenePoints.
  void updatePointCloud(int obstacle, const PointsSoA& points_W);
  void updatePointCloud(int obstacle, PointsSoA&& points_W);
  /// Whether some obstacle is a point cloud (methods kLp and kLinkPoints then throw).
  bool hasPointCloud() const;

  const RobotModel& robot() const;
  const Scene& scene() const;

 private:
  friend struct detail::CandidateAccess;  // the GPU's candidate filter feeds the exact CPU tests
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd
