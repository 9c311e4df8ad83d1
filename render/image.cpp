#include "render/image.h"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <string>

#include "manipcd/core/atomic_file.h"
#include "manipcd/core/error.h"

namespace manipcd::render {

Image::Image(int w, int h, Rgb8 fill) : width(w), height(h), rgb(std::size_t(w) * h * 3) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb8 Image::at(int x, int y) const {
  const std::size_t i = (std::size_t(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb8 c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (std::size_t(y) * width + x) * 3;
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

void Image::blend(int x, int y, Rgb8 c, std::uint8_t coverage) {
  if (coverage == 0 || x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (std::size_t(y) * width + x) * 3;
  const unsigned a = coverage;
  // Straight in the sRGB values, no gamma correction: dark ink on a light ground comes out a
  // little heavier than a linear-light blend would make it, which suits small text.
  auto mix = [a](std::uint8_t under, std::uint8_t over) {
    return static_cast<std::uint8_t>((under * (255 - a) + over * a + 127) / 255);
  };
  rgb[i] = mix(rgb[i], c.r);
  rgb[i + 1] = mix(rgb[i + 1], c.g);
  rgb[i + 2] = mix(rgb[i + 2], c.b);
}

void Image::fillRect(int x, int y, int w, int h, Rgb8 c) {
  for (int yy = std::max(0, y); yy < std::min(height, y + h); ++yy)
    for (int xx = std::max(0, x); xx < std::min(width, x + w); ++xx) set(xx, yy, c);
}

namespace {

// libpng's default handlers print to stderr; ours stay quiet and let the caller report.
[[noreturn]] void pngError(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void pngWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

}  // namespace

namespace {

// Called by libpng for every chunk of encoded bytes: they go to the std::string behind io_ptr.
void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}
void flushNothing(png_structp) {}

// Encodes into `out`; false when libpng fails. Apart from encodePng because libpng reports
// errors by longjmp: nothing with a destructor may live between the setjmp and the calls that
// jump back to it, so `out` is owned by the caller.
bool encodeInto(const Image& image, std::string& out) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  volatile bool ok = png && info;
  if (ok && setjmp(png_jmpbuf(png)) == 0) {
    png_set_write_fn(png, &out, appendBytes, flushNothing);
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
                 static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y)
      png_write_row(png, image.rgb.data() + std::size_t(y) * image.width * 3);
    png_write_end(png, info);
  } else {
    ok = false;
  }
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  return ok;
}

}  // namespace

std::string encodePng(const Image& image) {
  if (image.empty() || image.width <= 0 || image.height <= 0)
    fail("encodePng", "refusing to encode an empty image");
  if (image.rgb.size() != std::size_t(image.width) * image.height * 3)
    fail("encodePng", "image size does not match its pixel buffer");
  std::string out;
  if (!encodeInto(image, out)) fail("encodePng", "libpng failed");
  return out;
}

void writePngAtomic(const std::filesystem::path& path, const Image& image) {
  // Checked here too so that the error names the file, as every output error does.
  if (image.empty()) fail(path.string(), "refusing to write an empty image");
  writeFileAtomic(path, encodePng(image));
}

Image readPng(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(src.c_str(), "rb"));
  if (!f) fail(src, "cannot open PNG");
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    fail(src, "not a PNG file");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(png ? &png : nullptr, nullptr, nullptr);
    fail(src, "libpng could not start");
  }
  // libpng reports errors by longjmp back to the setjmp below; everything with a destructor is
  // declared before it.
  png_uint_32 w = 0, h = 0;
  int depth = 0, color = 0;
  std::vector<std::uint8_t> data;
  volatile bool ok = false;
  if (setjmp(png_jmpbuf(png)) == 0) {
    png_init_io(png, f.get());
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    png_get_IHDR(png, info, &w, &h, &depth, &color, nullptr, nullptr, nullptr);
    if (depth == 8 && (color == PNG_COLOR_TYPE_RGB || color == PNG_COLOR_TYPE_RGBA)) {
      const std::size_t channels = color == PNG_COLOR_TYPE_RGBA ? 4 : 3;
      data.resize(std::size_t(w) * h * channels);
      for (png_uint_32 y = 0; y < h; ++y)
        png_read_row(png, data.data() + y * w * channels, nullptr);
      png_read_end(png, nullptr);
      ok = true;
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) fail(src, "truncated PNG or not 8-bit RGB/RGBA");
  Image out(static_cast<int>(w), static_cast<int>(h));
  const std::size_t channels = data.size() / (std::size_t(w) * h);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c) out.rgb[i * 3 + c] = data[i * channels + c];
  return out;
}

Image resized(const Image& image, int w, int h) {
  Image out(w, h);
  for (int y = 0; y < h; ++y) {
    const int y0 = y * image.height / h, y1 = std::max(y0 + 1, (y + 1) * image.height / h);
    for (int x = 0; x < w; ++x) {
      const int x0 = x * image.width / w, x1 = std::max(x0 + 1, (x + 1) * image.width / w);
      unsigned sum[3] = {0, 0, 0};
      for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx) {
          const Rgb8 c = image.at(xx, yy);
          sum[0] += c.r;
          sum[1] += c.g;
          sum[2] += c.b;
        }
      const unsigned n = unsigned((y1 - y0) * (x1 - x0));
      out.set(x, y,
              {std::uint8_t((sum[0] + n / 2) / n), std::uint8_t((sum[1] + n / 2) / n),
               std::uint8_t((sum[2] + n / 2) / n)});
    }
  }
  return out;
}

void blit(Image& dst, const Image& src, int x, int y) {
  for (int yy = 0; yy < src.height; ++yy)
    for (int xx = 0; xx < src.width; ++xx) dst.set(x + xx, y + yy, src.at(xx, yy));
}

}  // namespace manipcd::render
