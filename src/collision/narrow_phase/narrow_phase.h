// The narrow phase: one place where a (link box, obstacle) pair or a self pair is decided and its
// contacts assembled, for every consumer (Checker in every mode, the Bullet algorithms, the GPU's
// host side). Stages: the caller's cull (broadphase) -> sample filter -> exact decision ->
// contacts. Boxes arrive in the obstacle's frame F, already grown by the margin; contacts leave
// in F (callers with F != W move them).
//
// What each mode guarantees (the solids are closed: touching collides):
//  - kExact: the verdict of the exact geometry, the link box against the obstacle's solid.
//    Separated is reported only with a certificate (an axis that separates the two by more than
//    ObstacleShape::tolerance(), about 1e-12 m), so round-off never hides a collision; a pair
//    reported colliding can be at most that far apart (the measured band is in docs/validation.md).
//    Per obstacle kind:
//      box, convex (<= kSatMaxVertices vertices): the separating-axis test, which is complete for
//        convex polytopes (see sat.h); larger hulls: method 1's LP (touch tolerance 1e-12 m).
//      mesh (not convex): (1) a sample inside the box decides "colliding"; (2) when the samples'
//        covering radius ρ is a bound and no sample lies within ρ of the box, the box meets no
//        surface point (every surface point has a sample within ρ), so it collides only if it
//        lies wholly inside a closed mesh: one containment test of its centre decides; (3)
//        otherwise every triangle whose cell may meet the box gets the box-triangle SAT, and a
//        closed mesh's containment test settles a box that meets none. An open mesh is a
//        surface only (nothing is "inside" it).
//      points only (no solid, no surface: a scan): the points are the geometry, so a point
//        inside the box decides, as in kPoints; with a radius r > 0 they are closed balls, and a
//        centre within Euclidean distance r of the box decides. Clouds get this test in every
//        mode (kPoints and kCertified too): their verdicts agree.
//    "Exact" is exact for the link model (the fitted OBB grown by the margin), not for the
//    link's visual mesh.
//  - kPoints: Algorithm 1 (paper IV-B): a sample inside the box. Misses thin contacts between
//    samples; kept to reproduce the paper.
//  - kCertified: no miss against the exact solids, false alarms within ρ (checker.h).
// Contacts (ContactMode kPerPair / kAll): kPoints and kExact report the samples inside the box;
// a colliding kExact pair with no sample inside reports one contact from the exact test instead
// (see satContact), so a colliding pair always carries at least one contact.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "collision/narrow_phase/obstacle_shape.h"
#include "collision/narrow_phase/sat.h"
#include "manipcd/collision/checker.h"

namespace manipcd::narrow {

enum class Mode { kExact, kPoints, kCertified };

/// The samples of one obstacle as a pair's scans read them.
struct Samples {
  const PointsSoA* points = nullptr;  ///< original order: contacts and candidates name these
  double covering_radius = 0.0;       ///< ρ
  bool covering_radius_is_bound = false;
  /// Production: a tree over the samples in tree order (x, y, z, orig: tree position -> index).
  const BoxTree* tree = nullptr;
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  const std::int32_t* orig = nullptr;  ///< int32: kMaxScenePoints < 2^31, and half the writes
  /// A device filter's candidates (sorted original indices, a superset of every sample that
  /// meets the predicate); used when `use_candidates`. With neither, every sample is read
  /// (Algorithm 1 as written).
  std::span<const std::int64_t> candidates;
  bool use_candidates = false;
  /// The candidates hold every sample within this distance of the box (0: inside it only).
  /// A mesh pair rules out the surface from "no sample near" only when this covers ρ.
  double candidates_reach = 0.0;
};

/// What is asked of one pair.
struct PairQuery {
  Mode mode = Mode::kExact;
  ContactMode contacts = ContactMode::kNone;
  std::size_t max_contacts = 1u << 20;
};

/// One pair's contacts as the contact mode wants them: every one (kAll, up to max_contacts in
/// the result) or only the deepest (kPerPair). finish() records the pair when anything was added.
class PairContacts {
 public:
  PairContacts(const PairQuery& q, Result& out) : q_(q), out_(out) {}
  bool hit() const { return hit_; }
  void add(const Contact& c) {
    if (!hit_ || c.depth < deepest_.depth) deepest_ = c;
    hit_ = true;
    if (q_.contacts == ContactMode::kAll && out_.contacts.size() < q_.max_contacts)
      out_.contacts.push_back(c);
  }
  /// Records the pair (link, obstacle) when it has a contact; returns whether it had.
  bool finish(int link, int obstacle) {
    if (!hit_) return false;
    out_.colliding = true;
    out_.pairs.push_back({link, obstacle, -1});
    if (q_.contacts == ContactMode::kPerPair) out_.contacts.push_back(deepest_);
    return true;
  }

 private:
  PairQuery q_;
  Result& out_;
  bool hit_ = false;
  Contact deepest_;
};

/// Round-off slack of the certified tests (metres).
inline constexpr double kCertifiedSlack = 1e-12;

/// Mode of a request (method kExact or kPoints; certified only with kPoints).
Mode modeOf(const Request& request);

/// Decides the pair (box_F, obstacle) and records it in `out` when colliding: out.colliding,
/// out.pairs (link, obstacle), and contacts per query.contacts (in F). out.tests counts the
/// samples, triangles and SAT/LP tests run. Returns whether the pair collides. `centre_F` is the
/// link box's centre (containment tests).
bool decidePair(const raw::BoxW<double>& box_F, const ObstacleShape& shape, const Samples& samples,
                const PairQuery& query, int link, int obstacle, Result& out);

/// Decides one self pair of boxes (same frame, grown): kExact by the 15-axis SAT (contact from
/// its least-overlap axis); the paper's modes as before: method 1's LP when `use_lp` (its
/// witness as the contact), else obbsOverlapSat. Records the pair (link_a, -1, link_b) and its
/// contact; returns whether it collides.
bool decideSelfPair(const raw::BoxW<double>& a, const raw::BoxW<double>& b, Mode mode, bool use_lp,
                    ContactMode contacts, int link_a, int link_b, Result& out);

/// A link given as a general convex polyhedron P_F (no box): the paper's point test, every
/// sample inside it as a contact (point = sample index, normal = -(outward normal of the face of
/// least slack), depth = that slack, <= 0), appended to `contacts` in sample order.
void polyhedronSampleContacts(const Polyhedron& P_F, const PointsSoA& samples, int link,
                              int obstacle, std::vector<Contact>& contacts);

/// The contact of an overlapping SAT (out.axis from the obstacle toward the link, out.depth the
/// least overlap): the link box's deepest corner along -axis is the point on the link, the
/// point on the obstacle lies `depth` back along +axis, normal = axis, depth = -overlap.
Contact satContact(const raw::BoxW<double>& box_F, const raw::SatOut<double>& sat, int link,
                   int obstacle);

}  // namespace manipcd::narrow
