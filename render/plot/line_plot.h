// A small deterministic line-plot rasteriser (axes, ticks, series, legend) and a PNG encoder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace manipcd::plot {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// One polyline with square markers at its points (x and y of equal size, finite).
struct Series {
  std::string label;
  std::vector<double> x, y;
  Rgb color;
};

/// Text is drawn in a built-in 3x5 pixel font scaled by 2, upper case only (lower case letters
/// are shown upper case; characters outside A-Z 0-9 . , - + % ( ) / = : and space show blank).
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 800, height = 500;  ///< pixels
};

/// An 8-bit RGB image, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3
};

/// Draws the plot: white background, axes with "nice" ticks (1, 2, 5 x 10^k) covering the data
/// (y always includes 0), the series as 2-pixel lines with markers, a legend at the top right.
/// The same input always gives the same pixels. Throws Error for an empty plot, a series with
/// mismatched or non-finite values, or a size below 200 x 150.
Image rasterise(const LinePlot& plot);

/// PNG bytes (libpng, 8-bit RGB, no time chunk: deterministic).
std::string encodePng(const Image& image);

}  // namespace manipcd::plot
