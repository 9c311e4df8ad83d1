#include "sim/validation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "manipcd/bullet/NarrowPhaseCollision/GjkReference.h"
#include "manipcd/collision/checker.h"
#include "manipcd/core/error.h"
#include "manipcd/core/parallel.h"
#include "manipcd/geometry/lp_intersection.h"
#include "manipcd/robot/kinematics.h"
#include "sim/bench_baselines.h"
#include "sim/referee.h"

namespace manipcd::sim {

void Confusion::merge(const Confusion& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
  in_band += o.in_band;
}

void MeshReferenceCounts::merge(const MeshReferenceCounts& o) {
  fcl_calls += o.fcl_calls;
  settled += o.settled;
  containment += o.containment;
  fcl_overruled += o.fcl_overruled;
  referee_calls += o.referee_calls;
  inconsistent += o.inconsistent;
}

void MethodStats::merge(const MethodStats& o) {
  pairs.merge(o.pairs);
  configs.merge(o.configs);
  max_disagreement_distance = std::max(max_disagreement_distance, o.max_disagreement_distance);
  max_fn_depth = std::max(max_fn_depth, o.max_fn_depth);
  sum_fn_depth += o.sum_fn_depth;
  max_fp_distance = std::max(max_fp_distance, o.max_fp_distance);
}

const MethodStats& ValidationReport::obstacleMethod(const std::string& name) const {
  for (const MethodStats& m : obstacle)
    if (m.name == name) return m;
  fail("ValidationReport", "no method '" + name + "'");
}

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::vector<double> configurationAt(const RobotModel& robot, std::uint64_t seed, std::size_t i) {
  std::mt19937_64 rng(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(i))));
  std::vector<double> q;
  for (int j : robot.dofJoints()) {
    const Joint& joint = robot.joints()[j];
    double lo = joint.lower, hi = joint.upper;
    if (!std::isfinite(lo) || !std::isfinite(hi)) lo = -M_PI, hi = M_PI;
    q.push_back(std::uniform_real_distribution<double>(lo, hi)(rng));
  }
  return q;
}

// Per-configuration bookkeeping of one method.
struct ConfigFlags {
  bool ref = false, got = false, outside_band = false;
};

void tallyPair(MethodStats& m, ConfigFlags& cfg, bool ref, bool got, double d_ref, double band) {
  cfg.ref |= ref;
  cfg.got |= got;
  if (ref == got) {
    (ref ? m.pairs.tp : m.pairs.tn)++;
    return;
  }
  m.max_disagreement_distance = std::max(m.max_disagreement_distance, std::fabs(d_ref));
  if (std::fabs(d_ref) < band) {
    ++m.pairs.in_band;
    return;
  }
  cfg.outside_band = true;
  if (got) {
    ++m.pairs.fp;
    m.max_fp_distance = std::max(m.max_fp_distance, d_ref);
  } else {
    ++m.pairs.fn;
    m.max_fn_depth = std::max(m.max_fn_depth, -d_ref);
    m.sum_fn_depth += -d_ref;
  }
}

void tallyConfig(MethodStats& m, const ConfigFlags& cfg) {
  if (cfg.ref == cfg.got) (cfg.ref ? m.configs.tp : m.configs.tn)++;
  else if (!cfg.outside_band) ++m.configs.in_band;
  else (cfg.got ? m.configs.fp : m.configs.fn)++;
}

struct Accumulator {
  std::vector<MethodStats> obstacle, self;
  std::vector<MethodStats> density;  // 2 per density level: points, certified
  std::uint64_t reference_failures = 0, reference_conflicts = 0, gjk_calls = 0;
  MeshReferenceCounts mesh;
};

struct AabbW {
  Vec3 lo, hi;
};

AabbW aabbOf(const Obb& box_W) {
  const Mat3 R = box_W.X_FB.linear();
  const Vec3 e = R.cwiseAbs() * box_W.half_extents;
  const Vec3 c = box_W.X_FB.translation();
  return {c - e, c + e};
}

// The largest per-axis gap between two AABBs (<= 0 when they overlap).
double aabbGap(const AabbW& a, const Vec3& lo, const Vec3& hi) {
  return std::max((lo - a.hi).maxCoeff(), (a.lo - hi).maxCoeff());
}

// The reference for one pair: GJK + EPA in both argument orders. btGjkPairDetector in 3.24 can
// report a positive distance for a shallowly penetrating box pair in one order (seen on scene 2:
// +1.4 mm in one order, -2.0 mm in the other, with a common point 0.8 mm inside both solids), and
// rarely in both (scene 1, 1 pair in 7 million). A separation is accepted only when the plane
// GJK returns with it really separates the vertices. When the two orders disagree on the
// verdict, or a separation is not backed by its plane, an exact certificate decides, checked by plain
// arithmetic (not by trusting the LP): a point inside both half-space systems (slack <= 1e-12)
// proves contact, a Farkas vector proves separation. Without one the pair counts as a reference
// failure (taken as colliding).
struct Reference {
  double distance = 0.0;
  bool conflict = false, failed = false;
};

// True when g's normal (from the second solid toward the first) separates the vertex sets.
bool separatedAlongNormal(const GjkDistance& g, const Polyhedron& first, const Polyhedron& second) {
  const Vec3 n = g.normal_on_b_W;
  if (!(n.norm() > 0.5)) return false;
  double min_first = std::numeric_limits<double>::infinity();
  double max_second = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : first.vertices) min_first = std::min(min_first, n.dot(v));
  for (const Vec3& v : second.vertices) max_second = std::max(max_second, n.dot(v));
  return min_first > max_second;
}

Reference referenceDistance(const btConvexShape& a, const Iso3& X_WA, const Polyhedron& P_W,
                            const btConvexShape& b, const Iso3& X_WB, const Polyhedron& Q_W) {
  const GjkDistance ab = gjkSignedDistance(a, X_WA, b, X_WB);
  const GjkDistance ba = gjkSignedDistance(b, X_WB, a, X_WA);
  Reference r;
  // Both orders agree, and a claimed separation is backed by its own separating plane (GJK can
  // also report a separation in both orders for penetrating boxes: scene 1, self pair 1-6).
  if (ab.valid && ba.valid && (ab.distance <= 0) == (ba.distance <= 0) &&
      (ab.distance <= 0 || separatedAlongNormal(ab, P_W, Q_W) ||
       separatedAlongNormal(ba, Q_W, P_W))) {
    r.distance = ab.distance;
    return r;
  }
  r.conflict = true;
  const double lo = std::min(ab.valid ? ab.distance : 0.0, ba.valid ? ba.distance : 0.0);
  const double hi = std::max(ab.valid ? ab.distance : 0.0, ba.valid ? ba.distance : 0.0);
  const IntersectionResult lp = intersectPolyhedra(P_W, Q_W);
  MatX3 M(P_W.numPlanes() + Q_W.numPlanes(), 3);
  VecX h(M.rows());
  M << P_W.A, Q_W.A;
  h << P_W.b, Q_W.b;
  constexpr double kTol = 1e-12;
  if (lp.intersecting && P_W.maxSlack(lp.witness) <= kTol && Q_W.maxSlack(lp.witness) <= kTol) {
    r.distance = std::min(lo, 0.0);
  } else if (!lp.intersecting && verifyFarkas(M, h, lp.farkas, kTol)) {
    r.distance = std::max(hi, std::numeric_limits<double>::min());
  } else {
    r.failed = true;
    r.distance = 0.0;
  }
  return r;
}

// Colliding (link slot, obstacle) pairs of one Checker result.
void markPairs(const Result& r, const std::vector<int>& slot_of_link, std::size_t nobs,
               std::vector<char>& hit) {
  std::fill(hit.begin(), hit.end(), 0);
  for (const PairHit& p : r.pairs)
    if (p.obstacle >= 0) hit[slot_of_link[p.link] * nobs + p.obstacle] = 1;
}

void checkValidationOptions(const ValidationOptions& options) {
  if (options.configs == 0) fail("--configs", "must be >= 1");
  if (options.threads < 1) fail("--threads", "must be >= 1");
  if (!(options.band >= 0) || !std::isfinite(options.band)) fail("--band", "must be >= 0");
  for (int n : options.density_subdivisions)
    if (n < 1 || n > 200) fail("--density", "subdivision levels must be in 1..200");
}

// What every worker reads, built once before they start: the reference shapes, the checkers
// (the scene's and one per density level) and the requests of the methods compared.
struct ValidationContext {
  const RobotModel& robot;
  const Scene& scene;
  const ValidationOptions& options;
  const std::vector<int>& links;
  std::size_t nl, no;
  std::vector<int> slot_of_link;
  // Reference shapes: link boxes in their link frames, obstacles in W.
  std::vector<std::unique_ptr<btConvexHullShape>> link_hull, obstacle_hull;
  // Non-convex obstacles: FCL's BVH collision on their surface (when built with FCL), and the
  // referee's own closedness of the mesh (closed meshes are solids).
  std::vector<std::unique_ptr<SurfaceCollider>> surface_ref;
  std::vector<char> closed;
  bool any_mesh = false;
  double rho_max = 0.0;
  double prefilter = 0.0;  // AABB gap under which a pair gets a reference; set last
  Checker checker;
  std::vector<std::unique_ptr<Checker>> density_checkers;
  std::size_t density_configs = 0;
  Request exact_req, lp_req, pts_req, cert_req;

  ValidationContext(const RobotModel& r, const Scene& s, const ValidationOptions& o,
                    std::vector<DensityRow>& density_rows)
      : robot(r), scene(s), options(o), links(r.collisionLinks()), nl(links.size()),
        no(s.obstacles.size()), slot_of_link(r.links().size(), -1), surface_ref(no), closed(no, 0),
        checker(r, s) {
    for (std::size_t i = 0; i < nl; ++i) slot_of_link[links[i]] = static_cast<int>(i);
    buildReferenceShapes();
    buildDensityCheckers(density_rows);
    prefilter = rho_max + 1e-6;
    density_configs = options.density_configs == 0
                          ? options.configs
                          : std::min(options.configs, options.density_configs);
    setRequests();
  }

  void buildReferenceShapes() {
    for (int l : links) link_hull.push_back(makeReferenceHull(robot.links()[l].obb_L->corners()));
    for (std::size_t oi = 0; oi < no; ++oi) {
      const Obstacle& o = scene.obstacles[oi];
      obstacle_hull.push_back(makeReferenceHull(o.polyhedron_W.vertices));
      rho_max = std::max(rho_max, o.samples.covering_radius);
      if (o.convex) continue;
      any_mesh = true;
      if (options.use_fcl) surface_ref[oi] = makeFclSurfaceCollider(o.surface_W);
      closed[oi] = meshIsClosed(o.surface_W);
    }
  }

  // The density study: the same scene resampled at each level.
  void buildDensityCheckers(std::vector<DensityRow>& rows) {
    for (int n : options.density_subdivisions) {
      Scene resampled = scene;
      SamplingOptions so;
      so.subdivisions = n;
      DensityRow row;
      row.subdivisions = n;
      for (Obstacle& o : resampled.obstacles) {
        o.samples = sampleSurface(o.surface_W, so, o.name);
        row.points += o.samples.points.size();
        row.covering_radius = std::max(row.covering_radius, o.samples.covering_radius);
        rho_max = std::max(rho_max, o.samples.covering_radius);
      }
      rows.push_back(row);
      density_checkers.push_back(std::make_unique<Checker>(robot, resampled));
    }
  }

  void setRequests() {
    exact_req.method = Method::kExact;
    lp_req.method = Method::kLp;
    pts_req.method = cert_req.method = Method::kPoints;
    cert_req.certified = true;
    for (Request* r : {&exact_req, &lp_req, &pts_req, &cert_req}) {
      r->self_collision = false;
      r->contacts = ContactMode::kPerPair;
    }
    // The exact row also reports the self pairs (every colliding pair, with contacts on).
    exact_req.self_collision = true;
  }
};

// One worker's configurations (every threads-th from its index), tallied into its Accumulator.
// The buffers are per (link slot, obstacle) pair, k = slot * no + obstacle.
class ConfigWorker {
 public:
  ConfigWorker(const ValidationContext& c, Accumulator& acc)
      : c_(c), acc_(acc), d_ref_(c.nl * c.no), ref_hit_(c.nl * c.no), exact_hit_(c.nl * c.no),
        lp_hit_(c.nl * c.no), pts_hit_(c.nl * c.no), cert_hit_(c.nl * c.no), box_W_(c.nl),
        aabb_(c.nl) {
    acc.obstacle.assign(kObstacleRows, {});
    acc.self.assign(kSelfRows, {});
    acc.density.assign(2 * c.density_checkers.size(), {});
  }

  void run(std::size_t i) {
    const std::vector<double> q = configurationAt(c_.robot, c_.options.seed, i);
    X_WL_ = forwardKinematics(c_.robot, q);
    for (std::size_t li = 0; li < c_.nl; ++li) {
      box_W_[li] = c_.robot.links()[c_.links[li]].obb_L->transformed(X_WL_[c_.links[li]]);
      aabb_[li] = aabbOf(box_W_[li]);
    }
    const Result exact_result = c_.checker.check(q, c_.exact_req);
    markPairs(exact_result, c_.slot_of_link, c_.no, exact_hit_);
    markPairs(c_.checker.check(q, c_.lp_req), c_.slot_of_link, c_.no, lp_hit_);
    markPairs(c_.checker.check(q, c_.pts_req), c_.slot_of_link, c_.no, pts_hit_);
    markPairs(c_.checker.check(q, c_.cert_req), c_.slot_of_link, c_.no, cert_hit_);
    obstacleReferences();
    const std::vector<char>* got[kObstacleRows] = {&exact_hit_, &lp_hit_, &pts_hit_, &cert_hit_};
    for (int m = 0; m < kObstacleRows; ++m) tallyObstaclePairs(acc_.obstacle[m], *got[m]);
    tallySelfPairs(exact_result);
    if (i < c_.density_configs) tallyDensity(q);
  }

 private:
  // The reference of every link-obstacle pair. Mesh pairs leave their distance NaN until a
  // method disagrees with them (distance() below): it is a bisection on the referee.
  void obstacleReferences() {
    for (std::size_t li = 0; li < c_.nl; ++li)
      for (std::size_t oi = 0; oi < c_.no; ++oi) {
        const std::size_t k = li * c_.no + oi;
        const Obstacle& o = c_.scene.obstacles[oi];
        const double gap = aabbGap(aabb_[li], o.aabb_min_W, o.aabb_max_W);
        double d = gap;
        if (gap <= c_.prefilter && o.convex) {
          ++acc_.gjk_calls;
          const Reference ref = referenceDistance(
              *c_.link_hull[li], X_WL_[c_.links[li]], Polyhedron::fromObb(box_W_[li]),
              *c_.obstacle_hull[oi], Iso3::Identity(), o.polyhedron_W);
          acc_.reference_conflicts += ref.conflict;
          acc_.reference_failures += ref.failed;
          d = ref.distance;
        } else if (gap <= c_.prefilter) {
          ref_hit_[k] = meshReference(li, oi, k);
          d_ref_[k] = std::numeric_limits<double>::quiet_NaN();
          continue;
        }
        d_ref_[k] = d;
        ref_hit_[k] = d <= 0.0;
      }
  }

  // FCL where it agrees with the exact method; the referee settles every disagreement (and,
  // without FCL, decides every pair).
  bool meshReference(std::size_t li, std::size_t oi, std::size_t k) {
    const Obstacle& o = c_.scene.obstacles[oi];
    if (!c_.surface_ref[oi]) {
      ++acc_.mesh.referee_calls;
      return boxMeetsSurface(box_W_[li], o.surface_W, c_.closed[oi]);
    }
    ++acc_.mesh.fcl_calls;
    const bool fcl = c_.surface_ref[oi]->collides(box_W_[li]);
    if (fcl == static_cast<bool>(exact_hit_[k])) return fcl;
    bool contained = false;
    const bool truth = boxMeetsSurface(box_W_[li], o.surface_W, c_.closed[oi], &contained);
    ++acc_.mesh.settled;
    acc_.mesh.containment += contained;
    acc_.mesh.fcl_overruled += truth != fcl;
    return truth;
  }

  double distance(std::size_t k) {
    if (std::isnan(d_ref_[k])) {
      const std::size_t li = k / c_.no, oi = k % c_.no;
      d_ref_[k] = boxGrowthDistance(box_W_[li], c_.scene.obstacles[oi].surface_W, c_.closed[oi],
                                    c_.prefilter);
      acc_.mesh.inconsistent += (d_ref_[k] <= 0.0) != static_cast<bool>(ref_hit_[k]) &&
                                std::fabs(d_ref_[k]) >= c_.options.band;
    }
    return d_ref_[k];
  }

  void tallyObstaclePairs(MethodStats& m, const std::vector<char>& got) {
    ConfigFlags cfg;
    for (std::size_t k = 0; k < c_.nl * c_.no; ++k) {
      const bool g = got[k];
      tallyPair(m, cfg, ref_hit_[k], g, g == ref_hit_[k] ? 0.0 : distance(k), c_.options.band);
    }
    tallyConfig(m, cfg);
  }

  // Self pairs in I: the exact SAT, method 1 and the paper's SAT against GJK on the same boxes.
  void tallySelfPairs(const Result& exact_result) {
    ConfigFlags cfg_exact, cfg_lp, cfg_sat;
    for (const auto& [a, b] : c_.robot.selfCollisionPairs()) {
      const int sa = c_.slot_of_link[a], sb = c_.slot_of_link[b];
      const Polyhedron P_a = Polyhedron::fromObb(box_W_[sa]), P_b = Polyhedron::fromObb(box_W_[sb]);
      const Reference ref =
          referenceDistance(*c_.link_hull[sa], X_WL_[a], P_a, *c_.link_hull[sb], X_WL_[b], P_b);
      ++acc_.gjk_calls;
      acc_.reference_conflicts += ref.conflict;
      acc_.reference_failures += ref.failed;
      const double d = ref.distance;
      const bool lp = intersectPolyhedra(P_a, P_b).intersecting;
      const bool sat = obbsOverlapSat(box_W_[sa], box_W_[sb]);
      const int lo = std::min(a, b), hi = std::max(a, b);  // (clang 14 cannot capture a, b)
      const bool exact =
          std::any_of(exact_result.pairs.begin(), exact_result.pairs.end(), [&](const PairHit& p) {
            return p.obstacle < 0 && std::min(p.link, p.other_link) == lo &&
                   std::max(p.link, p.other_link) == hi;
          });
      tallyPair(acc_.self[0], cfg_exact, d <= 0.0, exact, d, c_.options.band);
      tallyPair(acc_.self[1], cfg_lp, d <= 0.0, lp, d, c_.options.band);
      tallyPair(acc_.self[2], cfg_sat, d <= 0.0, sat, d, c_.options.band);
    }
    tallyConfig(acc_.self[0], cfg_exact);
    tallyConfig(acc_.self[1], cfg_lp);
    tallyConfig(acc_.self[2], cfg_sat);
  }

  // The density study: points and certified mode on each resampled scene, against the same
  // reference (the solids do not change with the sampling).
  void tallyDensity(const std::vector<double>& q) {
    for (std::size_t k = 0; k < c_.density_checkers.size(); ++k) {
      markPairs(c_.density_checkers[k]->check(q, c_.pts_req), c_.slot_of_link, c_.no, pts_hit_);
      markPairs(c_.density_checkers[k]->check(q, c_.cert_req), c_.slot_of_link, c_.no, cert_hit_);
      tallyObstaclePairs(acc_.density[2 * k], pts_hit_);
      tallyObstaclePairs(acc_.density[2 * k + 1], cert_hit_);
    }
  }

  const ValidationContext& c_;
  Accumulator& acc_;
  std::vector<double> d_ref_;
  std::vector<char> ref_hit_, exact_hit_, lp_hit_, pts_hit_, cert_hit_;
  std::vector<Obb> box_W_;
  std::vector<AabbW> aabb_;
  std::vector<Iso3> X_WL_;
};

// The workers' tallies merged into the report, with the rows' names.
void mergeInto(ValidationReport& report, const std::vector<Accumulator>& accs) {
  report.obstacle.assign(kObstacleRows, {});
  report.self.assign(kSelfRows, {});
  const char* obstacle_names[kObstacleRows] = {"exact", "lp", "points", "certified"};
  const char* self_names[kSelfRows] = {"exact", "lp", "sat"};
  for (int m = 0; m < kObstacleRows; ++m) report.obstacle[m].name = obstacle_names[m];
  for (int m = 0; m < kSelfRows; ++m) report.self[m].name = self_names[m];
  for (const Accumulator& a : accs) {
    for (int m = 0; m < kObstacleRows; ++m) report.obstacle[m].merge(a.obstacle[m]);
    for (int m = 0; m < kSelfRows; ++m) report.self[m].merge(a.self[m]);
    for (std::size_t k = 0; k < report.density.size(); ++k) {
      report.density[k].points_method.merge(a.density[2 * k]);
      report.density[k].certified.merge(a.density[2 * k + 1]);
    }
    report.reference_failures += a.reference_failures;
    report.reference_conflicts += a.reference_conflicts;
    report.gjk_calls += a.gjk_calls;
    report.mesh.merge(a.mesh);
  }
  for (DensityRow& row : report.density) {
    row.points_method.name = "points";
    row.certified.name = "certified";
  }
}

}  // namespace

ValidationReport runValidation(const RobotModel& robot, const Scene& scene,
                               const ValidationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  checkValidationOptions(options);
  ValidationReport report;
  const ValidationContext ctx(robot, scene, options, report.density);

  std::vector<Accumulator> accs(static_cast<std::size_t>(options.threads));
  parallelChunks(accs.size(), options.threads, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t t = lo; t < hi; ++t) {
      ConfigWorker worker(ctx, accs[t]);
      for (std::size_t i = t; i < options.configs; i += static_cast<std::size_t>(options.threads))
        worker.run(i);
    }
  });

  report.scene = scene.name;
  report.configs = options.configs;
  report.seed = options.seed;
  report.links = ctx.nl;
  report.obstacles = ctx.no;
  report.self_pairs = robot.selfCollisionPairs().size();
  report.band = options.band;
  report.mesh_reference = !ctx.any_mesh                  ? ""
                          : fclBuilt() && options.use_fcl ? "fcl-bvh+referee"
                                                          : "referee";
  mergeInto(report, accs);
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace manipcd::sim
