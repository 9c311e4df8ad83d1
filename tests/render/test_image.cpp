// PNG files, resizing, blending and text: FreeType and the bitmap font (no GL needed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "manipcd/core/error.h"
#include "render/image.h"
#include "render/text.h"

namespace manipcd::render {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / ("manipcd_render_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(Image, PngRoundTripIsExact) {
  Image img(37, 23, {10, 20, 30});
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      img.set(x, y, {std::uint8_t(x * 7), std::uint8_t(y * 11), std::uint8_t(x ^ y)});
  const fs::path p = scratch() / "roundtrip.png";
  writePngAtomic(p, img);
  const Image back = readPng(p);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.rgb, img.rgb);
  for (const auto& e : fs::directory_iterator(scratch()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Image, TruncatedPngIsRejected) {
  Image img(64, 64, {200, 100, 50});
  for (int i = 0; i < 64; ++i) img.set(i, (i * 13) % 64, {0, 0, 0});
  const fs::path p = scratch() / "whole.png";
  writePngAtomic(p, img);
  const auto size = fs::file_size(p);
  const fs::path cut = scratch() / "cut.png";
  fs::copy_file(p, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, size / 2);
  EXPECT_THROW(readPng(cut), Error);
  std::ofstream(scratch() / "text.png") << "not a png";
  EXPECT_THROW(readPng(scratch() / "text.png"), Error);
  EXPECT_THROW(readPng(scratch() / "missing.png"), Error);
}

TEST(Image, UnwritableDirectoryThrows) {
  EXPECT_THROW(writePngAtomic("/nonexistent_dir_manipcd/x.png", Image(4, 4)), Error);
}

TEST(Image, ResizeAveragesBlocks) {
  Image img(4, 2);
  img.fillRect(0, 0, 2, 2, {100, 0, 0});
  img.fillRect(2, 0, 2, 2, {0, 200, 0});
  const Image half = resized(img, 2, 1);
  EXPECT_EQ(half.at(0, 0), (Rgb8{100, 0, 0}));
  EXPECT_EQ(half.at(1, 0), (Rgb8{0, 200, 0}));
  const Image quarter = resized(img, 1, 1);
  EXPECT_EQ(quarter.at(0, 0), (Rgb8{50, 100, 0}));
}

TEST(Image, BlendMixesByCoverage) {
  Image img(3, 1, {200, 100, 0});
  img.blend(0, 0, {0, 0, 255}, 0);
  img.blend(1, 0, {0, 0, 255}, 255);
  img.blend(2, 0, {0, 0, 255}, 128);
  img.blend(5, 0, {0, 0, 255}, 255);  // outside: ignored
  EXPECT_EQ(img.at(0, 0), (Rgb8{200, 100, 0}));
  EXPECT_EQ(img.at(1, 0), (Rgb8{0, 0, 255}));
  EXPECT_EQ(img.at(2, 0), (Rgb8{100, 50, 128}));
}

// Where ink went: the bounding box of the pixels that differ from `background`, and how many of
// them are neither background nor `ink` (anti-aliased edges).
struct Ink {
  int pixels = 0, partial = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // x1, y1 exclusive
};
Ink inkOf(const Image& img, Rgb8 background, Rgb8 ink) {
  Ink k;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb8 c = img.at(x, y);
      if (c == background) continue;
      ++k.pixels;
      k.partial += !(c == ink);
      k.x0 = std::min(k.x0, x);
      k.y0 = std::min(k.y0, y);
      k.x1 = std::max(k.x1, x + 1);
      k.y1 = std::max(k.y1, y + 1);
    }
  return k;
}

constexpr Rgb8 kPaper{255, 255, 255}, kInk{0, 0, 0};

// The build's font through FreeType, or a skip naming why it cannot be used here.
#define REQUIRE_TRUETYPE(font)                                            \
  const std::shared_ptr<const Font> font = Font::load(builtinFontPath()); \
  if (font->isBitmap()) GTEST_SKIP() << font->description()

TEST(Text, BitmapFontDrawsInkInsideItsBox) {
  const std::shared_ptr<const Font> bitmap = Font::bitmap();
  EXPECT_TRUE(bitmap->isBitmap());
  Image img(100, 20, kPaper);
  drawText(img, 2, 3, "Step 42: OK", kInk, 1, *bitmap);
  const Ink k = inkOf(img, kPaper, kInk);
  EXPECT_GT(k.pixels, 40);
  EXPECT_EQ(k.partial, 0) << "the bitmap font has no grey levels";
  EXPECT_GE(k.x0, 2);
  EXPECT_LE(k.x1, 2 + textWidth("Step 42: OK", 1, *bitmap));
  EXPECT_GE(k.y0, 3);
  EXPECT_LE(k.y1, 3 + textHeight(1, *bitmap));
  EXPECT_EQ(textWidth("AB", 2, *bitmap), 2 * 6 * 2 - 2);
  // One glyph per code point: a two-byte character is one '?', not two.
  EXPECT_EQ(textWidth("\xCF\x81", 1, *bitmap), 5);
  // Different strings give different ink.
  Image a(40, 10), b(40, 10);
  drawText(a, 0, 0, "0123", {255, 255, 255}, 1, *bitmap);
  drawText(b, 0, 0, "0128", {255, 255, 255}, 1, *bitmap);
  EXPECT_NE(a.rgb, b.rgb);
}

TEST(Text, TrueTypeLabelIsAntiAliasedAndInsideItsBox) {
  REQUIRE_TRUETYPE(font);
  for (int scale : {1, 2, 3}) {
    Image img(400, 80, kPaper);
    const std::string label = "Step 42: ok, deepest 3.0 mm";
    drawText(img, 5, 7, label, kInk, scale, *font);
    const Ink k = inkOf(img, kPaper, kInk);
    // Coverage gives grey levels at the glyphs' edges, a good share of the ink.
    EXPECT_GT(k.partial, k.pixels / 5) << "scale " << scale;
    EXPECT_GT(k.pixels, 60 * scale * scale) << "scale " << scale;
    // Every inked pixel lies in the line box that textWidth and textHeight describe.
    EXPECT_GE(k.x0, 5);
    EXPECT_LE(k.x1, 5 + textWidth(label, scale, *font));
    EXPECT_GE(k.y0, 7);
    EXPECT_LE(k.y1, 7 + textHeight(scale, *font));
    // Capitals about 7 * scale pixels high, as the bitmap font's.
    Image caps(200, 60, kPaper);
    drawText(caps, 0, 0, "HE", kInk, scale, *font);
    const Ink h = inkOf(caps, kPaper, kInk);
    EXPECT_NEAR(h.y1 - h.y0, 7.3 * scale, 1.0 + 0.1 * scale) << "scale " << scale;
  }
  // A real font: lower case is not upper case, and narrow letters are narrower than wide ones.
  Image lower(100, 30, kPaper), upper(100, 30, kPaper);
  drawText(lower, 0, 0, "ok", kInk, 2, *font);
  drawText(upper, 0, 0, "OK", kInk, 2, *font);
  EXPECT_NE(lower.rgb, upper.rgb);
  EXPECT_LT(textWidth("iiii", 2, *font), textWidth("MMMM", 2, *font));
  // Beyond ASCII: rho has a glyph of its own.
  Image rho(40, 30, kPaper);
  drawText(rho, 0, 0, "\xCF\x81", kInk, 2, *font);
  EXPECT_GT(inkOf(rho, kPaper, kInk).pixels, 20);
}

TEST(Text, ColouredTextBlendsOverTheBackground) {
  REQUIRE_TRUETYPE(font);
  const Rgb8 ground{40, 60, 80}, red{200, 20, 20};
  Image img(200, 30, ground);
  drawText(img, 0, 0, "colliding: link6~block", red, 2, *font);
  int full = 0, between = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb8 c = img.at(x, y);
      full += c == red;
      // Every other pixel lies on the segment from the ground colour to the ink.
      if (!(c == red) && !(c == ground)) {
        ++between;
        EXPECT_TRUE(c.r >= ground.r && c.r <= red.r && c.g <= ground.g && c.g >= red.g &&
                    c.b <= ground.b && c.b >= red.b)
            << x << "," << y;
      }
    }
  EXPECT_GT(full, 50);
  EXPECT_GT(between, 50);
}

TEST(Text, MissingOrBadFontFallsBackToTheBitmapFont) {
  const fs::path missing = scratch() / "no-such-font.ttf";
  const std::shared_ptr<const Font> a = Font::load(missing);
  EXPECT_TRUE(a->isBitmap());
  EXPECT_NE(a->description().find(missing.string()), std::string::npos) << a->description();
  const fs::path junk = scratch() / "junk.ttf";
  std::ofstream(junk) << "not a font";
  const std::shared_ptr<const Font> b = Font::load(junk);
  EXPECT_TRUE(b->isBitmap());
  EXPECT_NE(b->description().find("junk.ttf"), std::string::npos) << b->description();
  // The fallback draws exactly what the bitmap font draws.
  Image via_fallback(120, 20, kPaper), via_bitmap(120, 20, kPaper);
  drawText(via_fallback, 1, 1, "Step 7: free", kInk, 2, *a);
  drawText(via_bitmap, 1, 1, "Step 7: free", kInk, 2, *Font::bitmap());
  EXPECT_EQ(via_fallback.rgb, via_bitmap.rgb);
  EXPECT_EQ(textWidth("Step 7: free", 2, *a), textWidth("Step 7: free", 2, *Font::bitmap()));
  EXPECT_GT(inkOf(via_fallback, kPaper, kInk).pixels, 50);
}

// ctest runs this suite twice: as built, and with MANIPCD_FONT naming a missing file
// (tests/render/CMakeLists.txt), where every caller of the default font gets the bitmap font.
TEST(Text, DefaultFontFollowsManipcdFont) {
  const char* env = std::getenv("MANIPCD_FONT");
  if (env && *env && !fs::exists(env)) {
    EXPECT_TRUE(defaultFont().isBitmap());
    EXPECT_NE(defaultFont().description().find(env), std::string::npos);
    Image img(100, 20, kPaper);
    drawText(img, 0, 0, "STEP 1", kInk, 1);
    EXPECT_EQ(inkOf(img, kPaper, kInk).partial, 0);
    return;
  }
  const std::shared_ptr<const Font> builtin = Font::load(builtinFontPath());
  EXPECT_EQ(defaultFont().isBitmap(), builtin->isBitmap()) << defaultFont().description();
  EXPECT_EQ(textWidth("Step 1", 2), textWidth("Step 1", 2, *builtin));
}

TEST(Text, MalformedUtf8DrawsWithoutFailing) {
  for (const std::shared_ptr<const Font>& font : {Font::load(builtinFontPath()), Font::bitmap()}) {
    Image img(200, 30, kPaper);
    const std::string text =
        "a\xFF"
        "b\xC3"
        "\xE2\x82";  // a stray byte, cut sequences
    EXPECT_NO_THROW(drawText(img, 0, 0, text, kInk, 2, *font));
    EXPECT_GT(textWidth(text, 2, *font), textWidth("ab", 2, *font));
  }
}

}  // namespace
}  // namespace manipcd::render
