#pragma once
// A figure description (axes, series with optional error bars, marker lines) rendered by PLplot's
// cairo drivers to PNG, SVG or PDF. Only the description is ours; drawing is PLplot's.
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
  bool log_y = false;  // plot log10 y (non-positive values are dropped)
  bool polar = false;  // series are (θ, r): drawn as r(θ) in the plane, θ over [0, 2π) by π-periodicity
  std::vector<Series> series;
  std::vector<MarkerLine> markers;
};

// Writes `path` (format from the extension: .png, .svg, .pdf) at width × height pixels/points.
// Written to a temporary beside it and renamed. Throws std::runtime_error naming the path.
void render_figure(const Figure& figure, const std::string& path, int width = 800, int height = 600);

}  // namespace grancorr::analyze
