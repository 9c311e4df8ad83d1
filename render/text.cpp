#include "render/text.h"

#include <cstdlib>
#include <utility>

#include "render/bitmap_font.h"
#include "render/freetype_face.h"

#ifndef MANIPCD_FONT
#define MANIPCD_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace manipcd::render {

namespace {

constexpr char32_t kReplacement = 0xFFFD;

// Code points of UTF-8 `s`; a byte that starts no valid sequence becomes U+FFFD (so that
// Latin-1 text shows where it went wrong rather than vanishing).
std::u32string decodeUtf8(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char lead = static_cast<unsigned char>(s[i]);
    int extra = -1;  // continuation bytes after `lead`
    char32_t c = 0;
    if (lead < 0x80) {
      extra = 0;
      c = lead;
    } else if ((lead & 0xE0) == 0xC0) {
      extra = 1;
      c = lead & 0x1F;
    } else if ((lead & 0xF0) == 0xE0) {
      extra = 2;
      c = lead & 0x0F;
    } else if ((lead & 0xF8) == 0xF0) {
      extra = 3;
      c = lead & 0x07;
    }
    bool ok = extra >= 0 && i + extra < s.size();
    for (int k = 1; ok && k <= extra; ++k) {
      const unsigned char t = static_cast<unsigned char>(s[i + k]);
      ok = (t & 0xC0) == 0x80;
      c = (c << 6) | (t & 0x3F);
    }
    out.push_back(ok ? c : kReplacement);
    i += ok ? 1 + extra : 1;
  }
  return out;
}

int emPixels(int scale) { return 10 * scale; }

}  // namespace

Font::Font(std::unique_ptr<detail::FreetypeFace> face, std::string description)
    : face_(std::move(face)), description_(std::move(description)) {}
Font::~Font() = default;

std::shared_ptr<const Font> Font::load(const std::filesystem::path& path) {
  std::string why;
  std::unique_ptr<detail::FreetypeFace> face = detail::FreetypeFace::open(path, why);
  if (!face) return bitmap(why);
  std::string description = face->name() + " (" + path.string() + ")";
  return std::shared_ptr<const Font>(new Font(std::move(face), std::move(description)));
}

std::shared_ptr<const Font> Font::bitmap(const std::string& why) {
  return std::shared_ptr<const Font>(new Font(nullptr, "built-in 5x7 bitmap font (" + why + ")"));
}

std::filesystem::path builtinFontPath() { return MANIPCD_FONT; }

const Font& defaultFont() {
  static const std::shared_ptr<const Font> font = [] {
    const char* env = std::getenv("MANIPCD_FONT");
    return Font::load(env && *env ? std::filesystem::path(env) : builtinFontPath());
  }();
  return *font;
}

int textWidth(std::string_view text, int scale, const Font& font) {
  const std::u32string u = decodeUtf8(text);
  if (!font.face()) return detail::bitmapTextWidth(u, scale);
  return font.face()->layout(u, emPixels(scale)).width;
}

int textHeight(int scale, const Font& font) {
  if (!font.face()) return detail::bitmapTextHeight(scale);
  const detail::LineLayout line = font.face()->layout(U"", emPixels(scale));
  return line.ascender + line.descender;
}

void drawText(Image& image, int x, int y, std::string_view text, Rgb8 color, int scale,
              const Font& font) {
  const std::u32string u = decodeUtf8(text);
  if (!font.face()) {
    detail::drawBitmapText(image, x, y, u, color, scale);
    return;
  }
  const detail::LineLayout line = font.face()->layout(u, emPixels(scale));
  const int baseline = y + line.ascender;
  for (const detail::PlacedGlyph& p : line.glyphs) {
    const detail::GlyphImage& g = *p.glyph;
    const int gx = x + p.pen_x + g.left, gy = baseline - g.top;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.width; ++c)
        image.blend(gx + c, gy + r, color, g.coverage[std::size_t(r) * g.width + c]);
  }
}

}  // namespace manipcd::render
