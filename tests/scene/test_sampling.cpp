// Surface sampling: exact point counts, samples on the surface, covering radius as a true bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/scene/scene.h"
#include "util/random_geometry.h"

namespace manipcd {
namespace {

PolygonMesh boxMesh(const Vec3& size) {
  PolygonMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.push_back(0.5 * Vec3((i & 1) ? size.x() : -size.x(),
                                       (i & 2) ? size.y() : -size.y(),
                                       (i & 4) ? size.z() : -size.z()));
  }
  mesh.faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  return mesh;
}

PolygonMesh octahedronMesh(double r) {
  PolygonMesh mesh;
  mesh.vertices = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  for (int sx = 0; sx < 2; ++sx) {
    for (int sy = 0; sy < 2; ++sy) {
      for (int sz = 0; sz < 2; ++sz) {
        std::vector<int> face = {sx, 2 + sy, 4 + sz};
        // An odd number of negative axes mirrors the triangle: flip it to stay counter-clockwise.
        if ((sx + sy + sz) % 2 == 1) std::swap(face[1], face[2]);
        mesh.faces.push_back(face);
      }
    }
  }
  return mesh;
}

/// A prism over a regular k-gon: two k-gon caps (fan-triangulated by the sampler) and k quads.
PolygonMesh prismMesh(int k, double radius, double height) {
  PolygonMesh mesh;
  for (int level = 0; level < 2; ++level) {
    for (int i = 0; i < k; ++i) {
      const double angle = 2.0 * std::numbers::pi * i / k;
      mesh.vertices.push_back({radius * std::cos(angle), radius * std::sin(angle), level * height});
    }
  }
  std::vector<int> bottom, top;
  for (int i = 0; i < k; ++i) {
    bottom.push_back(k - 1 - i);
    top.push_back(k + i);
    mesh.faces.push_back({i, (i + 1) % k, k + (i + 1) % k, k + i});
  }
  mesh.faces.push_back(bottom);
  mesh.faces.push_back(top);
  return mesh;
}

PolygonMesh singleFace(std::vector<Vec3> vertices) {
  PolygonMesh mesh;
  mesh.vertices = std::move(vertices);
  std::vector<int> face;
  for (int i = 0; i < static_cast<int>(mesh.vertices.size()); ++i) face.push_back(i);
  mesh.faces = {face};
  return mesh;
}

SamplingOptions subdivisions(int n) {
  SamplingOptions options;
  options.subdivisions = n;
  return options;
}

// Ericson, Real-Time Collision Detection, 5.1.5.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double distanceToSurface(const PolygonMesh& mesh, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const std::vector<int>& face : mesh.faces) {
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      const Vec3 q = closestPointOnTriangle(p, mesh.vertices[face[0]], mesh.vertices[face[i]],
                                            mesh.vertices[face[i + 1]]);
      best = std::min(best, (q - p).norm());
    }
  }
  return best;
}

/// Uniform random points on the surface (the test's own sampler, independent of the library's).
std::vector<Vec3> randomSurfacePoints(const PolygonMesh& mesh, int count, test::Random& rng) {
  std::vector<std::array<Vec3, 3>> tris;
  std::vector<double> cumulative;
  double total = 0.0;
  for (const std::vector<int>& face : mesh.faces) {
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      tris.push_back({mesh.vertices[face[0]], mesh.vertices[face[i]], mesh.vertices[face[i + 1]]});
      total +=
          0.5 * (tris.back()[1] - tris.back()[0]).cross(tris.back()[2] - tris.back()[0]).norm();
      cumulative.push_back(total);
    }
  }
  std::vector<Vec3> out;
  for (int s = 0; s < count; ++s) {
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), rng.uniform(0, total));
    const auto& t = tris[std::min<std::size_t>(it - cumulative.begin(), tris.size() - 1)];
    double u = rng.uniform(0, 1), v = rng.uniform(0, 1);
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    out.push_back(t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]));
  }
  return out;
}

double nearestSampleDistance(const PointsSoA& samples, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < samples.size(); ++i) best = std::min(best, (samples[i] - p).norm());
  return best;
}

std::size_t countDistinct(const PointsSoA& points) {
  std::set<std::tuple<double, double, double>> distinct;
  for (std::size_t i = 0; i < points.size(); ++i) {
    distinct.insert({points.x[i], points.y[i], points.z[i]});
  }
  return distinct.size();
}

double minPairDistance(const PointsSoA& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      best = std::min(best, (points[i] - points[j]).norm());
    }
  }
  return best;
}

void expectThrowsNaming(const PolygonMesh& mesh, const SamplingOptions& options) {
  try {
    sampleSurface(mesh, options, "obstacle 'probe'");
    ADD_FAILURE() << "expected manipcd::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 'probe'"), std::string::npos) << e.what();
  }
}

TEST(PolygonMesh, AreaAndTransform) {
  const PolygonMesh box = boxMesh({0.1, 0.2, 0.3});
  EXPECT_NEAR(box.area(), 2 * (0.1 * 0.2 + 0.2 * 0.3 + 0.1 * 0.3), 1e-15);
  EXPECT_NEAR(prismMesh(6, 1.0, 0.0).area(), 2 * 1.5 * std::sqrt(3.0), 1e-12);
  test::Random rng(test::testSeed());
  const Iso3 X_WF = rng.pose(1.0);
  const PolygonMesh moved = box.transformed(X_WF);
  EXPECT_NEAR(moved.area(), box.area(), 1e-14);
  ASSERT_EQ(moved.faces, box.faces);
  for (std::size_t i = 0; i < box.vertices.size(); ++i) {
    EXPECT_LT((moved.vertices[i] - X_WF * box.vertices[i]).norm(), 1e-15);
  }
}

TEST(Subdivision, BoxWithTenSegmentsGives602Points) {
  const SurfaceSamples s = sampleSurface(boxMesh({0.3, 0.2, 0.15}), subdivisions(10), "box");
  EXPECT_EQ(s.points.size(), 602u);  // 11^3 - 9^3, the paper's count per box
  EXPECT_EQ(countDistinct(s.points), 602u);
  EXPECT_GT(minPairDistance(s.points), 0.015 - 1e-12);
  EXPECT_TRUE(s.covering_radius_is_bound);
}

TEST(Subdivision, ClosedPolyhedraFollowEulerCount) {
  // With every edge cut into n and fan/grid faces, a closed polyhedron with V vertices gets
  // (V - 2) n^2 + 2 points whatever its faces are.
  for (int n = 1; n <= 12; ++n) {
    EXPECT_EQ(sampleSurface(boxMesh({1, 2, 3}), subdivisions(n), "box").points.size(),
              static_cast<std::size_t>(6 * n * n + 2));
    EXPECT_EQ(sampleSurface(octahedronMesh(0.2), subdivisions(n), "oct").points.size(),
              static_cast<std::size_t>(4 * n * n + 2));
    const SurfaceSamples hex = sampleSurface(prismMesh(6, 0.1, 0.2), subdivisions(n), "hex");
    EXPECT_EQ(hex.points.size(), static_cast<std::size_t>(10 * n * n + 2));
    EXPECT_EQ(countDistinct(hex.points), hex.points.size());
  }
  EXPECT_EQ(sampleSurface(octahedronMesh(0.2), subdivisions(10), "oct").points.size(), 402u);
}

TEST(Subdivision, TriangleLatticeCount) {
  const PolygonMesh tri = singleFace({{0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}});
  const PolygonMesh pentagon =
      singleFace({{0, 0, 0}, {1, 0, 0}, {1.3, 0.7, 0}, {0.5, 1.2, 0}, {-0.3, 0.6, 0}});
  for (int n = 1; n <= 15; ++n) {
    EXPECT_EQ(sampleSurface(tri, subdivisions(n), "tri").points.size(),
              static_cast<std::size_t>((n + 1) * (n + 2) / 2));
    // Three fan triangles sharing two diagonals.
    EXPECT_EQ(sampleSurface(pentagon, subdivisions(n), "pentagon").points.size(),
              static_cast<std::size_t>(3 * (n + 1) * (n + 2) / 2 - 2 * (n + 1)));
  }
}

TEST(Subdivision, WeldsDuplicatedVerticesOfTriangleSoup) {
  // An STL-like octahedron: every triangle has its own three vertex copies.
  const PolygonMesh shared = octahedronMesh(0.2);
  PolygonMesh soup;
  for (const std::vector<int>& face : shared.faces) {
    std::vector<int> own;
    for (int v : face) {
      own.push_back(static_cast<int>(soup.vertices.size()));
      soup.vertices.push_back(shared.vertices[v]);
    }
    soup.faces.push_back(own);
  }
  EXPECT_EQ(sampleSurface(soup, subdivisions(10), "soup").points.size(), 402u);
}

TEST(Subdivision, SpacingChoosesSegmentCount) {
  SamplingOptions options;
  options.spacing = 0.031;  // ceil(0.3 / 0.031) = 10
  EXPECT_EQ(sampleSurface(boxMesh({0.3, 0.2, 0.15}), options, "box").points.size(), 602u);
  options.spacing = 0.3;
  EXPECT_EQ(sampleSurface(boxMesh({0.3, 0.2, 0.15}), options, "box").points.size(), 8u);
}

TEST(Subdivision, SamplesLieOnTheSurface) {
  test::Random rng(test::testSeed());
  for (int trial = 0; trial < 5; ++trial) {
    const Iso3 X_WF = rng.pose(1.0);
    for (const PolygonMesh& local :
         {boxMesh(rng.vec3(0.05, 0.4)), octahedronMesh(rng.uniform(0.05, 0.3)),
          prismMesh(rng.uniformInt(3, 9), rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.3))}) {
      const PolygonMesh mesh = local.transformed(X_WF);
      const SurfaceSamples s = sampleSurface(mesh, subdivisions(rng.uniformInt(1, 12)), "mesh");
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        ASSERT_LE(distanceToSurface(mesh, s.points[i]), 1e-12) << "sample " << i;
      }
    }
  }
}

TEST(Subdivision, CoveringRadiusBoundsRandomProbes) {
  test::Random rng(test::testSeed());
  std::vector<PolygonMesh> meshes = {
      boxMesh({0.3, 0.05, 0.17}),
      octahedronMesh(0.2),
      prismMesh(5, 0.15, 0.07),
      prismMesh(3, 0.2, 0.3),
      // Obtuse triangle: the circumcentres of its cells lie outside them.
      singleFace({{0, 0, 0}, {1, 0, 0}, {0.9, 0.1, 0}}),
      // A planar convex quad that is no parallelogram: a true bilinear grid.
      singleFace({{0, 0, 0}, {1, 0, 0}, {0.8, 0.6, 0}, {0.1, 0.9, 0}}),
  };
  for (const PolygonMesh& local : meshes) {
    const PolygonMesh mesh = local.transformed(rng.pose(0.5));
    const int n = rng.uniformInt(2, 9);
    const SurfaceSamples s = sampleSurface(mesh, subdivisions(n), "mesh");
    ASSERT_TRUE(s.covering_radius_is_bound);
    ASSERT_GT(s.covering_radius, 0.0);
    double worst = 0.0;
    for (const Vec3& p : randomSurfacePoints(mesh, 4000, rng)) {
      worst = std::max(worst, nearestSampleDistance(s.points, p));
    }
    EXPECT_LE(worst, s.covering_radius) << "n = " << n;
    // Not wildly loose: random probes get within a factor 2 of the bound.
    EXPECT_GT(worst, 0.5 * s.covering_radius) << "n = " << n;
  }
}

TEST(Subdivision, CoveringRadiusIsHalfTheCellDiagonalOnASquareGrid) {
  const PolygonMesh square = singleFace({{0, 0, 0}, {0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}});
  for (int n : {1, 4, 10}) {
    const SurfaceSamples s = sampleSurface(square, subdivisions(n), "square");
    const double half_diagonal = 0.2 / n * std::sqrt(2.0) / 2.0;
    EXPECT_NEAR(s.covering_radius, half_diagonal, 1e-12);
    // The cell centre attains it.
    EXPECT_NEAR(nearestSampleDistance(s.points, {0.1 / n, 0.1 / n, 0}), half_diagonal, 1e-12);
  }
  // An equilateral triangle's lattice cells: the circumradius h / sqrt(3).
  const PolygonMesh tri = singleFace({{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(0.75), 0}});
  EXPECT_NEAR(sampleSurface(tri, subdivisions(5), "tri").covering_radius, 0.2 / std::sqrt(3.0),
              1e-12);
}

TEST(UniformArea, CountOnSurfaceAndSeeded) {
  test::Random rng(test::testSeed());
  const PolygonMesh mesh = prismMesh(5, 0.15, 0.1).transformed(rng.pose(1.0));
  SamplingOptions options;
  options.method = SamplingOptions::Method::kUniformArea;
  options.count = 777;
  options.seed = 42;
  const SurfaceSamples a = sampleSurface(mesh, options, "uniform");
  ASSERT_EQ(a.points.size(), 777u);
  EXPECT_FALSE(a.covering_radius_is_bound);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_LE(distanceToSurface(mesh, a.points[i]), 1e-12) << "sample " << i;
  }
  const SurfaceSamples again = sampleSurface(mesh, options, "uniform");
  EXPECT_EQ(again.points.x, a.points.x);
  EXPECT_EQ(again.points.y, a.points.y);
  EXPECT_EQ(again.points.z, a.points.z);
  EXPECT_EQ(again.covering_radius, a.covering_radius);
  options.seed = 43;
  EXPECT_NE(sampleSurface(mesh, options, "uniform").points.x, a.points.x);

  // The estimate comes from probes 4 per sample spacing apart: random probes may exceed it by
  // little more than a probe spacing.
  const double sample_spacing = std::sqrt(mesh.area() / 777.0);
  double worst = 0.0;
  for (const Vec3& p : randomSurfacePoints(mesh, 5000, rng)) {
    worst = std::max(worst, nearestSampleDistance(a.points, p));
  }
  EXPECT_LE(worst, a.covering_radius + 0.5 * sample_spacing);
  EXPECT_GT(a.covering_radius, 0.5 * sample_spacing);
}

TEST(UniformArea, CoversAreaProportionally) {
  // A 1 x 1 x 0.01 slab: the two big faces hold ~98% of the area.
  const PolygonMesh slab = boxMesh({1.0, 1.0, 0.01});
  SamplingOptions options;
  options.method = SamplingOptions::Method::kUniformArea;
  options.count = 20000;
  const SurfaceSamples s = sampleSurface(slab, options, "slab");
  int on_big_faces = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    on_big_faces += std::abs(s.points.z[i]) > 0.004999;
  const double expected = 2.0 / slab.area();
  EXPECT_NEAR(on_big_faces / 20000.0, expected, 0.005);
}

TEST(Sampling, RejectsBadInput) {
  expectThrowsNaming(PolygonMesh{}, subdivisions(10));
  PolygonMesh no_faces = boxMesh({1, 1, 1});
  no_faces.faces.clear();
  expectThrowsNaming(no_faces, subdivisions(10));
  expectThrowsNaming(singleFace({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), subdivisions(10));
  expectThrowsNaming(singleFace({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}), subdivisions(3));
  expectThrowsNaming(boxMesh({1, 1, 1}), subdivisions(0));
  expectThrowsNaming(boxMesh({1, 1, 1}), subdivisions(-3));
  PolygonMesh nan_box = boxMesh({1, 1, 1});
  nan_box.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  expectThrowsNaming(nan_box, subdivisions(10));
  PolygonMesh bad_index = boxMesh({1, 1, 1});
  bad_index.faces[2][1] = 8;
  expectThrowsNaming(bad_index, subdivisions(10));
  SamplingOptions negative_spacing;
  negative_spacing.spacing = -0.01;
  expectThrowsNaming(boxMesh({1, 1, 1}), negative_spacing);
  SamplingOptions uniform;
  uniform.method = SamplingOptions::Method::kUniformArea;
  uniform.count = 0;
  expectThrowsNaming(boxMesh({1, 1, 1}), uniform);
}

}  // namespace
}  // namespace manipcd
