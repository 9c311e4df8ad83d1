// Built when FreeType is not found (render/CMakeLists.txt): no face ever opens, so text.h
// draws in the bitmap font.
#include "render/freetype_face.h"

namespace manipcd::render::detail {

struct FreetypeFace::Impl {};

FreetypeFace::FreetypeFace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FreetypeFace::~FreetypeFace() = default;

std::unique_ptr<FreetypeFace> FreetypeFace::open(const std::filesystem::path&, std::string& why) {
  why = "this build has no FreeType (install libfreetype-dev and reconfigure)";
  return nullptr;
}

std::string FreetypeFace::name() const { return {}; }
LineLayout FreetypeFace::layout(std::u32string_view, int) const { return {}; }

}  // namespace manipcd::render::detail
