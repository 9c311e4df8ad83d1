// The line plots of bench and validate: deterministic pixels, the legend, bad input.
#include <gtest/gtest.h>

#include "manipcd/core/error.h"
#include "render/line_plot.h"

namespace manipcd::render {
namespace {

int countColor(const Image& img, Rgb8 c, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += img.at(x, y) == c;
  return n;
}

TEST(LinePlot, DeterministicPixelsAndPng) {
  LinePlot p;
  p.title = "Test plot";
  p.x_label = "x (mm)";
  p.y_label = "%";
  p.series = {{"a", {1, 2, 3}, {0.5, 0.2, 0.1}, {200, 0, 0}},
              {"b", {1, 2, 3}, {1.0, 0.8, 0.3}, {0, 0, 200}}};
  const Image a = rasterise(p), b = rasterise(p);
  EXPECT_EQ(a.width, 800);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(encodePng(a), encodePng(b));
  // Both series' colours are drawn.
  EXPECT_GT(countColor(a, {200, 0, 0}, 0, 0, a.width, a.height), 100);
  EXPECT_GT(countColor(a, {0, 0, 200}, 0, 0, a.width, a.height), 100);
  p.series[0].y.pop_back();
  EXPECT_THROW(rasterise(p), Error);
}

// Bench draws its colliding iterations as one series per run of steps, only the first labelled:
// the legend lists that one entry, not one (unlabelled) entry per run.
TEST(LinePlot, UnlabelledSeriesStayOutOfTheLegend) {
  const Rgb8 red{214, 39, 40}, blue{31, 119, 180};
  // The curve falls from the top left, the runs lie on y = 0: the top right quadrant holds only
  // the grid and the legend, which is drawn last.
  const Series curve{"time", {0, 10}, {1, 0}, blue};
  LinePlot one, three;
  one.series = three.series = {curve, {"colliding", {2, 3}, {0, 0}, red}};
  three.series.push_back({"", {5, 6}, {0, 0}, red});
  three.series.push_back({"", {8, 9}, {0, 0}, red});
  const Image a = rasterise(one), b = rasterise(three);
  const int x0 = a.width / 2, y1 = a.height / 2;
  // The legend's red sample is there, and the quadrant is the same pixel for pixel.
  EXPECT_GT(countColor(a, red, x0, 0, a.width, y1), 20);
  EXPECT_EQ(countColor(b, red, x0, 0, b.width, y1), countColor(a, red, x0, 0, a.width, y1));
  for (int y = 0; y < y1; ++y)
    for (int x = x0; x < a.width; ++x) ASSERT_EQ(a.at(x, y), b.at(x, y)) << x << ", " << y;
  // Nothing labelled: no legend box at all (the quadrant holds no black frame line of it).
  LinePlot none;
  none.series = {{"", {0, 10}, {1, 0}, blue}};
  const Image c = rasterise(none);
  EXPECT_LT(countColor(c, {0, 0, 0}, x0, 60, c.width - 40, y1), 10);
}

}  // namespace
}  // namespace manipcd::render
