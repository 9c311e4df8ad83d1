#include "render/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "manipcd/core/error.h"
#include "render/text.h"

namespace manipcd::render {

namespace {

constexpr int kTextScale = 2;
constexpr double kLineRadius = 1.0;    // series lines 2 pixels wide
constexpr double kMarkerRadius = 3.5;  // markers 7 pixels across
constexpr Rgb8 kBlack{0, 0, 0}, kGrey{220, 220, 220}, kWhite{255, 255, 255};

int textW(const std::string& s) { return textWidth(s, kTextScale); }
int textH() { return textHeight(kTextScale); }
void text(Image& img, int x, int y, const std::string& s) {
  drawText(img, x, y, s, kBlack, kTextScale);
}

// Axis-parallel rules (axes, grid, ticks, frames) are whole pixels: crisp, no anti-aliasing.
void hline(Image& img, int x0, int x1, int y, Rgb8 c) {
  img.fillRect(std::min(x0, x1), y, std::abs(x1 - x0) + 1, 1, c);
}
void vline(Image& img, int x, int y0, int y1, Rgb8 c) {
  img.fillRect(x, std::min(y0, y1), 1, std::abs(y1 - y0) + 1, c);
}
void frame(Image& img, int x0, int y0, int x1, int y1) {
  hline(img, x0, x1, y0, kBlack);
  hline(img, x0, x1, y1, kBlack);
  vline(img, x0, y0, y1, kBlack);
  vline(img, x1, y0, y1, kBlack);
}

// A point in pixel coordinates (pixel (i, j) covers [i, i + 1) x [j, j + 1)).
struct Px {
  double x, y;
};

double distanceToSegment(Px p, Px a, Px b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

// Anti-aliased stroke of a round pen of radius `r` along the polyline `pts` (one point: a
// disc). A pixel is fully covered when its centre lies within r - 1/2 of the path, not at all
// beyond r + 1/2, linearly in between (about the area of the pixel inside the pen). Its
// coverage is the maximum over the segments, blended once, so that joints are not painted
// twice.
void stroke(Image& img, const std::vector<Px>& pts, double r, Rgb8 c) {
  if (pts.empty()) return;
  double lo_x = pts[0].x, hi_x = lo_x, lo_y = pts[0].y, hi_y = lo_y;
  for (const Px& p : pts) {
    lo_x = std::min(lo_x, p.x);
    hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y);
    hi_y = std::max(hi_y, p.y);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(lo_x - r - 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo_y - r - 1)));
  const int x1 = std::min(img.width, static_cast<int>(std::ceil(hi_x + r + 1)));
  const int y1 = std::min(img.height, static_cast<int>(std::ceil(hi_y + r + 1)));
  if (x0 >= x1 || y0 >= y1) return;
  const int w = x1 - x0;
  std::vector<float> cover(std::size_t(w) * (y1 - y0), 0.0f);
  const std::size_t segments = pts.size() == 1 ? 1 : pts.size() - 1;
  for (std::size_t k = 0; k < segments; ++k) {
    const Px a = pts[k], b = pts[std::min(k + 1, pts.size() - 1)];
    const int sx0 = std::max(x0, static_cast<int>(std::floor(std::min(a.x, b.x) - r - 1)));
    const int sx1 = std::min(x1, static_cast<int>(std::ceil(std::max(a.x, b.x) + r + 1)));
    const int sy0 = std::max(y0, static_cast<int>(std::floor(std::min(a.y, b.y) - r - 1)));
    const int sy1 = std::min(y1, static_cast<int>(std::ceil(std::max(a.y, b.y) + r + 1)));
    for (int y = sy0; y < sy1; ++y)
      for (int x = sx0; x < sx1; ++x) {
        const double d = distanceToSegment({x + 0.5, y + 0.5}, a, b);
        float& cv = cover[std::size_t(y - y0) * w + (x - x0)];
        cv = std::max(cv, static_cast<float>(std::clamp(r + 0.5 - d, 0.0, 1.0)));
      }
  }
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      img.blend(x, y, c,
                static_cast<std::uint8_t>(
                    std::lround(255.0f * cover[std::size_t(y - y0) * w + (x - x0)])));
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

// The plot area in pixels and the data range it shows; a value's pixel coordinates put the
// range's ends on the centres of the axes' pixel rows and columns.
struct Axes {
  int left, right, top, bottom;
  double xlo, xhi, ylo, yhi;
  double x(double v) const { return left + 0.5 + (v - xlo) / (xhi - xlo) * (right - left); }
  double y(double v) const { return bottom + 0.5 - (v - ylo) / (yhi - ylo) * (bottom - top); }
};

// The range of every series (y always includes 0); throws for a bad series.
Axes dataRange(const LinePlot& plot) {
  Axes a{0, 0, 0, 0, INFINITY, -INFINITY, 0.0, -INFINITY};
  for (const Series& s : plot.series) {
    if (s.x.size() != s.y.size() || s.x.empty())
      fail("plot", "series '" + s.label + "': x and y must be non-empty and of equal size");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
        fail("plot", "series '" + s.label + "': non-finite value");
      a.xlo = std::min(a.xlo, s.x[i]);
      a.xhi = std::max(a.xhi, s.x[i]);
      a.ylo = std::min(a.ylo, s.y[i]);
      a.yhi = std::max(a.yhi, s.y[i]);
    }
  }
  a.yhi = std::max(a.yhi, a.ylo);
  return a;
}

// Grid lines, tick marks and their labels, then the two axes over the grid.
void drawAxes(Image& img, const Axes& a, const std::vector<double>& xt,
              const std::vector<double>& yt) {
  for (double v : xt) {
    const int x = static_cast<int>(std::floor(a.x(v)));
    vline(img, x, a.top, a.bottom, kGrey);
    vline(img, x, a.bottom, a.bottom + 5, kBlack);
    const std::string l = tickLabel(v);
    text(img, x - textW(l) / 2, a.bottom + 8, l);
  }
  for (double v : yt) {
    const int y = static_cast<int>(std::floor(a.y(v)));
    hline(img, a.left, a.right, y, kGrey);
    hline(img, a.left - 5, a.left, y, kBlack);
    const std::string l = tickLabel(v);
    text(img, a.left - 10 - textW(l), y - textH() / 2, l);
  }
  vline(img, a.left, a.top, a.bottom, kBlack);
  hline(img, a.left, a.right, a.bottom, kBlack);
}

// Every series as an anti-aliased line, then its markers on top.
void drawSeries(Image& img, const Axes& a, const std::vector<Series>& series) {
  for (const Series& s : series) {
    std::vector<Px> pts;
    for (std::size_t i = 0; i < s.x.size(); ++i) pts.push_back({a.x(s.x[i]), a.y(s.y[i])});
    stroke(img, pts, kLineRadius, s.color);
    for (const Px& p : pts) stroke(img, {p}, kMarkerRadius, s.color);
  }
}

// How much of the series a w x h box at (x, y) would hide: their points, and points every
// 2 pixels along their segments, inside it.
int hiddenBy(const Axes& a, const std::vector<Series>& series, int x, int y, int w, int h) {
  int n = 0;
  auto count = [&](double px, double py) { n += px >= x && px <= x + w && py >= y && py <= y + h; };
  for (const Series& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double x0 = a.x(s.x[i]), y0 = a.y(s.y[i]);
      count(x0, y0);
      if (i + 1 == s.x.size()) break;
      const double x1 = a.x(s.x[i + 1]), y1 = a.y(s.y[i + 1]);
      const int steps = static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 2.0);
      for (int k = 1; k < steps; ++k) count(x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps);
    }
  return n;
}

// The legend box in the corner of the axes where it hides the least of the series (top right
// first on a tie, then top left, bottom right, bottom left), listing only the labelled series.
void drawLegend(Image& img, const Axes& a, const std::vector<Series>& series) {
  std::vector<const Series*> listed;
  int widest = 0;
  for (const Series& s : series)
    if (!s.label.empty()) {
      listed.push_back(&s);
      widest = std::max(widest, textW(s.label));
    }
  if (listed.empty()) return;
  const int row_h = textH() + 4;
  const int lw = widest + 52, lh = static_cast<int>(listed.size()) * row_h + 10;
  const int corners[4][2] = {{a.right - lw - 8, a.top + 8},
                             {a.left + 8, a.top + 8},
                             {a.right - lw - 8, a.bottom - lh - 8},
                             {a.left + 8, a.bottom - lh - 8}};
  int lx = corners[0][0], ly = corners[0][1], least = hiddenBy(a, series, lx, ly, lw, lh);
  for (const auto& c : corners) {
    const int n = hiddenBy(a, series, c[0], c[1], lw, lh);
    if (n < least) {
      lx = c[0];
      ly = c[1];
      least = n;
    }
  }
  img.fillRect(lx, ly, lw + 1, lh + 1, kWhite);
  frame(img, lx, ly, lx + lw, ly + lh);
  for (std::size_t k = 0; k < listed.size(); ++k) {
    const int y = ly + 6 + static_cast<int>(k) * row_h;
    const double mid = y + textH() / 2.0;
    stroke(img, {{lx + 8.0, mid}, {lx + 36.0, mid}}, kLineRadius, listed[k]->color);
    stroke(img, {{lx + 22.0, mid}}, kMarkerRadius, listed[k]->color);
    text(img, lx + 44, y, listed[k]->label);
  }
}

}  // namespace

Image rasterise(const LinePlot& plot) {
  if (plot.width < 200 || plot.height < 150) fail("plot", "image must be at least 200 x 150");
  if (plot.series.empty()) fail("plot", "no series");
  Axes a = dataRange(plot);
  const std::vector<double> xt = niceTicks(a.xlo, a.xhi, 6), yt = niceTicks(a.ylo, a.yhi, 5);
  // Rows from the top: title, y label, plot area; below it: tick labels, x label. The left
  // margin grows with the widest y tick label so that none is cut at the edge.
  const int th = textH(), title_y = 10, y_label_y = title_y + th + 4;
  int widest_y = 0;
  for (double v : yt) widest_y = std::max(widest_y, textW(tickLabel(v)));
  a.left = std::max(80, widest_y + 24);
  a.right = plot.width - 30;
  a.top = y_label_y + th + th / 2 + 4;  // the top y tick label reaches th / 2 above it
  a.bottom = std::max(a.top + 10, plot.height - 10 - th - 6 - th - 8);

  Image img(plot.width, plot.height, kWhite);
  drawAxes(img, a, xt, yt);
  text(img, (plot.width - textW(plot.title)) / 2, title_y, plot.title);
  text(img, 10, y_label_y, plot.y_label);
  text(img, (a.left + a.right - textW(plot.x_label)) / 2, plot.height - 10 - th, plot.x_label);
  drawSeries(img, a, plot.series);
  drawLegend(img, a, plot.series);
  return img;
}

}  // namespace manipcd::render
