// The built-in 5x7 bitmap font: the fallback of text.h where FreeType or the font file is
// missing (upper-case letters, digits and the punctuation a caption needs; lower case is drawn
// as upper case, other characters as '?').
//
// Text is drawn through text.h's drawText, which this header brings along: sim/replay.cpp
// (another owner's file) still includes this header for it.
#pragma once

#include <string_view>

#include "render/image.h"
#include "render/text.h"

namespace manipcd::render::detail {

/// Pixel width of `text` at `scale` (each glyph 5 x 7 cells plus one cell of spacing, none
/// after the last).
int bitmapTextWidth(std::u32string_view text, int scale);
/// Pixel height of one line at `scale`.
constexpr int bitmapTextHeight(int scale) { return 7 * scale; }

/// Draws `text` with its top-left corner at (x, y), each font cell a scale x scale square.
void drawBitmapText(Image& image, int x, int y, std::u32string_view text, Rgb8 color, int scale);

}  // namespace manipcd::render::detail
