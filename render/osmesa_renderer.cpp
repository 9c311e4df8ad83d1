#include "render/osmesa_renderer.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "manipcd/core/error.h"
#include "render/text.h"

namespace manipcd::render {

namespace {

// Single-threaded rasterisation, so that frames are byte-identical run to run; the user's own
// setting wins.
void pinSoftwareRasteriser() { ::setenv("LP_NUM_THREADS", "1", 0); }

void setColor(const Rgba& c) { glColor4f(c.r, c.g, c.b, c.a); }

void drawTriangles(const TriangleSet& t) {
  setColor(t.color);
  glBegin(GL_TRIANGLES);
  for (std::size_t i = 0; i < t.normals_W.size(); ++i) {
    glNormal3fv(t.normals_W[i].data());
    for (int k = 0; k < 3; ++k) glVertex3fv(t.positions_W[3 * i + k].data());
  }
  glEnd();
}

// Back to front by each triangle's centroid depth in the eye frame (stable: ties keep order).
void drawTrianglesSorted(const TriangleSet& t, const Mat4& view) {
  const std::size_t n = t.normals_W.size();
  std::vector<float> depth(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f c =
        (t.positions_W[3 * i] + t.positions_W[3 * i + 1] + t.positions_W[3 * i + 2]) / 3.0f;
    depth[i] = float((view * c.cast<double>().homogeneous()).z());
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  setColor(t.color);
  glBegin(GL_TRIANGLES);
  for (std::size_t i : order) {
    glNormal3fv(t.normals_W[i].data());
    for (int k = 0; k < 3; ++k) glVertex3fv(t.positions_W[3 * i + k].data());
  }
  glEnd();
}

void drawLines(const LineSet& l) {
  if (l.endpoints_W.empty()) return;
  glLineWidth(l.width_px);
  setColor(l.color);
  glBegin(GL_LINES);
  for (const Vec3f& p : l.endpoints_W) glVertex3fv(p.data());
  glEnd();
}

void drawPoints(const PointSet& p) {
  if (p.points_W.empty()) return;
  glPointSize(p.size_px);
  setColor(p.color);
  glBegin(GL_POINTS);
  for (const Vec3f& q : p.points_W) glVertex3fv(q.data());
  glEnd();
}

}  // namespace

struct OsMesaRenderer::Impl {
  OSMesaContext ctx = nullptr;
  int width = 0, height = 0;
  std::vector<unsigned char> buffer;  // RGBA, bottom row first
};

bool offscreenRenderingAvailable(std::string* why) {
  pinSoftwareRasteriser();
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx) {
    if (why) *why = "OSMesaCreateContextExt failed (no usable Mesa software rasteriser)";
    return false;
  }
  OSMesaDestroyContext(ctx);
  return true;
}

OsMesaRenderer::OsMesaRenderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("image size must be between 16x16 and 8192x8192");
  pinSoftwareRasteriser();
  impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!impl_->ctx) throw Error("cannot create an OSMesa context");
  impl_->width = width;
  impl_->height = height;
  impl_->buffer.assign(std::size_t(width) * height * 4, 0);
}

OsMesaRenderer::~OsMesaRenderer() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

int OsMesaRenderer::width() const { return impl_->width; }
int OsMesaRenderer::height() const { return impl_->height; }

Image OsMesaRenderer::render(const SceneView& view) {
  Impl& s = *impl_;
  if (!OSMesaMakeCurrent(s.ctx, s.buffer.data(), GL_UNSIGNED_BYTE, s.width, s.height))
    throw Error("OSMesaMakeCurrent failed");
  const CameraMatrices m = cameraMatrices(view.camera, s.width, s.height);

  glViewport(0, 0, s.width, s.height);
  glClearColor(view.background.r, view.background.g, view.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_DITHER);
  glDisable(GL_MULTISAMPLE);
  glDisable(GL_POINT_SMOOTH);
  glDisable(GL_LINE_SMOOTH);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(m.projection.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();

  // A head light from above the left shoulder of the viewer, set in the eye frame. Ambient plus
  // diffuse stay below 1, so lit colours never saturate into the unlit contact colour.
  const GLfloat light_E[4] = {-0.35f, 0.55f, 1.0f, 0.0f};
  const GLfloat ambient[4] = {0.38f, 0.38f, 0.38f, 1.0f};
  const GLfloat diffuse[4] = {0.60f, 0.60f, 0.60f, 1.0f};
  const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_E);
  glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, zero);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);
  glShadeModel(GL_FLAT);
  glLoadMatrixd(m.view.data());

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glEnable(GL_LIGHTING);
  for (const TriangleSet& t : view.opaque) drawTriangles(t);
  glDisable(GL_LIGHTING);
  for (const LineSet& l : view.lines)
    if (!l.on_top) drawLines(l);
  for (const PointSet& p : view.points)
    if (!p.on_top) drawPoints(p);

  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  glEnable(GL_LIGHTING);
  for (const TriangleSet& t : view.translucent) drawTrianglesSorted(t, m.view);
  glDisable(GL_LIGHTING);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);

  glDisable(GL_DEPTH_TEST);
  for (const LineSet& l : view.lines)
    if (l.on_top) drawLines(l);
  for (const PointSet& p : view.points)
    if (p.on_top) drawPoints(p);
  glFinish();
  if (glGetError() != GL_NO_ERROR) throw Error("OpenGL reported an error while rendering");

  Image out(s.width, s.height);
  for (int y = 0; y < s.height; ++y) {
    const unsigned char* row = s.buffer.data() + std::size_t(s.height - 1 - y) * s.width * 4;
    for (int x = 0; x < s.width; ++x) out.set(x, y, {row[4 * x], row[4 * x + 1], row[4 * x + 2]});
  }
  for (const TextLine& t : view.text) drawText(out, t.x, t.y, t.text, t.color, t.scale);
  return out;
}

}  // namespace manipcd::render
