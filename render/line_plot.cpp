#include "render/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "manipcd/core/error.h"
#include "render/bitmap_font.h"

namespace manipcd::render {

namespace {

constexpr int kTextScale = 2;
constexpr int kTextH = textHeight(kTextScale);
constexpr Rgb8 kBlack{0, 0, 0}, kGrey{220, 220, 220}, kWhite{255, 255, 255};

int textW(const std::string& s) { return textWidth(s, kTextScale); }
void text(Image& img, int x, int y, const std::string& s) {
  drawText(img, x, y, s, kBlack, kTextScale);
}

// Bresenham with a `thick` x `thick` pen (its top-left corner on the line).
void line(Image& img, int x0, int y0, int x1, int y1, Rgb8 c, int thick) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    img.fillRect(x0, y0, thick, thick, c);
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

void frame(Image& img, int x0, int y0, int x1, int y1) {
  line(img, x0, y0, x1, y0, kBlack, 1);
  line(img, x0, y1, x1, y1, kBlack, 1);
  line(img, x0, y0, x0, y1, kBlack, 1);
  line(img, x1, y0, x1, y1, kBlack, 1);
}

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

// The legend box at the top right inside the axes, listing only the labelled series.
void drawLegend(Image& img, const std::vector<Series>& series, int right, int top) {
  std::vector<const Series*> listed;
  int widest = 0;
  for (const Series& s : series)
    if (!s.label.empty()) {
      listed.push_back(&s);
      widest = std::max(widest, textW(s.label));
    }
  if (listed.empty()) return;
  const int row_h = kTextH + 6;
  const int lw = widest + 50, lh = static_cast<int>(listed.size()) * row_h + 8;
  const int lx = right - lw - 8, ly = top + 8;
  img.fillRect(lx, ly, lw + 1, lh + 1, kWhite);
  frame(img, lx, ly, lx + lw, ly + lh);
  for (std::size_t k = 0; k < listed.size(); ++k) {
    const int y = ly + 7 + static_cast<int>(k) * row_h;
    line(img, lx + 8, y + kTextH / 2, lx + 36, y + kTextH / 2, listed[k]->color, 2);
    text(img, lx + 42, y, listed[k]->label);
  }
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

  Image img(plot.width, plot.height, kWhite);
  // The left margin grows with the widest y tick label so that none is cut at the edge.
  int widest_y = 0;
  for (double v : yt) widest_y = std::max(widest_y, textW(tickLabel(v)));
  const int left = std::max(80, widest_y + 24), right = plot.width - 30, top = 50,
            bottom = plot.height - 60;
  auto px = [&](double x) {
    return left + static_cast<int>(std::lround((x - xlo) / (xhi - xlo) * (right - left)));
  };
  auto py = [&](double y) {
    return bottom - static_cast<int>(std::lround((y - ylo) / (yhi - ylo) * (bottom - top)));
  };
  // Grid and ticks.
  for (double v : xt) {
    const int x = px(v);
    line(img, x, top, x, bottom, kGrey, 1);
    line(img, x, bottom, x, bottom + 5, kBlack, 1);
    const std::string l = tickLabel(v);
    text(img, x - textW(l) / 2, bottom + 10, l);
  }
  for (double v : yt) {
    const int y = py(v);
    line(img, left, y, right, y, kGrey, 1);
    line(img, left - 5, y, left, y, kBlack, 1);
    const std::string l = tickLabel(v);
    text(img, left - 10 - textW(l), y - kTextH / 2, l);
  }
  line(img, left, top, left, bottom, kBlack, 1);
  line(img, left, bottom, right, bottom, kBlack, 1);
  // Labels: title centred on top, y label above the y axis, x label centred below.
  text(img, (plot.width - textW(plot.title)) / 2, 12, plot.title);
  text(img, 10, top - kTextH - 6, plot.y_label);
  text(img, (left + right - textW(plot.x_label)) / 2, plot.height - kTextH - 10, plot.x_label);
  // Series.
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i + 1 < s.x.size(); ++i)
      line(img, px(s.x[i]), py(s.y[i]), px(s.x[i + 1]), py(s.y[i + 1]), s.color, 2);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      img.fillRect(px(s.x[i]) - 3, py(s.y[i]) - 3, 7, 7, s.color);
  }
  drawLegend(img, plot.series, right, top);
  return img;
}

}  // namespace manipcd::render
