// 8-bit RGB images: the one image type of render/ (frames, contact sheets, plots), the one PNG
// encoder and decoder, down-scaling and blitting (grids of thumbnails).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace manipcd::render {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

/// Row-major RGB, top row first (as a PNG stores it). Pixel (x, y): x to the right, y down.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  Image() = default;
  Image(int w, int h, Rgb8 fill = {});
  Rgb8 at(int x, int y) const;
  void set(int x, int y, Rgb8 c);
  /// Blends `c` over pixel (x, y) by `coverage` (0: unchanged, 255: c), as anti-aliased text and
  /// lines need; clipped to the image.
  void blend(int x, int y, Rgb8 c, std::uint8_t coverage);
  void fillRect(int x, int y, int w, int h, Rgb8 c);  ///< clipped to the image
  bool empty() const { return rgb.empty(); }
};

/// PNG bytes of `image` (libpng, 8-bit RGB, zlib level 6, no time or text chunk: the same image
/// always gives the same bytes). Throws Error for an empty image or one whose buffer does not
/// match its size.
std::string encodePng(const Image& image);

/// encodePng, then writeFileAtomic (manipcd/core/atomic_file.h): no reader, rerun or interrupted
/// run ever sees a truncated PNG. Throws Error naming the path.
void writePngAtomic(const std::filesystem::path& path, const Image& image);

/// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws Error naming the path when the file is
/// missing, truncated or not such a PNG.
Image readPng(const std::filesystem::path& path);

/// Box-filter down-scale (or nearest-neighbour up-scale) to w x h.
Image resized(const Image& image, int w, int h);

/// Copies `src` into `dst` with its top-left corner at (x, y), clipped.
void blit(Image& dst, const Image& src, int x, int y);

}  // namespace manipcd::render
