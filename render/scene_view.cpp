#include "render/scene_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "manipcd/core/error.h"
#include "render/text.h"

namespace manipcd::render {

CameraMatrices cameraMatrices(const Camera& camera, int width, int height) {
  const Vec3 z_E = (camera.eye_W - camera.target_W).normalized();
  const Vec3 x_E = camera.up_W.cross(z_E).normalized();
  const Vec3 y_E = z_E.cross(x_E);
  CameraMatrices m;
  m.view.setIdentity();
  m.view.block<1, 3>(0, 0) = x_E.transpose();
  m.view.block<1, 3>(1, 0) = y_E.transpose();
  m.view.block<1, 3>(2, 0) = z_E.transpose();
  m.view.block<3, 1>(0, 3) = -(m.view.block<3, 3>(0, 0) * camera.eye_W);
  const double f = 1.0 / std::tan(camera.fov_y_deg * std::numbers::pi / 360.0);
  const double aspect = double(width) / double(height);
  const double n = camera.near_m, fa = camera.far_m;
  m.projection.setZero();
  m.projection(0, 0) = f / aspect;
  m.projection(1, 1) = f;
  m.projection(2, 2) = (fa + n) / (n - fa);
  m.projection(2, 3) = 2.0 * fa * n / (n - fa);
  m.projection(3, 2) = -1.0;
  return m;
}

std::optional<Eigen::Vector2d> projectToPixel(const Camera& camera, int width, int height,
                                              const Vec3& p_W) {
  const CameraMatrices m = cameraMatrices(camera, width, height);
  const Eigen::Vector4d clip = m.projection * m.view * p_W.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if (std::abs(ndc.z()) > 1.0) return std::nullopt;
  return Eigen::Vector2d((ndc.x() + 1.0) * 0.5 * width, (1.0 - ndc.y()) * 0.5 * height);
}

Camera frameBox(const Vec3& lo_W, const Vec3& hi_W, double aspect) {
  Camera c;
  const Vec3 centre = 0.5 * (lo_W + hi_W);
  const double radius = std::max(0.05, 0.5 * (hi_W - lo_W).norm());
  // Front right, above: the robot faces +x, so this shows its front and its right side.
  const Vec3 dir = Vec3(1.0, -1.15, 0.75).normalized();
  const double half_fov_y = c.fov_y_deg * std::numbers::pi / 360.0;
  const double half_fov_x = std::atan(std::tan(half_fov_y) * aspect);
  // The bounding sphere always fits at this distance; then move in (bisection) until the box's
  // corners just fit inside 90 % of the frame.
  double outer = 1.02 * radius / std::sin(std::min(half_fov_y, half_fov_x));
  double inner = 0.0;
  const int w = 1000, h = std::max(1, static_cast<int>(1000 / aspect));
  auto fits = [&](double dist) {
    Camera t = c;
    t.target_W = centre;
    t.eye_W = centre + dist * dir;
    t.near_m = 1e-3;
    t.far_m = dist + 4.0 * radius;
    for (int i = 0; i < 8; ++i) {
      const Vec3 p((i & 1) ? hi_W.x() : lo_W.x(), (i & 2) ? hi_W.y() : lo_W.y(),
                   (i & 4) ? hi_W.z() : lo_W.z());
      const auto px = projectToPixel(t, w, h, p);
      if (!px || std::abs(px->x() / w - 0.5) > 0.45 || std::abs(px->y() / h - 0.5) > 0.45)
        return false;
    }
    return true;
  };
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (inner + outer);
    (fits(mid) ? outer : inner) = mid;
  }
  c.target_W = centre;
  c.eye_W = centre + outer * dir;
  c.near_m = std::max(0.01, outer - 2.0 * radius);
  c.far_m = outer + 2.0 * radius;
  return c;
}

RobotMeshes RobotMeshes::load(const RobotModel& robot) {
  RobotMeshes out;
  for (const Link& link : robot.links()) {
    std::vector<PolygonMesh> meshes;
    for (const LinkMesh& v : link.visuals)
      meshes.push_back(loadMeshFile(v.file, v.scale).transformed(v.X_LM));
    out.meshes_L.push_back(std::move(meshes));
  }
  return out;
}

namespace {

constexpr Rgba kLinkColor{0.70f, 0.74f, 0.80f, 1.0f};
constexpr Rgba kBaseColor{0.48f, 0.50f, 0.54f, 1.0f};
constexpr Rgba kCollidingLinkColor{0.88f, 0.32f, 0.26f, 1.0f};
constexpr Rgba kObbColor{0.12f, 0.22f, 0.50f, 1.0f};
constexpr Rgba kCollidingObbColor{0.62f, 0.08f, 0.08f, 1.0f};
constexpr Rgba kObstacleColor{0.30f, 0.60f, 0.86f, 0.35f};
constexpr Rgba kSampleColor{0.10f, 0.24f, 0.42f, 1.0f};
constexpr Rgba kNormalColor{0.50f, 0.0f, 0.0f, 1.0f};
constexpr Rgba kGridColor{0.80f, 0.80f, 0.78f, 1.0f};
constexpr Rgb8 kCaptionColor{40, 40, 40};
constexpr Rgb8 kFreeColor{20, 120, 50};
constexpr Rgb8 kCollidingTextColor{180, 20, 20};
constexpr float kNormalLength_m = 0.03f;

Vec3f toF(const Vec3& v) { return v.cast<float>(); }

// Fans every (convex, counter-clockwise) polygon into triangles with its Newell normal.
void appendMesh(const PolygonMesh& mesh_F, const Iso3& X_WF, TriangleSet& out) {
  for (const std::vector<int>& face : mesh_F.faces) {
    if (face.size() < 3) continue;
    Vec3 n = Vec3::Zero();
    for (std::size_t i = 0; i < face.size(); ++i) {
      const Vec3& a = mesh_F.vertices[face[i]];
      const Vec3& b = mesh_F.vertices[face[(i + 1) % face.size()]];
      n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                (a.x() - b.x()) * (a.y() + b.y()));
    }
    if (n.norm() == 0.0) continue;
    const Vec3f n_W = toF(X_WF.linear() * n.normalized());
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      out.positions_W.push_back(toF(X_WF * mesh_F.vertices[face[0]]));
      out.positions_W.push_back(toF(X_WF * mesh_F.vertices[face[i]]));
      out.positions_W.push_back(toF(X_WF * mesh_F.vertices[face[i + 1]]));
      out.normals_W.push_back(n_W);
    }
  }
}

void appendObbEdges(const Obb& box_W, LineSet& out) {
  const std::array<Vec3, 8> c = box_W.corners();
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(i & bit)) {
        out.endpoints_W.push_back(toF(c[i]));
        out.endpoints_W.push_back(toF(c[i | bit]));
      }
}

std::string formatDepthMm(double depth_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", -depth_m * 1000.0);
  return buf;
}

// The links of every colliding pair and every contact.
std::set<int> collidingLinks(const Result& result) {
  std::set<int> links;
  for (const PairHit& p : result.pairs) {
    links.insert(p.link);
    if (p.other_link >= 0) links.insert(p.other_link);
  }
  for (const Contact& c : result.contacts) {
    links.insert(c.link);
    if (c.other_link >= 0) links.insert(c.other_link);
  }
  return links;
}

// Floor grid on z = 0, 10 cm cells, around the robot base.
LineSet floorGrid(const Vec3& base_W) {
  LineSet grid;
  grid.color = kGridColor;
  for (int i = -10; i <= 10; ++i) {
    const float a = 0.1f * float(i);
    const Vec3f o = toF(base_W);
    grid.endpoints_W.push_back({o.x() + a, o.y() - 1.0f, 0.0f});
    grid.endpoints_W.push_back({o.x() + a, o.y() + 1.0f, 0.0f});
    grid.endpoints_W.push_back({o.x() - 1.0f, o.y() + a, 0.0f});
    grid.endpoints_W.push_back({o.x() + 1.0f, o.y() + a, 0.0f});
  }
  return grid;
}

// Each link's meshes shaded (tinted when it collides) and its OBB as a wireframe, free and
// colliding boxes in two line sets.
void addRobot(const FrameContent& f, const std::set<int>& colliding_links, SceneView& view) {
  const RobotModel& robot = *f.robot;
  LineSet obb_free, obb_hit;
  obb_free.color = kObbColor;
  obb_hit.color = kCollidingObbColor;
  obb_free.width_px = obb_hit.width_px = 1.5f;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const bool hit = colliding_links.count(static_cast<int>(l)) > 0;
    TriangleSet tris;
    tris.color = hit ? kCollidingLinkColor : (l == 0 ? kBaseColor : kLinkColor);
    if (l < f.meshes->meshes_L.size())
      for (const PolygonMesh& m : f.meshes->meshes_L[l]) appendMesh(m, f.X_WL[l], tris);
    if (!tris.positions_W.empty()) view.opaque.push_back(std::move(tris));
    if (const auto& obb_L = robot.links()[l].obb_L)
      appendObbEdges(obb_L->transformed(f.X_WL[l]), hit ? obb_hit : obb_free);
  }
  view.lines.push_back(std::move(obb_free));
  view.lines.push_back(std::move(obb_hit));
}

// Obstacles translucent, their sample points in one set.
void addObstacles(const Scene& scene, SceneView& view) {
  PointSet samples;
  samples.color = kSampleColor;
  // Dense scenes (scene 2 has 18060 samples) would turn into solid dots at 2 px.
  samples.size_px = scene.numPoints() > 4000 ? 1.0f : 2.0f;
  for (const Obstacle& o : scene.obstacles) {
    TriangleSet tris;
    tris.color = kObstacleColor;
    appendMesh(o.surface_W, Iso3::Identity(), tris);
    view.translucent.push_back(std::move(tris));
    for (std::size_t k = 0; k < o.samples.points.size(); ++k)
      samples.points_W.push_back(toF(o.samples.points[k]));
  }
  view.points.push_back(std::move(samples));
}

// Contact markers and normals, on top; returns the deepest contact (nullptr when none).
const Contact* addContacts(const Result& result, SceneView& view) {
  LineSet normals;
  normals.color = kNormalColor;
  normals.width_px = 2.0f;
  normals.on_top = true;
  PointSet markers;
  markers.color = {kContactRgb.r / 255.0f, kContactRgb.g / 255.0f, kContactRgb.b / 255.0f, 1.0f};
  markers.size_px = 5.0f;
  markers.on_top = true;
  const Contact* deepest = nullptr;
  for (const Contact& c : result.contacts) {
    markers.points_W.push_back(toF(c.p_W));
    if (c.normal_W.squaredNorm() > 0.0) {
      normals.endpoints_W.push_back(toF(c.p_W));
      normals.endpoints_W.push_back(toF(c.p_W) + kNormalLength_m * toF(c.normal_W));
    }
    if (!deepest || c.depth < deepest->depth) deepest = &c;
  }
  view.lines.push_back(std::move(normals));
  view.points.push_back(std::move(markers));
  return deepest;
}

// "colliding: link~obstacle, ..." or "free".
std::string verdictLine(const FrameContent& f) {
  if (!f.result->colliding) return "free";
  std::string what;
  for (const PairHit& p : f.result->pairs) {
    if (!what.empty()) what += ", ";
    what += f.robot->links()[p.link].name + "~" +
            (p.obstacle >= 0 ? f.scene->obstacles[p.obstacle].name
                             : f.robot->links()[p.other_link].name);
  }
  return "colliding: " + what;
}

// "N contacts, deepest D mm" for a colliding step with contacts; empty otherwise.
std::string contactLine(const Result& result, const Contact* deepest) {
  if (!result.colliding || result.contacts.empty()) return "";
  std::string line = std::to_string(result.contacts.size()) + " contact" +
                     (result.contacts.size() == 1 ? "" : "s");
  if (deepest) line += ", deepest " + formatDepthMm(deepest->depth);
  return line;
}

// `s` as it fits in max_w pixels: cut, ending in "...", when too long.
std::string fitWidth(std::string s, int max_w, int scale) {
  if (textWidth(s, scale) <= max_w) return s;
  while (!s.empty() && textWidth(s + "...", scale) > max_w) s.pop_back();
  return s + "...";
}

// Caption: step and time, then the verdict with what collides, then the contacts.
void addCaption(const FrameContent& f, const Contact* deepest, int width, int height,
                SceneView& view) {
  const int scale = height >= 400 ? 2 : 1;
  const int pad = 4 * scale;
  char line1[96];
  std::snprintf(line1, sizeof line1, "Step %ld/%ld  t = %.2f s", f.step, f.num_steps - 1, f.time_s);
  view.text.push_back({pad, pad, std::string(line1), kCaptionColor, scale});
  const int max_w = width - 2 * pad;
  const Rgb8 color = f.result->colliding ? kCollidingTextColor : kFreeColor;
  const int line_h = textHeight(scale) + 3 * scale;
  view.text.push_back({pad, pad + line_h, fitWidth(verdictLine(f), max_w, scale), color, scale});
  const std::string contacts = contactLine(*f.result, deepest);
  if (!contacts.empty())
    view.text.push_back({pad, pad + 2 * line_h, fitWidth(contacts, max_w, scale), color, scale});
}

}  // namespace

SceneView buildFrameView(const FrameContent& f, const Camera& camera, int width, int height) {
  if (!f.robot || !f.meshes || !f.scene || !f.result)
    throw Error("buildFrameView: robot, meshes, scene and result are required");
  if (f.X_WL.size() != f.robot->links().size())
    throw Error("buildFrameView: one pose per link is required");
  SceneView view;
  view.camera = camera;
  view.lines.push_back(floorGrid(f.X_WL[0].translation()));
  addRobot(f, collidingLinks(*f.result), view);
  addObstacles(*f.scene, view);
  const Contact* deepest = addContacts(*f.result, view);
  addCaption(f, deepest, width, height, view);
  return view;
}

}  // namespace manipcd::render
