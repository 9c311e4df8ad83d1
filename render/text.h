// Text on images: the one text-drawing entry point of render/ (frame captions, contact sheets,
// plots). Glyphs come from a TrueType font through FreeType, anti-aliased; where this build has
// no FreeType or the font file cannot be used, from the built-in 5x7 bitmap font
// (bitmap_font.h), so that a missing font never stops an image from being written.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "render/image.h"

namespace manipcd::render {

namespace detail {
class FreetypeFace;
}

/// A typeface at every text size. Immutable once loaded; safe to share between threads.
class Font {
 public:
  /// The font in the TrueType or OpenType file at `path`. Where this build has no FreeType or
  /// the file is missing or not such a font: the bitmap font, the reason in description().
  /// Never throws.
  static std::shared_ptr<const Font> load(const std::filesystem::path& path);
  /// The built-in 5x7 bitmap font; `why` goes into description().
  static std::shared_ptr<const Font> bitmap(const std::string& why = "asked for");

  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// True for the bitmap font, asked for or fallen back to.
  bool isBitmap() const { return face_ == nullptr; }
  /// What text is drawn in: "DejaVu Sans (/usr/share/...)" or "built-in 5x7 bitmap font (why)".
  const std::string& description() const { return description_; }
  /// The FreeType face (text.cpp's); nullptr for the bitmap font.
  const detail::FreetypeFace* face() const { return face_.get(); }

 private:
  Font(std::unique_ptr<detail::FreetypeFace> face, std::string description);
  std::unique_ptr<detail::FreetypeFace> face_;
  std::string description_;
};

/// The build's font file: CMake's MANIPCD_FONT, by default DejaVu Sans from Debian's
/// fonts-dejavu-core (/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf).
std::filesystem::path builtinFontPath();

/// The font of every call that names none: the file $MANIPCD_FONT names when set and not
/// empty, else builtinFontPath(); loaded on first use, once per process; the bitmap font where
/// that file cannot be used.
const Font& defaultFont();

// Sizes are small integers, `scale`: an em of 10 * scale pixels (capitals about 7 * scale
// high, as tall as the bitmap font's 5 x 7 cells of scale x scale pixels).

/// Width in pixels of `text` (UTF-8) at `scale`: where a following character would start.
int textWidth(std::string_view text, int scale, const Font& font = defaultFont());

/// Height in pixels of a line at `scale`, from the font's ascender to its descender: lines
/// stacked this far apart do not overlap.
int textHeight(int scale, const Font& font = defaultFont());

/// Draws `text` (UTF-8, one line) with the top-left corner of its line box at (x, y), `color`
/// blended over the image by each pixel's coverage, clipped to the image. The bitmap font draws
/// lower case as upper case and characters it lacks as '?'.
void drawText(Image& image, int x, int y, std::string_view text, Rgb8 color, int scale,
              const Font& font = defaultFont());

}  // namespace manipcd::render
