#pragma once
// A figure description (axes, series with optional error bars, marker lines) rendered by PLplot's
// cairo drivers to PNG, SVG or PDF. Only the description is ours; drawing is PLplot's.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace grancorr::analyze {

struct Series {
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> yerr;  // optional symmetric error bars (same size as y)
  std::string label;
  bool points = false;  // markers instead of a line
  bool dashed = false;
  bool joined = false;  // points: also joined by a line (in the order given)
};

struct MarkerLine {
  double at = 0.0;
  bool vertical = true;
  std::string label;
};

struct Figure {
  std::string title;
  std::string xlabel;  // UTF-8 (ℓ, ξ, θ ...); PLplot escapes #u/#d for super-/subscripts
  std::string ylabel;
  bool log_y = false;     // plot log10 y (non-positive values are dropped)
  bool polar = false;     // series are (θ, r): drawn as r(θ) in the plane, θ over [0, 2π) by π-periodicity
  double pad_x = 0.0;     // margin left and right, a fraction of the x range (points off the frame)
  double headroom = 0.0;  // extra room on top, a fraction of the y range (the legend above the data)
  std::vector<Series> series;
  std::vector<MarkerLine> markers;
};

// Where the data went in a rendered figure: the plot box in pixels (origin at the top left) and
// the data range it spans (log10 of y for a log_y figure). For tests that look for a known point.
struct PlotFrame {
  double left = 0.0, right = 0.0, top = 0.0, bottom = 0.0;
  double xmin = 0.0, xmax = 1.0, ymin = 0.0, ymax = 1.0;
  // Pixel (column, row) of a data point (y as given: the log is taken here for log_y figures).
  [[nodiscard]] std::array<double, 2> pixel(double x, double y, bool log_y) const;
};

// The RGB colour of the s-th series of a figure (the palette repeats after 8).
[[nodiscard]] std::array<int, 3> series_colour(std::size_t s);

// True when some series has a finite point to draw (what render_figure would otherwise refuse).
[[nodiscard]] bool has_data(const Figure& figure);

// Writes `path` (format from the extension: .png, .svg, .pdf) at width × height pixels/points.
// Written to a temporary beside it and renamed. Throws std::runtime_error naming the path.
PlotFrame render_figure(const Figure& figure, const std::string& path, int width = 800, int height = 600);

}  // namespace grancorr::analyze
