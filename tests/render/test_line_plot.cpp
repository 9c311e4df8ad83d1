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

// A slanted series is drawn with coverage: besides its own colour it leaves a fringe of pixels
// blended between it and the white ground, while grid and axes stay whole pixels.
TEST(LinePlot, SeriesAreAntiAliasedRulesAreCrisp) {
  const Rgb8 blue{0, 0, 200};
  LinePlot p;
  p.series = {{"", {0, 10}, {0, 7}, blue}};
  const Image img = rasterise(p);
  int full = 0, fringe = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb8 c = img.at(x, y);
      full += c == blue;
      // white * (1 - a) + blue * a, 0 < a < 1: equal red and green, more blue than either
      fringe += c.r == c.g && c.r > 0 && c.r < 255 && c.b > c.r && c.b < 255 && c.b >= 200;
    }
  EXPECT_GT(full, 500);
  EXPECT_GT(fringe, 500);
  // The y axis: a column of pure black from the top of the plot area to the bottom, with pure
  // white (or the grid's grey) beside it wherever no series, tick or label is near.
  int axis_x = -1;
  for (int x = 0; x < img.width / 2 && axis_x < 0; ++x) {
    int black = 0;
    for (int y = 0; y < img.height; ++y) black += img.at(x, y) == (Rgb8{0, 0, 0});
    if (black > img.height / 2) axis_x = x;
  }
  ASSERT_GE(axis_x, 0);
  for (int y = img.height / 4; y < img.height / 2; ++y) {
    const Rgb8 right = img.at(axis_x + 1, y);
    EXPECT_TRUE(right == (Rgb8{255, 255, 255}) || right == (Rgb8{220, 220, 220}) ||
                right == (Rgb8{0, 0, 0}))
        << y;
  }
}

// The legend goes to a corner the data leave free: a curve rising to the top right pushes it to
// the top left.
TEST(LinePlot, LegendAvoidsTheData) {
  const Rgb8 blue{31, 119, 180}, black{0, 0, 0};
  LinePlot p;
  p.series = {{"rising", {0, 10}, {0, 1}, blue}};
  const Image img = rasterise(p);
  // No title or axis labels: black right of the y axis and above the middle is the legend's
  // frame and label only.
  const int y0 = 0, y1 = img.height / 2, mid = img.width / 2;
  EXPECT_GT(countColor(img, black, 100, y0, mid, y1), 40);
  EXPECT_EQ(countColor(img, black, mid, y0, img.width - 40, y1), 0);
  // Falling, the curve leaves the top right free, where the legend then stays.
  p.series[0].y = {1, 0};
  const Image fall = rasterise(p);
  EXPECT_EQ(countColor(fall, black, 100, y0, mid, y1), 0);
  EXPECT_GT(countColor(fall, black, mid, y0, fall.width - 40, y1), 40);
}

// Without FreeType or its font the plot still comes out, its text in the bitmap font.
TEST(LinePlot, TextInEitherFont) {
  LinePlot p;
  p.title = "Sampling density (20000 configurations)";
  p.x_label = "Covering radius rho (mm)";
  p.y_label = "% of configurations";
  p.series = {{"points: false negatives", {2, 4, 8}, {0.3, 0.7, 1.9}, {200, 30, 30}}};
  const Image img = rasterise(p);
  // The title row holds ink, centred: as much of it left of the middle as right of it.
  int left = 0, right = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y).r < 128) (x < img.width / 2 ? left : right)++;
  EXPECT_GT(left + right, 200);
  EXPECT_NEAR(left, right, 0.25 * (left + right));
}

}  // namespace
}  // namespace manipcd::render
