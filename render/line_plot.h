// A small deterministic line-plot rasteriser (axes, ticks, series, legend) for the reports of
// bench (Fig.-4 plots) and validate (sampling-density study). It draws into render's Image with
// render's text (text.h); encodePng / writePngAtomic (image.h) make the file.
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

/// Text is drawn by text.h's drawText at scale 2 in its default font (DejaVu Sans through
/// FreeType; the 5x7 bitmap font, upper case only, where that is missing).
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 800, height = 500;  ///< pixels
};

/// Draws the plot: white background, axes with "nice" ticks (1, 2, 5 x 10^k) covering the data
/// (y always includes 0), the series as anti-aliased 2-pixel lines with round markers 7 pixels
/// across, a legend of the labelled series in the corner where it hides the least of them (top
/// right when that hides nothing); grid, axes and ticks are whole
/// pixels. The same input and font always give the same pixels. Throws Error for an empty plot,
/// a series with mismatched or non-finite values, or a size below 200 x 150.
Image rasterise(const LinePlot& plot);

}  // namespace manipcd::render
