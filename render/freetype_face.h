// The FreeType side of text.h: one opened font file, its glyphs rendered to coverage bitmaps
// and cached per size. freetype_face_stub.cpp stands in for builds without FreeType.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace manipcd::render::detail {

/// One glyph at one size: `width` x `rows` coverage bytes (0 = none, 255 = full), row-major,
/// whose top-left pixel is `left` pixels right of the pen and `top` pixels above the baseline.
struct GlyphImage {
  int left = 0, top = 0, width = 0, rows = 0;
  std::vector<std::uint8_t> coverage;
};

/// A glyph placed on a line: its pen position in pixels from the start of the line.
struct PlacedGlyph {
  int pen_x = 0;
  const GlyphImage* glyph = nullptr;  ///< owned by the face's cache, never freed before it
};

/// A line of text laid out at one size.
struct LineLayout {
  std::vector<PlacedGlyph> glyphs;
  int width = 0;      ///< pixels: the pen position after the last glyph
  int ascender = 0;   ///< pixels above the baseline
  int descender = 0;  ///< pixels below it (>= 0)
};

/// A font file opened with FreeType. FreeType's faces are not thread-safe: every call holds
/// the face's own lock.
class FreetypeFace {
 public:
  /// The face of the file at `path`; nullptr with the reason in `why` when this build has no
  /// FreeType or the file is missing, unreadable or not a scalable font.
  static std::unique_ptr<FreetypeFace> open(const std::filesystem::path& path, std::string& why);
  ~FreetypeFace();
  FreetypeFace(const FreetypeFace&) = delete;
  FreetypeFace& operator=(const FreetypeFace&) = delete;

  /// "Family Style", as the file names itself.
  std::string name() const;

  /// `text` (Unicode code points) at an em of `pixels`, hinted (FreeType's light hinting),
  /// kerned where the font says so; code points the font lacks get its .notdef glyph.
  LineLayout layout(std::u32string_view text, int pixels) const;

 private:
  struct Impl;
  explicit FreetypeFace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::render::detail
