// Surface sampling of obstacles: the paper's face subdivision (section IV-B) and uniform area
// sampling, each with its covering radius ρ.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"

namespace manipcd {
namespace {

// Points one surface may produce before we refuse (scene.h).
constexpr double kMaxPoints = static_cast<double>(kMaxScenePoints);
// Probe budget of the dense ρ estimate for uniform sampling.
constexpr double kMaxProbes = 2e6;
// Probes per mean sample spacing along each lattice line of the ρ estimate.
constexpr double kProbesPerSpacing = 4.0;
// The ρ bound is computed from lattice corners recomputed per cell; they differ from the emitted
// samples by a few ulps, so the bound is widened by this relative amount.
constexpr double kRhoRelativeSlack = 1e-12;
constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();

/// The input mesh with exact duplicate vertices welded, degenerate faces dropped.
struct CleanMesh {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
  double extent = 0.0;  ///< bounding-box diagonal
};

double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

double polygonArea(const std::vector<Vec3>& vertices, const std::vector<int>& face) {
  Vec3 twice_area_vector = Vec3::Zero();
  const Vec3& p0 = vertices[face[0]];
  for (std::size_t k = 1; k + 1 < face.size(); ++k) {
    twice_area_vector += (vertices[face[k]] - p0).cross(vertices[face[k + 1]] - p0);
  }
  return 0.5 * twice_area_vector.norm();
}

CleanMesh prepare(const PolygonMesh& mesh, const std::string& what) {
  if (mesh.vertices.empty() || mesh.faces.empty()) fail(what, "empty surface mesh (no faces)");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    if (!p.allFinite()) fail(what, "surface mesh vertex " + std::to_string(i) + " is not finite");
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
      fail(what, "surface mesh vertex " + std::to_string(i) + " is too large (a coordinate beyond " +
                     std::to_string(static_cast<long>(kMaxCoordinate)) + " m)");
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  CleanMesh out;
  out.extent = (hi - lo).norm();

  // Weld vertices with bit-identical coordinates (STL-like inputs repeat them per triangle), so
  // that shared edges are recognised by index and their points are generated once.
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    auto [it, inserted] =
        index_of.try_emplace({p.x(), p.y(), p.z()}, static_cast<int>(out.vertices.size()));
    if (inserted) out.vertices.push_back(p);
    remap[i] = it->second;
  }

  const double min_area = 1e-14 * out.extent * out.extent;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    std::vector<int> face;
    for (int v : mesh.faces[f]) {
      if (v < 0 || v >= static_cast<int>(mesh.vertices.size())) {
        fail(what, "face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                       " out of range");
      }
      const int w = remap[v];
      if (face.empty() || face.back() != w) face.push_back(w);
    }
    while (face.size() > 1 && face.front() == face.back()) face.pop_back();
    if (face.size() < 3) continue;
    if (!(polygonArea(out.vertices, face) > min_area)) continue;
    out.faces.push_back(std::move(face));
  }
  if (out.faces.empty()) fail(what, "surface mesh has only zero-area faces");
  return out;
}

/// The longest polygon edge or fan diagonal: every lattice line is at most this long.
double longestSegment(const CleanMesh& mesh) {
  double longest = 0.0;
  for (const std::vector<int>& face : mesh.faces) {
    const std::size_t k = face.size();
    for (std::size_t i = 0; i < k; ++i) {
      longest =
          std::max(longest, (mesh.vertices[face[(i + 1) % k]] - mesh.vertices[face[i]]).norm());
    }
    if (k > 4) {
      for (std::size_t i = 2; i + 1 < k; ++i) {
        longest = std::max(longest, (mesh.vertices[face[i]] - mesh.vertices[face[0]]).norm());
      }
    }
  }
  return longest;
}

/// Exact max over triangle abc of the distance to the nearest of a, b, c. Inside the part of the
/// triangle nearest to one corner the distance is convex, so its maximum sits at a vertex of that
/// part: the circumcentre when it lies in the triangle, or where a perpendicular bisector crosses
/// an edge (the triangle's own corners give 0).
double triangleCoveringRadius(const Vec3& a, const Vec3& b, const Vec3& c) {
  const std::array<Vec3, 3> corner = {a, b, c};
  auto nearest = [&](const Vec3& x) {
    return std::min({(x - a).norm(), (x - b).norm(), (x - c).norm()});
  };
  double best = 0.0;

  const Vec3 ab = b - a, ac = c - a;
  const Vec3 normal = ab.cross(ac);
  const double denom = 2.0 * normal.squaredNorm();
  if (denom > 0.0) {
    const Vec3 centre =
        a + (ac.squaredNorm() * normal.cross(ab) + ab.squaredNorm() * ac.cross(normal)) / denom;
    // Barycentric coordinates of the circumcentre.
    const double area2 = normal.norm();
    const Vec3 n_unit = normal / area2;
    const double wa = (b - centre).cross(c - centre).dot(n_unit) / area2;
    const double wb = (c - centre).cross(a - centre).dot(n_unit) / area2;
    const double wc = 1.0 - wa - wb;
    if (wa >= 0.0 && wb >= 0.0 && wc >= 0.0) best = std::max(best, nearest(centre));
  }

  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const Vec3 dij = corner[j] - corner[i];
      const double rhs = 0.5 * (corner[j].squaredNorm() - corner[i].squaredNorm());
      for (int e = 0; e < 3; ++e) {
        const Vec3& p = corner[e];
        const Vec3 d = corner[(e + 1) % 3] - p;
        // Bisector of corners i, j: x . dij = rhs; on the edge x = p + t d.
        const double slope = d.dot(dij);
        if (slope == 0.0) continue;
        const double t = (rhs - p.dot(dij)) / slope;
        if (t >= 0.0 && t <= 1.0) best = std::max(best, nearest(p + t * d));
      }
    }
  }
  return best;
}

/// Upper bound of ρ over a convex quad cell from its four corners: either diagonal split gives a
/// bound (nearest of 3 corners is no nearer than nearest of 4); the smaller one is kept.
double quadCellCoveringRadius(const Vec3& c00, const Vec3& c10, const Vec3& c11, const Vec3& c01) {
  const double split_a =
      std::max(triangleCoveringRadius(c00, c10, c11), triangleCoveringRadius(c00, c11, c01));
  const double split_b =
      std::max(triangleCoveringRadius(c00, c10, c01), triangleCoveringRadius(c10, c11, c01));
  return std::min(split_a, split_b);
}

Vec3 bilinear(const std::array<Vec3, 4>& q, double u, double v) {
  return (1.0 - u) * (1.0 - v) * q[0] + u * (1.0 - v) * q[1] + u * v * q[2] + (1.0 - u) * v * q[3];
}

SurfaceSamples subdivide(const CleanMesh& mesh, int n, const std::string& what) {
  SurfaceSamples out;
  out.covering_radius_is_bound = true;
  const double nd = static_cast<double>(n);

  // Every point belongs to exactly one vertex, edge interior or face interior, and each of those
  // is emitted once (edges keyed by their welded vertex pair), so no deduplication is needed.
  std::vector<char> vertex_done(mesh.vertices.size(), 0);
  std::map<std::pair<int, int>, char> edge_done;
  auto emitVertex = [&](int v) {
    if (vertex_done[v]) return;
    vertex_done[v] = 1;
    out.points.push_back(mesh.vertices[v]);
  };
  auto emitEdge = [&](int v0, int v1) {
    const int lo = std::min(v0, v1), hi = std::max(v0, v1);
    if (!edge_done.try_emplace({lo, hi}, 1).second) return;
    const Vec3& p = mesh.vertices[lo];
    const Vec3 d = mesh.vertices[hi] - p;
    for (int k = 1; k < n; ++k) out.points.push_back(p + (k / nd) * d);
  };
  // Interior lattice points of triangle abc (all three barycentric indices >= 1) and its ρ.
  auto emitTriangleInterior = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    for (int i = 1; i < n; ++i) {
      for (int j = 1; i + j < n; ++j) {
        const int k = n - i - j;
        out.points.push_back((i * a + j * b + k * c) / nd);
      }
    }
    // The lattice cells are translates of one triangle and its point reflection.
    const Vec3 e1 = (b - a) / nd, e2 = (c - a) / nd;
    out.covering_radius = std::max(out.covering_radius, triangleCoveringRadius(a, a + e1, a + e2));
  };

  for (const std::vector<int>& face : mesh.faces) {
    const std::size_t k = face.size();
    for (int v : face) emitVertex(v);
    for (std::size_t i = 0; i < k; ++i) emitEdge(face[i], face[(i + 1) % k]);
    if (k == 4) {
      const std::array<Vec3, 4> q = {mesh.vertices[face[0]], mesh.vertices[face[1]],
                                     mesh.vertices[face[2]], mesh.vertices[face[3]]};
      for (int i = 1; i < n; ++i) {
        for (int j = 1; j < n; ++j) out.points.push_back(bilinear(q, i / nd, j / nd));
      }
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const double u0 = i / nd, u1 = (i + 1) / nd, v0 = j / nd, v1 = (j + 1) / nd;
          out.covering_radius =
              std::max(out.covering_radius,
                       quadCellCoveringRadius(bilinear(q, u0, v0), bilinear(q, u1, v0),
                                              bilinear(q, u1, v1), bilinear(q, u0, v1)));
        }
      }
      continue;
    }
    // Triangles, and larger convex polygons as a fan from vertex 0 whose diagonals are cut like
    // edges.
    const Vec3& a = mesh.vertices[face[0]];
    for (std::size_t i = 1; i + 1 < k; ++i) {
      if (i + 1 < k - 1) emitEdge(face[0], face[i + 1]);
      const Vec3& b = mesh.vertices[face[i]];
      const Vec3& c = mesh.vertices[face[i + 1]];
      // A sliver of a fan (collinear vertices) adds no surface; its lattice would repeat points.
      if (!(triangleArea(a, b, c) > 1e-14 * mesh.extent * mesh.extent)) continue;
      emitTriangleInterior(a, b, c);
    }
  }
  out.covering_radius *= 1.0 + kRhoRelativeSlack;
  if (out.points.empty()) fail(what, "subdivision produced no points");
  return out;
}

/// Deterministic uniform double in [0, 1) (std::uniform_real_distribution differs across
/// standard libraries; the seed must give the same points everywhere).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct Triangle {
  Vec3 a, b, c;
};

std::vector<Triangle> fanTriangles(const CleanMesh& mesh) {
  std::vector<Triangle> tris;
  for (const std::vector<int>& face : mesh.faces) {
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      tris.push_back({mesh.vertices[face[0]], mesh.vertices[face[i]], mesh.vertices[face[i + 1]]});
    }
  }
  return tris;
}

/// Nearest-sample queries through a uniform grid hash (cells of size `cell`).
class GridHash {
 public:
  GridHash(const PointsSoA& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::array<std::int64_t, 3> c = cellOf(points[i]);
      for (int d = 0; d < 3; ++d) {
        lo_[d] = std::min(lo_[d], c[d]);
        hi_[d] = std::max(hi_[d], c[d]);
      }
      cells_[key(c)].push_back(static_cast<std::uint32_t>(i));
    }
  }

  double nearestDistance(const Vec3& p) const {
    const std::array<std::int64_t, 3> c = cellOf(p);
    // Beyond this ring no cell holds a sample.
    std::int64_t max_ring = 0;
    for (int d = 0; d < 3; ++d) {
      max_ring = std::max({max_ring, std::abs(c[d] - lo_[d]), std::abs(hi_[d] - c[d])});
    }
    double best = std::numeric_limits<double>::infinity();
    for (std::int64_t r = 0; r <= max_ring; ++r) {
      for (std::int64_t dx = -r; dx <= r; ++dx) {
        for (std::int64_t dy = -r; dy <= r; ++dy) {
          const bool on_shell_xy = std::abs(dx) == r || std::abs(dy) == r;
          // Inside the shell's xy square only the top and bottom cells are new.
          const std::int64_t step = on_shell_xy ? 1 : std::max<std::int64_t>(1, 2 * r);
          for (std::int64_t dz = -r; dz <= r; dz += step) {
            auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it == cells_.end()) continue;
            for (std::uint32_t i : it->second) best = std::min(best, (points_[i] - p).norm());
          }
        }
      }
      // Samples in rings beyond r are at least r cells away.
      if (best <= static_cast<double>(r) * cell_) break;
    }
    return best;
  }

 private:
  std::array<std::int64_t, 3> cellOf(const Vec3& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / cell_)),
            static_cast<std::int64_t>(std::floor(p.y() / cell_)),
            static_cast<std::int64_t>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    // 21 bits per axis: far more cells than a probe grid ever spans.
    constexpr std::uint64_t kMask = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(c[0]) & kMask) |
           ((static_cast<std::uint64_t>(c[1]) & kMask) << 21) |
           ((static_cast<std::uint64_t>(c[2]) & kMask) << 42);
  }

  const PointsSoA& points_;
  double cell_;
  std::array<std::int64_t, 3> lo_ = {kInt64Max, kInt64Max, kInt64Max};
  std::array<std::int64_t, 3> hi_ = {-kInt64Max, -kInt64Max, -kInt64Max};
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

/// ρ estimated as the largest nearest-sample distance over a fine lattice of probes on every
/// fan triangle (corners and edges included).
double estimateCoveringRadius(const std::vector<Triangle>& tris, double total_area,
                              const PointsSoA& samples) {
  const double sample_spacing = std::sqrt(total_area / static_cast<double>(samples.size()));
  double probe_spacing = sample_spacing / kProbesPerSpacing;
  auto latticeDivisions = [&](const Triangle& t) {
    const double longest = std::max({(t.b - t.a).norm(), (t.c - t.b).norm(), (t.a - t.c).norm()});
    return std::max(1.0, std::ceil(longest / probe_spacing));
  };
  double probes = 0.0;
  for (const Triangle& t : tris) {
    const double m = latticeDivisions(t);
    probes += 0.5 * (m + 1.0) * (m + 2.0);
  }
  if (probes > kMaxProbes) probe_spacing *= std::sqrt(probes / kMaxProbes);

  const GridHash grid(samples, sample_spacing);
  double rho = 0.0;
  for (const Triangle& t : tris) {
    const int m = static_cast<int>(latticeDivisions(t));
    for (int i = 0; i <= m; ++i) {
      for (int j = 0; i + j <= m; ++j) {
        const Vec3 p = t.a + (static_cast<double>(i) / m) * (t.b - t.a) +
                       (static_cast<double>(j) / m) * (t.c - t.a);
        rho = std::max(rho, grid.nearestDistance(p));
      }
    }
  }
  return rho;
}

SurfaceSamples sampleUniform(const CleanMesh& mesh, std::size_t count, std::uint64_t seed) {
  const std::vector<Triangle> tris = fanTriangles(mesh);
  std::vector<double> cumulative;
  cumulative.reserve(tris.size());
  double total = 0.0;
  for (const Triangle& t : tris) {
    total += triangleArea(t.a, t.b, t.c);
    cumulative.push_back(total);
  }

  SurfaceSamples out;
  out.points.reserve(count);
  std::mt19937_64 rng(seed);
  for (std::size_t s = 0; s < count; ++s) {
    const double pick = uniform01(rng) * total;
    const std::size_t k = std::min<std::size_t>(
        tris.size() - 1,
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) -
                                 cumulative.begin()));
    // Square-root warp: uniform by area inside the triangle.
    const double r1 = std::sqrt(uniform01(rng));
    const double r2 = uniform01(rng);
    const Triangle& t = tris[k];
    out.points.push_back((1.0 - r1) * t.a + r1 * (1.0 - r2) * t.b + r1 * r2 * t.c);
  }
  out.covering_radius = estimateCoveringRadius(tris, total, out.points);
  out.covering_radius_is_bound = false;
  return out;
}

}  // namespace

SurfaceSamples sampleSurface(const PolygonMesh& mesh, const SamplingOptions& options,
                             const std::string& what) {
  if (options.method == SamplingOptions::Method::kUniformArea) {
    if (options.count == 0) fail(what, "uniform sampling needs count >= 1");
    if (static_cast<double>(options.count) > kMaxPoints) {
      fail(what, "uniform sampling count " + std::to_string(options.count) +
                     " is above the limit of " + std::to_string(kMaxScenePoints) + " points");
    }
    return sampleUniform(prepare(mesh, what), options.count, options.seed);
  }

  if (std::isnan(options.spacing) || options.spacing < 0.0) {
    fail(what, "sampling spacing must be > 0 (or 0 to use subdivisions)");
  }
  if (options.spacing == 0.0 && options.subdivisions < 1) {
    fail(what, "subdivisions must be >= 1, got " + std::to_string(options.subdivisions));
  }
  const CleanMesh clean = prepare(mesh, what);
  double n = options.subdivisions;
  if (options.spacing > 0.0) n = std::max(1.0, std::ceil(longestSegment(clean) / options.spacing));
  // Each face (a quad, or k - 2 fan triangles) owns at most (n + 1)^2 points per triangle.
  double estimate = 0.0;
  for (const std::vector<int>& face : clean.faces) {
    estimate +=
        static_cast<double>(std::max<std::size_t>(1, face.size() - 2)) * (n + 1.0) * (n + 1.0);
  }
  if (!(estimate <= kMaxPoints)) {
    char count[64];
    std::snprintf(count, sizeof count, "n = %.6g would give about %.3g points", n, estimate);
    fail(what, std::string("subdivision ") + count + ", above the limit of " +
                   std::to_string(kMaxScenePoints));
  }
  return subdivide(clean, static_cast<int>(n), what);
}

}  // namespace manipcd
