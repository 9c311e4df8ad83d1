#include "sim/referee.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace manipcd::sim {

bool triangleMeetsBox(const Obb& box, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Iso3 X_BF = box.X_FB.inverse();
  std::vector<Vec3> poly = {X_BF * a, X_BF * b, X_BF * c}, next;
  for (int k = 0; k < 3; ++k)
    for (double s : {1.0, -1.0}) {
      next.clear();
      const double h = box.half_extents[k];
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3& p = poly[i];
        const Vec3& q = poly[(i + 1) % poly.size()];
        const double dp = s * p[k] - h, dq = s * q[k] - h;  // <= 0 inside
        if (dp <= 0) next.push_back(p);
        if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) next.push_back(p + (q - p) * (dp / (dp - dq)));
      }
      poly.swap(next);
      if (poly.empty()) return false;
    }
  return true;
}

namespace {

template <class F>
void forEachTriangle(const PolygonMesh& mesh, F&& f) {
  for (const std::vector<int>& face : mesh.faces)
    for (std::size_t k = 2; k < face.size(); ++k)
      if (f(mesh.vertices[face[0]], mesh.vertices[face[k - 1]], mesh.vertices[face[k]])) return;
}

Obb resized(Obb box, double by) {
  box.half_extents = (box.half_extents.array() + by).max(0.0).matrix();
  return box;
}

}  // namespace

bool rayParityInside(const PolygonMesh& mesh, const Vec3& p, const Vec3& dir) {
  int crossings = 0;
  forEachTriangle(mesh, [&](const Vec3& v0, const Vec3& v1, const Vec3& v2) {
    const Vec3 e1 = v1 - v0, e2 = v2 - v0, pv = dir.cross(e2);
    const double det = e1.dot(pv);
    if (std::fabs(det) < 1e-300) return false;
    const Vec3 tv = p - v0;
    const double u = tv.dot(pv) / det;
    const Vec3 qv = tv.cross(e1);
    const double v = dir.dot(qv) / det;
    const double t = e2.dot(qv) / det;
    crossings += (u >= 0 && v >= 0 && u + v <= 1 && t > 0);
    return false;
  });
  return crossings % 2 == 1;
}

bool insideClosedMesh(const PolygonMesh& mesh, const Vec3& p) {
  static const Vec3 kDirs[3] = {Vec3(0.5773502691896258, 0.5776, 0.57710).normalized(),
                                Vec3(-0.3141592653589793, 0.8414709848078965, 0.4396).normalized(),
                                Vec3(0.7071067811865476, -0.2718281828459045, -0.6532).normalized()};
  int votes = 0;
  for (const Vec3& d : kDirs) votes += rayParityInside(mesh, p, d);
  return votes >= 2;
}

bool meshIsClosed(const PolygonMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const std::vector<int>& f : mesh.faces)
    for (std::size_t i = 0; i < f.size(); ++i) ++directed[{f[i], f[(i + 1) % f.size()]}];
  if (directed.empty()) return false;
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto back = directed.find({edge.second, edge.first});
    if (back == directed.end() || back->second != 1) return false;
  }
  return true;
}

bool boxMeetsSurface(const Obb& box, const PolygonMesh& mesh, bool closed, bool* contained) {
  if (contained) *contained = false;
  // The box's AABB first: a triangle outside it cannot meet the box (exact, conservative cull).
  const Vec3 e = box.X_FB.linear().cwiseAbs() * box.half_extents;
  const Vec3 lo = box.X_FB.translation() - e, hi = box.X_FB.translation() + e;
  bool meets = false;
  forEachTriangle(mesh, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    if ((tlo.array() > hi.array()).any() || (thi.array() < lo.array()).any()) return false;
    meets = triangleMeetsBox(box, a, b, c);
    return meets;
  });
  if (meets || !closed) return meets;
  // No face meets the box: it is wholly inside or wholly outside the solid, as its centre is.
  const bool inside = insideClosedMesh(mesh, box.X_FB.translation());
  if (contained) *contained = inside;
  return inside;
}

double boxGrowthDistance(const Obb& box, const PolygonMesh& mesh, bool closed, double cap) {
  constexpr double kResolution = 1e-13;
  if (boxMeetsSurface(box, mesh, closed)) {
    double in = 0.0, out = box.half_extents.minCoeff();  // meets shrunk by `in`
    if (boxMeetsSurface(resized(box, -out), mesh, closed)) return -out;
    while (out - in > kResolution) {
      const double mid = 0.5 * (in + out);
      (boxMeetsSurface(resized(box, -mid), mesh, closed) ? in : out) = mid;
    }
    return -in;
  }
  double lo = 0.0, hi = cap;  // free grown by `lo`
  if (!boxMeetsSurface(resized(box, hi), mesh, closed)) return cap;
  while (hi - lo > kResolution) {
    const double mid = 0.5 * (lo + hi);
    (boxMeetsSurface(resized(box, mid), mesh, closed) ? hi : lo) = mid;
  }
  return std::max(hi, std::numeric_limits<double>::min());
}

}  // namespace manipcd::sim
