// The abstract scene of one replay frame: what to draw, in the world frame W, built from the very
// poses and contacts the checker used. No GL here and no collision code: the GL backend
// (osmesa_renderer.h) only draws a SceneView, and the text overlay is drawn on the image after.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/core/types.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"
#include "render/image.h"

namespace manipcd::render {

using Vec3f = Eigen::Vector3f;

/// Linear RGBA in [0, 1].
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

/// The colour of contact markers, drawn unlit and on top of everything, and used nowhere else
/// in a frame (links in collision are tinted a different, shaded red): a pixel of exactly this
/// colour is a contact point.
inline constexpr Rgb8 kContactRgb{255, 0, 0};

/// A pinhole camera looking from `eye_W` at `target_W`, `up_W` up, vertical field of view in
/// degrees. near/far are distances from the eye along the view direction (metres). Camera files
/// are read in sim/ (sim/camera_file.h): render draws what it is handed and parses no files.
struct Camera {
  Vec3 eye_W{2.0, -1.6, 1.3};
  Vec3 target_W{0.2, 0.0, 0.35};
  Vec3 up_W = Vec3::UnitZ();
  double fov_y_deg = 40.0;
  double near_m = 0.05, far_m = 20.0;
};

/// OpenGL-style view and projection matrices (right-handed eye frame, clip z in [-w, w]).
struct CameraMatrices {
  Mat4 view;        ///< X_EW as a 4x4 (world to eye)
  Mat4 projection;  ///< eye to clip
};
CameraMatrices cameraMatrices(const Camera& camera, int width, int height);

/// Where p_W lands in an image of width x height: x right, y down, in pixels (pixel (i, j) covers
/// [i, i+1) x [j, j+1)); nullopt when p_W is behind the eye or outside the near/far range.
std::optional<Eigen::Vector2d> projectToPixel(const Camera& camera, int width, int height,
                                              const Vec3& p_W);

/// A sensible three-quarter view from the front right and above, framing the axis-aligned box
/// [lo_W, hi_W] (robot reach and obstacles) in an image of the given aspect ratio.
Camera frameBox(const Vec3& lo_W, const Vec3& hi_W, double aspect);

/// Flat-shaded triangles: three positions per triangle and one normal per triangle (world frame).
struct TriangleSet {
  std::vector<Vec3f> positions_W;
  std::vector<Vec3f> normals_W;
  Rgba color;
};

/// Line segments as pairs of endpoints.
struct LineSet {
  std::vector<Vec3f> endpoints_W;
  Rgba color;
  float width_px = 1.0f;
  bool on_top = false;  ///< drawn without the depth test, after everything else
};

/// Square point markers, unlit.
struct PointSet {
  std::vector<Vec3f> points_W;
  Rgba color;
  float size_px = 1.0f;
  bool on_top = false;
};

/// A line of text, its line box's top-left corner in pixels from the image's (drawn on the image
/// after rendering, by text.h's drawText at `scale`).
struct TextLine {
  int x = 0, y = 0;
  std::string text;
  Rgb8 color;
  int scale = 2;
};

/// Everything one frame shows. Draw order: opaque triangles, lines and points with depth, then
/// the translucent triangles back to front without depth writes, then the on-top sets, then text.
struct SceneView {
  Camera camera;
  Rgba background{0.96f, 0.96f, 0.94f, 1.0f};
  std::vector<TriangleSet> opaque;
  std::vector<TriangleSet> translucent;
  std::vector<LineSet> lines;
  std::vector<PointSet> points;
  std::vector<TextLine> text;
};

/// The robot's visual meshes, loaded once, in each link's frame L (index = link index).
struct RobotMeshes {
  std::vector<std::vector<PolygonMesh>> meshes_L;
  static RobotMeshes load(const RobotModel& robot);
};

/// One replay step as the renderer needs it. Every pointer must stay valid while the view is
/// built; X_WL and result are the ones the checker produced for this step.
struct FrameContent {
  const RobotModel* robot = nullptr;
  const RobotMeshes* meshes = nullptr;
  const Scene* scene = nullptr;
  std::span<const Iso3> X_WL;  ///< pose of every link, as forwardKinematics gives it
  const Result* result = nullptr;
  long step = 0, num_steps = 0;
  double time_s = 0.0;
};

/// Builds the frame: robot meshes shaded (links in collision tinted red), each link's OBB as a
/// wireframe, obstacles translucent with their sample points, contact points as kContactRgb
/// markers with their normals, a floor grid, and a caption: "Step 7/99  t = 0.70 s", then
/// "free" or "colliding: link~obstacle, ...", then "3 contacts, deepest 3.0 mm" (lines too wide
/// for the frame end in "...").
SceneView buildFrameView(const FrameContent& frame, const Camera& camera, int width, int height);

}  // namespace manipcd::render
