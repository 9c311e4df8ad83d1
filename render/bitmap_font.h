// A tiny 5x7 bitmap font for the text written on frames (upper-case letters, digits and the
// punctuation a caption needs; lower case is drawn as upper case, unknown characters as '?').
#pragma once

#include <string_view>

#include "render/image.h"

namespace manipcd::render {

/// Pixel width of `text` at `scale` (each glyph 5 x 7 cells plus one cell of spacing).
int textWidth(std::string_view text, int scale);
/// Pixel height of one line at `scale`.
constexpr int textHeight(int scale) { return 7 * scale; }

/// Draws `text` with its top-left corner at (x, y), each font cell a scale x scale square.
void drawText(Image& image, int x, int y, std::string_view text, Rgb8 color, int scale);

}  // namespace manipcd::render
