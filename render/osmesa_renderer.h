// The GL backend: draws a SceneView into an off-screen buffer through OSMesa (Mesa's software
// rasteriser; no display or GPU needed). The only place in manipcd that holds a GL context.
#pragma once

#include <memory>
#include <string>

#include "render/image.h"
#include "render/scene_view.h"

namespace manipcd::render {

/// True when this build has OSMesa and a context can be created; otherwise false, with a one-line
/// reason in *why when given.
bool offscreenRenderingAvailable(std::string* why = nullptr);

/// An off-screen RGBA8 + 24-bit depth framebuffer of width x height with a legacy (2.1,
/// fixed-function) GL context. Deterministic: llvmpipe runs single-threaded (LP_NUM_THREADS=1
/// unless the environment says otherwise), so the same view gives the same bytes on one machine.
/// Not thread-safe; one renderer per thread.
class OsMesaRenderer {
 public:
  /// Throws Error when OSMesa is missing from this build or the context cannot be created.
  OsMesaRenderer(int width, int height);
  ~OsMesaRenderer();
  OsMesaRenderer(const OsMesaRenderer&) = delete;
  OsMesaRenderer& operator=(const OsMesaRenderer&) = delete;

  int width() const;
  int height() const;

  /// Draws `view` (see SceneView for the order) and its text overlay; returns the RGB image.
  Image render(const SceneView& view);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::render
