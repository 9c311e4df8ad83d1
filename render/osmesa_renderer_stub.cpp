// Built when OSMesa is not available (MANIPCD_WITH_OSMESA=OFF or not found).
#include "manipcd/core/error.h"
#include "render/osmesa_renderer.h"

namespace manipcd::render {

namespace {
constexpr const char* kReason =
    "this build has no OSMesa (install libosmesa6-dev and reconfigure with MANIPCD_WITH_OSMESA)";
}

bool offscreenRenderingAvailable(std::string* why) {
  if (why) *why = kReason;
  return false;
}

struct OsMesaRenderer::Impl {};

OsMesaRenderer::OsMesaRenderer(int, int) { throw Error(kReason); }
OsMesaRenderer::~OsMesaRenderer() = default;
int OsMesaRenderer::width() const { return 0; }
int OsMesaRenderer::height() const { return 0; }
Image OsMesaRenderer::render(const SceneView&) { throw Error(kReason); }

}  // namespace manipcd::render
