// A small deterministic line-plot rasteriser (axes, ticks, series, legend) for the reports of
// bench (Fig.-4 plots) and validate (sampling-density study). It draws into render's Image with
// render's bitmap font; encodePng / writePngAtomic (image.h) make the file.
#pragma once

#include <string>
#include <vector>

#include "render/image.h"

namespace manipcd::render {

/// One polyline with square markers at its points (x and y of equal size, finite). A series
/// with an empty label is drawn but left out of the legend: a quantity drawn as several pieces
/// (bench's runs of colliding iterations) labels its first piece only.
struct Series {
  std::string label;
  std::vector<double> x, y;
  Rgb8 color;
};

/// Text is drawn in the bitmap font of bitmap_font.h at scale 2 (upper case: lower-case letters
/// are shown upper case, characters the font lacks as '?').
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 800, height = 500;  ///< pixels
};

/// Draws the plot: white background, axes with "nice" ticks (1, 2, 5 x 10^k) covering the data
/// (y always includes 0), the series as 2-pixel lines with markers, a legend of the labelled
/// series at the top right. The same input always gives the same pixels. Throws Error for an
/// empty plot, a series with mismatched or non-finite values, or a size below 200 x 150.
Image rasterise(const LinePlot& plot);

}  // namespace manipcd::render
