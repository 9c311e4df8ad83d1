#include "render/plot/line_plot.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "manipcd/core/error.h"

namespace manipcd::plot {

namespace {

// 3x5 glyphs, five rows of three columns, top to bottom ('#' = ink).
struct Glyph {
  char c;
  const char* rows[5];
};
constexpr Glyph kFont[] = {
    {'0', {"###", "#.#", "#.#", "#.#", "###"}}, {'1', {".#.", "##.", ".#.", ".#.", "###"}},
    {'2', {"###", "..#", "###", "#..", "###"}}, {'3', {"###", "..#", ".##", "..#", "###"}},
    {'4', {"#.#", "#.#", "###", "..#", "..#"}}, {'5', {"###", "#..", "###", "..#", "###"}},
    {'6', {"###", "#..", "###", "#.#", "###"}}, {'7', {"###", "..#", "..#", ".#.", ".#."}},
    {'8', {"###", "#.#", "###", "#.#", "###"}}, {'9', {"###", "#.#", "###", "..#", "###"}},
    {'A', {".#.", "#.#", "###", "#.#", "#.#"}}, {'B', {"##.", "#.#", "##.", "#.#", "##."}},
    {'C', {".##", "#..", "#..", "#..", ".##"}}, {'D', {"##.", "#.#", "#.#", "#.#", "##."}},
    {'E', {"###", "#..", "##.", "#..", "###"}}, {'F', {"###", "#..", "##.", "#..", "#.."}},
    {'G', {".##", "#..", "#.#", "#.#", ".##"}}, {'H', {"#.#", "#.#", "###", "#.#", "#.#"}},
    {'I', {"###", ".#.", ".#.", ".#.", "###"}}, {'J', {"..#", "..#", "..#", "#.#", ".#."}},
    {'K', {"#.#", "#.#", "##.", "#.#", "#.#"}}, {'L', {"#..", "#..", "#..", "#..", "###"}},
    {'M', {"#.#", "###", "###", "#.#", "#.#"}}, {'N', {"##.", "#.#", "#.#", "#.#", "#.#"}},
    {'O', {".#.", "#.#", "#.#", "#.#", ".#."}}, {'P', {"##.", "#.#", "##.", "#..", "#.."}},
    {'Q', {".#.", "#.#", "#.#", "##.", ".##"}}, {'R', {"##.", "#.#", "##.", "#.#", "#.#"}},
    {'S', {".##", "#..", ".#.", "..#", "##."}}, {'T', {"###", ".#.", ".#.", ".#.", ".#."}},
    {'U', {"#.#", "#.#", "#.#", "#.#", "###"}}, {'V', {"#.#", "#.#", "#.#", "#.#", ".#."}},
    {'W', {"#.#", "#.#", "###", "###", "#.#"}}, {'X', {"#.#", "#.#", ".#.", "#.#", "#.#"}},
    {'Y', {"#.#", "#.#", ".#.", ".#.", ".#."}}, {'Z', {"###", "..#", ".#.", "#..", "###"}},
    {'.', {"...", "...", "...", "...", ".#."}}, {',', {"...", "...", "...", ".#.", "#.."}},
    {'-', {"...", "...", "###", "...", "..."}}, {'+', {"...", ".#.", "###", ".#.", "..."}},
    {'%', {"#.#", "..#", ".#.", "#..", "#.#"}}, {'(', {".#.", "#..", "#..", "#..", ".#."}},
    {')', {".#.", "..#", "..#", "..#", ".#."}}, {'/', {"..#", "..#", ".#.", "#..", "#.."}},
    {'=', {"...", "###", "...", "###", "..."}}, {':', {"...", ".#.", "...", ".#.", "..."}},
};
constexpr int kScale = 2;
constexpr int kCharW = 4 * kScale, kCharH = 5 * kScale;  // advance includes one blank column

const Glyph* glyphFor(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;
}

class Canvas {
 public:
  Canvas(int w, int h) : img_{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3, 255)} {}

  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    std::uint8_t* p = &img_.rgb[(static_cast<std::size_t>(y) * img_.width + x) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) pixel(x, y, c);
  }
  // Bresenham, `thick` x `thick` pen.
  void line(int x0, int y0, int x1, int y1, Rgb c, int thick) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      rect(x0, y0, x0 + thick - 1, y0 + thick - 1, c);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y0 += sy;
      }
    }
  }
  void text(int x, int y, const std::string& s, Rgb c) {
    for (char ch : s) {
      if (const Glyph* g = glyphFor(ch))
        for (int r = 0; r < 5; ++r)
          for (int k = 0; k < 3; ++k)
            if (g->rows[r][k] == '#')
              rect(x + k * kScale, y + r * kScale, x + k * kScale + kScale - 1,
                   y + r * kScale + kScale - 1, c);
      x += kCharW;
    }
  }
  static int textWidth(const std::string& s) { return static_cast<int>(s.size()) * kCharW; }
  Image take() { return std::move(img_); }

 private:
  Image img_;
};

// Ticks at multiples of a 1/2/5 x 10^k step, about `target` of them, covering [lo, hi].
std::vector<double> niceTicks(double& lo, double& hi, int target) {
  if (hi - lo < 1e-300) {
    const double pad = std::max(std::fabs(lo) * 0.1, 1e-3);
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  lo = std::floor(lo / step + 1e-9) * step;
  hi = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> ticks;
  for (int i = 0; lo + i * step <= hi + step * 1e-9; ++i) ticks.push_back(lo + i * step);
  return ticks;
}

std::string tickLabel(double v) {
  if (std::fabs(v) < 1e-12) v = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

Image rasterise(const LinePlot& plot) {
  if (plot.width < 200 || plot.height < 150) fail("plot", "image must be at least 200 x 150");
  if (plot.series.empty()) fail("plot", "no series");
  double xlo = INFINITY, xhi = -INFINITY, ylo = 0.0, yhi = -INFINITY;
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size() || s.x.empty())
      fail("plot", "series '" + s.label + "': x and y must be non-empty and of equal size");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
        fail("plot", "series '" + s.label + "': non-finite value");
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
    }
  }
  yhi = std::max(yhi, ylo);
  const std::vector<double> xt = niceTicks(xlo, xhi, 6), yt = niceTicks(ylo, yhi, 5);

  Canvas cv(plot.width, plot.height);
  const Rgb black{0, 0, 0}, grey{220, 220, 220};
  const int left = 80, right = plot.width - 30, top = 50, bottom = plot.height - 60;
  auto px = [&](double x) {
    return left + static_cast<int>(std::lround((x - xlo) / (xhi - xlo) * (right - left)));
  };
  auto py = [&](double y) {
    return bottom - static_cast<int>(std::lround((y - ylo) / (yhi - ylo) * (bottom - top)));
  };
  // Grid and ticks.
  for (double v : xt) {
    const int x = px(v);
    cv.line(x, top, x, bottom, grey, 1);
    cv.line(x, bottom, x, bottom + 5, black, 1);
    const std::string l = tickLabel(v);
    cv.text(x - Canvas::textWidth(l) / 2, bottom + 10, l, black);
  }
  for (double v : yt) {
    const int y = py(v);
    cv.line(left, y, right, y, grey, 1);
    cv.line(left - 5, y, left, y, black, 1);
    const std::string l = tickLabel(v);
    cv.text(left - 10 - Canvas::textWidth(l), y - kCharH / 2, l, black);
  }
  cv.line(left, top, left, bottom, black, 1);
  cv.line(left, bottom, right, bottom, black, 1);
  // Labels: title centred on top, y label above the y axis, x label centred below.
  cv.text((plot.width - Canvas::textWidth(plot.title)) / 2, 12, plot.title, black);
  cv.text(10, top - 18, plot.y_label, black);
  cv.text((left + right - Canvas::textWidth(plot.x_label)) / 2, plot.height - 22, plot.x_label,
          black);
  // Series.
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i + 1 < s.x.size(); ++i)
      cv.line(px(s.x[i]), py(s.y[i]), px(s.x[i + 1]), py(s.y[i + 1]), s.color, 2);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      cv.rect(px(s.x[i]) - 3, py(s.y[i]) - 3, px(s.x[i]) + 3, py(s.y[i]) + 3, s.color);
  }
  // Legend, top right inside the axes.
  int widest = 0;
  for (const Series& s : plot.series) widest = std::max(widest, Canvas::textWidth(s.label));
  const int lw = widest + 50, lh = static_cast<int>(plot.series.size()) * 18 + 8;
  const int lx = right - lw - 8, ly = top + 8;
  cv.rect(lx, ly, lx + lw, ly + lh, Rgb{255, 255, 255});
  cv.line(lx, ly, lx + lw, ly, black, 1);
  cv.line(lx, ly + lh, lx + lw, ly + lh, black, 1);
  cv.line(lx, ly, lx, ly + lh, black, 1);
  cv.line(lx + lw, ly, lx + lw, ly + lh, black, 1);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const int y = ly + 8 + static_cast<int>(k) * 18;
    cv.line(lx + 8, y + kCharH / 2, lx + 36, y + kCharH / 2, plot.series[k].color, 2);
    cv.text(lx + 42, y, plot.series[k].label, black);
  }
  return cv.take();
}

namespace {
void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}
void flushNothing(png_structp) {}
}  // namespace

std::string encodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    fail("encodePng", "image size does not match its pixel buffer");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) fail("encodePng", "png_create_write_struct failed");
  png_infop info = png_create_info_struct(png);
  std::string out;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    fail("encodePng", "libpng failed");
  }
  png_set_write_fn(png, &out, appendBytes, flushNothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(&image.rgb[static_cast<std::size_t>(y) * image.width * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace manipcd::plot
