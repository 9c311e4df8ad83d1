// PNG files, resizing and the bitmap font (no GL needed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "manipcd/core/error.h"
#include "render/bitmap_font.h"
#include "render/image.h"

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

TEST(BitmapFont, DrawsInkInsideItsBox) {
  Image img(100, 20, {255, 255, 255});
  const Rgb8 ink{1, 2, 3};
  drawText(img, 2, 3, "Step 42: OK", ink, 1);
  int inked = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y) == ink) {
        ++inked;
        EXPECT_GE(x, 2);
        EXPECT_LT(x, 2 + textWidth("Step 42: OK", 1));
        EXPECT_GE(y, 3);
        EXPECT_LT(y, 3 + textHeight(1));
      }
  EXPECT_GT(inked, 40);
  EXPECT_EQ(textWidth("AB", 2), 2 * 6 * 2 - 2);
  // Different strings give different ink.
  Image a(40, 10), b(40, 10);
  drawText(a, 0, 0, "0123", {255, 255, 255}, 1);
  drawText(b, 0, 0, "0128", {255, 255, 255}, 1);
  EXPECT_NE(a.rgb, b.rgb);
}

}  // namespace
}  // namespace manipcd::render
