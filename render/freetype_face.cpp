#include "render/freetype_face.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <map>
#include <mutex>
#include <utility>

namespace manipcd::render::detail {

namespace {

struct CachedGlyph {
  GlyphImage image;
  FT_Pos advance = 0;  // 26.6 pixels, hinted
};

}  // namespace

struct FreetypeFace::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  mutable std::mutex mutex;
  // (pixels, glyph index) -> its image; std::map never moves a node, so the pointers that
  // layouts hand out stay valid while the face lives.
  mutable std::map<std::pair<int, FT_UInt>, CachedGlyph> glyphs;

  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }

  // The caller holds `mutex` and has set the size.
  const CachedGlyph& glyph(FT_UInt index, int pixels) const {
    auto [it, fresh] = glyphs.try_emplace({pixels, index});
    if (!fresh) return it->second;
    // Light hinting snaps outlines vertically only: crisp baselines and x-heights without
    // distorting the letter shapes. A glyph FreeType cannot render is left blank.
    if (FT_Load_Glyph(face, index, FT_LOAD_DEFAULT | FT_LOAD_TARGET_LIGHT) != 0 ||
        FT_Render_Glyph(face->glyph, FT_RENDER_MODE_NORMAL) != 0)
      return it->second;
    const FT_Bitmap& b = face->glyph->bitmap;
    it->second.advance = face->glyph->advance.x;
    GlyphImage& g = it->second.image;
    g.left = face->glyph->bitmap_left;
    g.top = face->glyph->bitmap_top;
    g.width = static_cast<int>(b.width);
    g.rows = static_cast<int>(b.rows);
    g.coverage.resize(std::size_t(g.width) * g.rows);
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.width; ++c)
        g.coverage[std::size_t(r) * g.width + c] = b.buffer[r * b.pitch + c];
    return it->second;
  }
};

FreetypeFace::FreetypeFace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FreetypeFace::~FreetypeFace() = default;

std::unique_ptr<FreetypeFace> FreetypeFace::open(const std::filesystem::path& path,
                                                 std::string& why) {
  auto impl = std::make_unique<Impl>();
  if (FT_Init_FreeType(&impl->library) != 0) {
    impl->library = nullptr;
    why = "FreeType could not start";
    return nullptr;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    why = "no font file " + path.string();
    return nullptr;
  }
  if (FT_New_Face(impl->library, path.c_str(), 0, &impl->face) != 0) {
    impl->face = nullptr;
    why = path.string() + " is not a font FreeType reads";
    return nullptr;
  }
  if (!FT_IS_SCALABLE(impl->face)) {
    why = path.string() + " is a bitmap font (a scalable TrueType or OpenType font is needed)";
    return nullptr;
  }
  FT_Select_Charmap(impl->face, FT_ENCODING_UNICODE);
  return std::unique_ptr<FreetypeFace>(new FreetypeFace(std::move(impl)));
}

std::string FreetypeFace::name() const {
  const FT_Face f = impl_->face;
  std::string n = f->family_name ? f->family_name : "unnamed font";
  if (f->style_name && std::string_view(f->style_name) != "Regular")
    n += std::string(" ") + f->style_name;
  return n;
}

LineLayout FreetypeFace::layout(std::u32string_view text, int pixels) const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  const FT_Face f = impl_->face;
  LineLayout out;
  if (FT_Set_Pixel_Sizes(f, 0, static_cast<FT_UInt>(pixels)) != 0) return out;
  // Scalable fonts' size metrics are rounded to whole pixels (26.6 fixed point).
  out.ascender = static_cast<int>((f->size->metrics.ascender + 63) >> 6);
  out.descender = static_cast<int>((-f->size->metrics.descender + 63) >> 6);
  FT_Pos pen = 0;  // 26.6
  FT_UInt previous = 0;
  for (const char32_t c : text) {
    const FT_UInt index = FT_Get_Char_Index(f, c);
    if (previous && index && FT_HAS_KERNING(f)) {
      FT_Vector k{};
      if (FT_Get_Kerning(f, previous, index, FT_KERNING_DEFAULT, &k) == 0) pen += k.x;
    }
    const CachedGlyph& g = impl_->glyph(index, pixels);
    out.glyphs.push_back({static_cast<int>((pen + 32) >> 6), &g.image});
    pen += g.advance;
    previous = index;
  }
  out.width = static_cast<int>((pen + 32) >> 6);
  return out;
}

}  // namespace manipcd::render::detail
