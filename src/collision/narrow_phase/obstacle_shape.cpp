#include "collision/narrow_phase/obstacle_shape.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "manipcd/core/error.h"
#include "manipcd/geometry/obb.h"

namespace manipcd::narrow {

BoxTree::BoxTree(const raw::BoxW<double>& frame, const std::vector<double>& corners, int per_item,
                 int leaf_size, double slack)
    : frame_(frame), slack_(slack) {
  const std::size_t n = corners.size() / (3 * static_cast<std::size_t>(per_item));
  std::vector<double> lo(3 * n), hi(3 * n), centre(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      lo[3 * i + k] = std::numeric_limits<double>::infinity();
      hi[3 * i + k] = -std::numeric_limits<double>::infinity();
    }
    for (int p = 0; p < per_item; ++p) {
      const double* x = &corners[3 * (per_item * i + static_cast<std::size_t>(p))];
      double u[3];
      raw::toBoxFrame(frame_, x[0], x[1], x[2], u);
      for (int k = 0; k < 3; ++k) {
        lo[3 * i + k] = std::min(lo[3 * i + k], u[k]);
        hi[3 * i + k] = std::max(hi[3 * i + k], u[k]);
      }
    }
    for (int k = 0; k < 3; ++k) centre[3 * i + k] = 0.5 * (lo[3 * i + k] + hi[3 * i + k]);
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  if (n > 0) build(0, static_cast<int>(n), lo, hi, centre, leaf_size);
}

int BoxTree::build(int begin, int end, const std::vector<double>& lo,
                   const std::vector<double>& hi, const std::vector<double>& centre,
                   int leaf_size) {
  const int self = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{});
  double cell_lo[3], cell_hi[3];
  for (int k = 0; k < 3; ++k) {
    cell_lo[k] = std::numeric_limits<double>::infinity();
    cell_hi[k] = -std::numeric_limits<double>::infinity();
  }
  for (int i = begin; i < end; ++i)
    for (int k = 0; k < 3; ++k) {
      cell_lo[k] = std::min(cell_lo[k], lo[3 * order_[i] + k]);
      cell_hi[k] = std::max(cell_hi[k], hi[3 * order_[i] + k]);
    }
  for (int k = 0; k < 3; ++k) {
    nodes_[self].lo[k] = cell_lo[k];
    nodes_[self].hi[k] = cell_hi[k];
  }
  if (end - begin <= leaf_size) {
    nodes_[self].first = begin;
    nodes_[self].count = end - begin;
    return self;
  }
  // Median split of the item centres along the longest side of the cell.
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (cell_hi[k] - cell_lo[k] > cell_hi[axis] - cell_lo[axis]) axis = k;
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     const double ca = centre[3 * a + axis], cb = centre[3 * b + axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  build(begin, mid, lo, hi, centre, leaf_size);
  const int right = build(mid, end, lo, hi, centre, leaf_size);
  nodes_[self].first = right;
  nodes_[self].count = -1;
  return self;
}

// Under ThreadSanitizer (clang 14) this function's ifunc resolver is instrumented and runs while
// the program is relocated, before the runtime is up: the test binaries crashed at start-up. So
// TSan builds get the plain function (the scalar code is the reference anyway).
#if defined(__SANITIZE_THREAD__)
#define MANIPCD_MORTON_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define MANIPCD_MORTON_CLONES
#endif
#endif
#ifndef MANIPCD_MORTON_CLONES
#define MANIPCD_MORTON_CLONES __attribute__((target_clones("avx2", "default")))
#endif
// Cell coordinates and their Morton interleave, branch-free so that it vectorises (the AVX2
// clone converts and clamps four points at once). (v - lo) >= 0 as lo is the minimum; the top
// cell also takes v == hi.
MANIPCD_MORTON_CLONES void mortonKeys(
    const double* x, const double* y, const double* z, std::size_t n, const double* lo,
    const double* inv, std::int32_t top, std::uint32_t* key) {
  const double lx = lo[0], ly = lo[1], lz = lo[2], ix = inv[0], iy = inv[1], iz = inv[2];
  const auto spread = [](std::uint32_t v) {  // bit k to bit 3k, for 6 bits
    v = (v | (v << 8)) & 0x0000F00Fu;
    v = (v | (v << 4)) & 0x000C30C3u;
    v = (v | (v << 2)) & 0x00249249u;
    return v;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint32_t>(std::min(static_cast<std::int32_t>((x[i] - lx) * ix), top));
    const auto cy = static_cast<std::uint32_t>(std::min(static_cast<std::int32_t>((y[i] - ly) * iy), top));
    const auto cz = static_cast<std::uint32_t>(std::min(static_cast<std::int32_t>((z[i] - lz) * iz), top));
    key[i] = spread(cx) | (spread(cy) << 1) | (spread(cz) << 2);
  }
}

namespace {

// The grid of buildPointGrid: 2^bits cells an axis over [lo, hi], and the scale from a
// coordinate to its cell.
struct PointGrid {
  int bits = 1;
  double inv[3] = {0.0, 0.0, 0.0};  // cells per metre along each axis
  std::int32_t cells() const { return 1 << bits; }
};

PointGrid pointGrid(std::size_t n, const double lo[3], const double hi[3]) {
  PointGrid g;
  // About four points a cell for a solid, more on a scanned surface; 2^5 cells an axis at most
  // keep the histogram (128 KiB) in cache: with 2^6 the rebuild of 300,000 points took longer.
  while (g.bits < 5 && (std::size_t{1} << (3 * g.bits)) < n / 4) ++g.bits;
  for (int k = 0; k < 3; ++k) {
    const double extent = hi[k] - lo[k];
    g.inv[k] = extent > 0.0 ? g.cells() / extent : 0.0;
    // A subnormal extent would give an infinite scale and NaN cells; one cell along k instead.
    // Otherwise (v - lo) * inv lies in [0, cells (1 + 1e-15)], safe to convert.
    if (!std::isfinite(g.inv[k])) g.inv[k] = 0.0;
  }
  return g;
}

// hist[k + 1] = the points in cell k, counted by runs of equal keys: a raster frame's neighbours
// share a cell (about 15 in a row for the bench's table top), and ++hist[key[i]] on one cell
// waits on the previous increment's store. Returns the number of runs. (A branch-free pass
// recording the runs' starts instead was slower on the build VM: 2.9 against 2.1 ms shuffled.)
std::size_t cellHistogram(const std::uint32_t* key, std::size_t n, std::uint32_t* hist) {
  std::size_t runs = 1;
  std::uint32_t prev = key[0], len = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (key[i] != prev) {
      hist[prev + 1] += len;
      prev = key[i];
      len = 0;
      ++runs;
    }
    ++len;
  }
  hist[prev + 1] += len;
  return runs;
}

// The stable counting sort by cell, moving whole runs of equal keys: each run is one block copy
// into its cell's next free slots (at[k] on entry: the first free one), so no permutation is
// written and read back. Puts every point exactly where sortByPermutation puts it.
void sortByRuns(const double* x, const double* y, const double* z, std::size_t n,
                const std::uint32_t* key, std::uint32_t* at, std::int32_t* orig, double* sx,
                double* sy, double* sz) {
  for (std::size_t b = 0; b < n;) {
    const std::uint32_t k = key[b];
    std::size_t e = b + 1;
    while (e < n && key[e] == k) ++e;
    std::size_t d = at[k];
    at[k] += static_cast<std::uint32_t>(e - b);
    for (std::size_t i = b; i < e; ++i, ++d) {
      sx[d] = x[i];
      sy[d] = y[i];
      sz[d] = z[i];
      orig[d] = static_cast<std::int32_t>(i);
    }
    b = e;
  }
}

// The same sort for scattered input (runs of one or two): the permutation first (one small write
// a point), then the coordinates gathered in order; scattering all four arrays at once kept four
// times as many write streams open.
void sortByPermutation(const double* x, const double* y, const double* z, std::size_t n,
                       const std::uint32_t* key, std::uint32_t* at, std::int32_t* orig,
                       double* sx, double* sy, double* sz) {
  for (std::size_t i = 0; i < n; ++i) orig[at[key[i]]++] = static_cast<std::int32_t>(i);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = static_cast<std::size_t>(orig[j]);
    sx[j] = x[i];
    sy[j] = y[i];
    sz[j] = z[i];
  }
}

// The counting sort of the points by Morton cell: orig[j] is the input index of sorted point j,
// whose coordinates go to sx, sy, sz. Ties keep the input order. n > 0.
void sortByCell(const double* x, const double* y, const double* z, std::size_t n,
                const double lo[3], const PointGrid& g, PointGridScratch& scratch,
                std::vector<std::int32_t>& orig, double* sx, double* sy, double* sz,
                PointSortPath path) {
  std::vector<std::uint32_t>& hist = scratch.hist;
  scratch.keys.resize(n);
  hist.assign((std::size_t{1} << (3 * g.bits)) + 1, 0u);
  std::uint32_t* key = scratch.keys.data();
  mortonKeys(x, y, z, n, lo, g.inv, g.cells() - 1, key);
  const std::size_t runs = cellHistogram(key, n, hist.data());
  for (std::size_t c = 1; c < hist.size(); ++c) hist[c] += hist[c - 1];
  // Runs of four points or more on average: block copies beat the permutation's two passes.
  const bool by_runs = path == PointSortPath::kAuto ? 4 * runs <= n : path == PointSortPath::kRuns;
  if (by_runs)
    sortByRuns(x, y, z, n, key, hist.data(), orig.data(), sx, sy, sz);
  else
    sortByPermutation(x, y, z, n, key, hist.data(), orig.data(), sx, sy, sz);
}

// The range of v[b, e) - c (e > b): x - c exactly as toBoxFrame computes it for the identity
// axes, in lanes of V and two chains (a running minimum waits on the one before). Written once for
// the SSE2 and AVX2 widths: min and max do not depend on the order, so both give the same bounds.
// Inlined into each caller, so that the vectors never cross a call (their ABI differs by target).
template <typename V>
[[gnu::always_inline]] inline void rangeAboutLanes(const double* v, std::size_t b, std::size_t e, double c,
                                                   double& lo, double& hi) {
  constexpr std::size_t kW = sizeof(V) / sizeof(double);
  const V cc = c - V{};  // c in every lane (c - 0 is c, -0 included)
  V lo0 = (v[b] - c) - V{}, hi0 = lo0, lo1 = lo0, hi1 = lo0;
  std::size_t i = b;
  for (; i + 2 * kW <= e; i += 2 * kW) {
    V u0, u1;
    std::memcpy(&u0, v + i, sizeof(V));
    std::memcpy(&u1, v + i + kW, sizeof(V));
    u0 -= cc;
    u1 -= cc;
    lo0 = u0 < lo0 ? u0 : lo0;
    hi0 = u0 > hi0 ? u0 : hi0;
    lo1 = u1 < lo1 ? u1 : lo1;
    hi1 = u1 > hi1 ? u1 : hi1;
  }
  double mn = lo0[0], mx = hi0[0];
  for (std::size_t k = 0; k < kW; ++k) {
    mn = std::min({mn, lo0[k], lo1[k]});
    mx = std::max({mx, hi0[k], hi1[k]});
  }
  for (; i < e; ++i) {
    const double u = v[i] - c;
    mn = std::min(mn, u);
    mx = std::max(mx, u);
  }
  lo = mn;
  hi = mx;
}

using V2 = double __attribute__((vector_size(16)));
using V4 = double __attribute__((vector_size(32)));

void rangeAbout(const double* v, std::size_t b, std::size_t e, double c, double& lo, double& hi) {
  rangeAboutLanes<V2>(v, b, e, c, lo, hi);
}

// Four lanes wide, for the leaves of the rebuild that updatePointCloud times.
__attribute__((target("avx2"))) void rangeAboutAvx2(const double* v, std::size_t b, std::size_t e,
                                                    double c, double& lo, double& hi) {
  rangeAboutLanes<V4>(v, b, e, c, lo, hi);
}

const bool kRangeAvx2 = __builtin_cpu_supports("avx2");

}  // namespace

void BoxTree::buildPointGrid(const double* x, const double* y, const double* z, std::size_t n,
                             const double lo[3], const double hi[3], int leaf_size, double slack,
                             std::vector<double>& sx, std::vector<double>& sy,
                             std::vector<double>& sz, std::vector<std::int32_t>& orig,
                             PointGridScratch& scratch, PointSortPath path) {
  frame_ = raw::BoxW<double>{};
  for (int k = 0; k < 3; ++k) {
    frame_.c[k] = n > 0 ? 0.5 * (lo[k] + hi[k]) : 0.0;
    frame_.axis[k][k] = 1.0;
  }
  slack_ = slack;
  nodes_.clear();
  order_.clear();
  sx.resize(n);
  sy.resize(n);
  sz.resize(n);
  orig.resize(n);
  if (n == 0) return;
  sortByCell(x, y, z, n, lo, pointGrid(n, lo, hi), scratch, orig, sx.data(), sy.data(), sz.data(),
             path);
  // Leaves: consecutive runs in Morton order, cells in the frame.
  const std::size_t num_leaves = (n + static_cast<std::size_t>(leaf_size) - 1) / leaf_size;
  thread_local std::vector<Node> leaves;
  leaves.resize(num_leaves);
  const double* s3[3] = {sx.data(), sy.data(), sz.data()};
  const auto range = kRangeAvx2 ? rangeAboutAvx2 : rangeAbout;
  for (std::size_t l = 0; l < num_leaves; ++l) {
    const std::size_t b = l * static_cast<std::size_t>(leaf_size);
    const std::size_t e = std::min(n, b + static_cast<std::size_t>(leaf_size));
    Node& node = leaves[l];
    for (int k = 0; k < 3; ++k) range(s3[k], b, e, frame_.c[k], node.lo[k], node.hi[k]);
    node.first = static_cast<int>(b);
    node.count = static_cast<int>(e - b);
  }
  nodes_.reserve(2 * num_leaves);
  buildOverLeaves(leaves, 0, static_cast<int>(num_leaves));
}

int BoxTree::buildOverLeaves(const std::vector<Node>& leaves, int l, int r) {
  const int self = static_cast<int>(nodes_.size());
  if (r - l == 1) {
    nodes_.push_back(leaves[static_cast<std::size_t>(l)]);
    return self;
  }
  nodes_.push_back(Node{});
  const int mid = l + (r - l) / 2;
  buildOverLeaves(leaves, l, mid);
  const int right = buildOverLeaves(leaves, mid, r);
  Node& n = nodes_[static_cast<std::size_t>(self)];
  const Node& a = nodes_[static_cast<std::size_t>(self + 1)];
  const Node& b = nodes_[static_cast<std::size_t>(right)];
  for (int k = 0; k < 3; ++k) {
    n.lo[k] = std::min(a.lo[k], b.lo[k]);
    n.hi[k] = std::max(a.hi[k], b.hi[k]);
  }
  n.first = right;
  n.count = -1;
  return self;
}

namespace {

// Directions equal up to sign and length within ~1e-14 rad are one axis: dropping the twin can
// change a separation by about 1e-14 of the coordinates, far inside the SAT tolerance.
void addUniqueAxis(std::vector<Vec3>& axes, const Vec3& d) {
  const double n = d.norm();
  if (!(n > 0.0)) return;
  const Vec3 u = d / n;
  for (const Vec3& a : axes)
    if (a.cross(u).norm() <= 1e-14) return;
  axes.push_back(u);
}

// A polyhedron with 6 planes in three antiparallel, mutually orthogonal pairs whose vertices are
// the box's corners is a box.
bool asBox(const Polyhedron& P, raw::BoxW<double>* box) {
  if (P.A.rows() != 6 || P.vertices.size() != 8) return false;
  std::vector<int> used(6, 0);
  int k = 0;
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 6 && k < 3; ++i) {
    if (used[i]) continue;
    const Vec3 a = P.A.row(i).transpose();
    int twin = -1;
    for (int j = i + 1; j < 6; ++j)
      if (!used[j] && (a + P.A.row(j).transpose()).norm() <= 1e-12) twin = j;
    if (twin < 0) return false;
    used[i] = used[twin] = 1;
    for (int m = 0; m < k; ++m) {
      const Vec3 prev(box->axis[m][0], box->axis[m][1], box->axis[m][2]);
      if (std::fabs(prev.dot(a)) > 1e-12) return false;
    }
    for (int j = 0; j < 3; ++j) box->axis[k][j] = a[j];
    box->h[k] = 0.5 * (P.b[i] + P.b[twin]);
    c += 0.5 * (P.b[i] - P.b[twin]) * a;
    ++k;
  }
  if (k != 3) return false;
  for (int j = 0; j < 3; ++j) box->c[j] = c[j];
  for (const Vec3& v : P.vertices)
    for (int m = 0; m < 3; ++m) {
      const double u = box->axis[m][0] * (v.x() - c.x()) + box->axis[m][1] * (v.y() - c.y()) +
                       box->axis[m][2] * (v.z() - c.z());
      if (std::fabs(std::fabs(u) - box->h[m]) > 1e-9 * (1.0 + box->h[m])) return false;
    }
  return true;
}

// Edge directions of a convex polytope: on each face, its vertices sorted by angle around the
// face centroid; consecutive ones span the face's edges.
std::vector<Vec3> edgeDirections(const Polyhedron& P) {
  std::vector<Vec3> dirs;
  double size = 0.0;
  for (const Vec3& v : P.vertices) size = std::max(size, v.cwiseAbs().maxCoeff());
  const double on_face = 1e-9 * (1.0 + size);
  for (Eigen::Index f = 0; f < P.A.rows(); ++f) {
    const Vec3 n = P.A.row(f).transpose();
    std::vector<Vec3> on;
    for (const Vec3& v : P.vertices)
      if (std::fabs(n.dot(v) - P.b[f]) <= on_face) on.push_back(v);
    if (on.size() < 2) continue;
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& v : on) centroid += v;
    centroid /= static_cast<double>(on.size());
    const Vec3 e1 = (std::fabs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    const Vec3 e2 = n.cross(e1);
    std::sort(on.begin(), on.end(), [&](const Vec3& a, const Vec3& b) {
      return std::atan2((a - centroid).dot(e2), (a - centroid).dot(e1)) <
             std::atan2((b - centroid).dot(e2), (b - centroid).dot(e1));
    });
    for (std::size_t i = 0; i < on.size(); ++i)
      addUniqueAxis(dirs, on[(i + 1) % on.size()] - on[i]);
  }
  return dirs;
}

void storeAxes(const std::vector<Vec3>& axes, std::vector<double>& x, std::vector<double>& y,
               std::vector<double>& z) {
  for (const Vec3& a : axes) {
    x.push_back(a.x());
    y.push_back(a.y());
    z.push_back(a.z());
  }
}

// True when every undirected edge is used by exactly two triangles, once in each direction.
bool isClosed(const std::vector<std::array<int, 3>>& tris) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, count] : directed) {
    if (count != 1) return false;
    const auto back = directed.find({e.second, e.first});
    if (back == directed.end() || back->second != 1) return false;
  }
  return !tris.empty();
}

// An orthonormal frame for the triangle tree: the solid's fitted bound when it can be fitted.
raw::BoxW<double> treeFrame(const std::vector<Vec3>& points, const std::string& name) {
  raw::BoxW<double> f{};
  Obb obb;
  try {
    if (points.size() >= 4) obb = fitEnclosingObb(points, "obstacle '" + name + "'").obb;
  } catch (const std::exception&) {
    obb = Obb{};  // flat: axis-aligned cells
  }
  const Mat3 R = obb.X_FB.linear();
  const Vec3 c = obb.X_FB.translation();
  for (int k = 0; k < 3; ++k) {
    f.c[k] = c[k];
    for (int j = 0; j < 3; ++j) f.axis[k][j] = R(j, k);
  }
  return f;
}

}  // namespace

ObstacleShape makeObstacleShape(const std::string& name, const Polyhedron& solid_F,
                                const PolygonMesh& surface_F, bool convex) {
  ObstacleShape s;
  s.name = name;
  s.solid = solid_F;
  double scale = 0.0;
  for (const Vec3& v : solid_F.vertices) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  for (const Vec3& v : surface_F.vertices) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  s.scale = std::max(1.0, scale);
  if (solid_F.A.rows() == 0 && surface_F.faces.empty()) {
    s.kind = ObstacleShape::Kind::kPoints;
    return s;
  }
  if (convex) {
    s.kind = asBox(solid_F, &s.box) ? ObstacleShape::Kind::kBox : ObstacleShape::Kind::kConvex;
    for (const Vec3& v : solid_F.vertices) {
      s.vx.push_back(v.x());
      s.vy.push_back(v.y());
      s.vz.push_back(v.z());
    }
    std::vector<Vec3> faces;
    for (Eigen::Index f = 0; f < solid_F.A.rows(); ++f)
      addUniqueAxis(faces, solid_F.A.row(f).transpose());
    storeAxes(faces, s.fx, s.fy, s.fz);
    storeAxes(edgeDirections(solid_F), s.ex, s.ey, s.ez);
    return s;
  }
  s.kind = ObstacleShape::Kind::kMesh;
  // Polygons become fans of triangles over their own vertex indices (kept for the closed test).
  std::vector<std::array<int, 3>> tris;
  for (const std::vector<int>& face : surface_F.faces)
    for (std::size_t k = 1; k + 1 < face.size(); ++k) tris.push_back({face[0], face[k], face[k + 1]});
  if (tris.empty()) fail("obstacle '" + name + "'", "mesh has no triangles");
  s.closed = isClosed(tris);
  std::vector<double> corners;
  corners.reserve(9 * tris.size());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = surface_F.vertices[static_cast<std::size_t>(t[k])];
      corners.insert(corners.end(), {v.x(), v.y(), v.z()});
    }
  s.tri_tree = BoxTree(treeFrame(surface_F.vertices, name), corners, 3, 4, 1e-9 + 1e-12 * s.scale);
  s.triangles.reserve(corners.size());
  for (int i : s.tri_tree.order())
    s.triangles.insert(s.triangles.end(), corners.begin() + 9 * i, corners.begin() + 9 * i + 9);
  return s;
}

ObstacleShape makeObstacleShape(const Obstacle& o) {
  if (o.cloud_radius) {
    ObstacleShape s;
    s.name = o.name;
    s.kind = ObstacleShape::Kind::kPoints;
    s.point_radius = *o.cloud_radius;
    return s;
  }
  return makeObstacleShape(o.name, o.polyhedron_W, o.surface_W, o.convex);
}

bool ObstacleShape::containsPoint(const Vec3& p) const {
  if (kind == Kind::kPoints) return false;
  if (kind != Kind::kMesh) return solid.maxSlack(p) <= 0.0;
  if (!closed) return false;
  // Generalised winding number: the solid angles of the triangles seen from p, summed (Van
  // Oosterom and Strackee). It is +-1 inside a closed oriented surface and 0 outside, and
  // degrades gracefully near the surface, where the triangle tests have already decided.
  double omega = 0.0;
  for (std::size_t t = 0; t + 8 < triangles.size(); t += 9) {
    const Vec3 a = Vec3(triangles[t], triangles[t + 1], triangles[t + 2]) - p;
    const Vec3 b = Vec3(triangles[t + 3], triangles[t + 4], triangles[t + 5]) - p;
    const Vec3 c = Vec3(triangles[t + 6], triangles[t + 7], triangles[t + 8]) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    omega += 2.0 * std::atan2(num, den);
  }
  return std::fabs(omega) > 2.0 * M_PI;
}

}  // namespace manipcd::narrow
