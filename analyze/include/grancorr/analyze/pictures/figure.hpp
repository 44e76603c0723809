#pragma once
// A figure description (axes, series with optional error bars or bands, marker lines) rendered by
// PLplot's cairo drivers to PNG, SVG or PDF. Only the description is ours; drawing is PLplot's.
// Ranges come from the data series: model series (fits, e^(−ℓ/ξ) lines) are drawn clipped to them
// and never widen them, so a steep model line cannot stretch an axis over tens of decades.
#include <array>
#include <cstddef>
#include <limits>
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
  // Added after the first members so that positional initialisers {x, y, yerr, label, ...} stay valid.
  bool model = false;  // a fit or model line: clipped to the data's range, does not set it
  bool band = false;   // yerr drawn as a shaded, semi-transparent band (y ± yerr) instead of bars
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
  // Fixed axis ranges (x, and y as given, not its log). NaN: from the data series (and the pads).
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
  // log_y: the axis spans at most this many decades below the data's top (0: no limit). Points below
  // the floor (e.g. |C| at a sign change) are clipped, not allowed to stretch the axis.
  double max_decades = 0.0;
};

// A figure and the file name it is written under (without extension, e.g. "batch_xi_nu").
struct NamedFigure {
  std::string name;
  Figure figure;
};

// Where the data went in a rendered figure: the plot box in pixels (origin at the top left) and
// the data range it spans (log10 of y for a log_y figure). For tests that look for a known point.
struct PlotFrame {
  double left = 0.0, right = 0.0, top = 0.0, bottom = 0.0;
  double xmin = 0.0, xmax = 1.0, ymin = 0.0, ymax = 1.0;
  // The labelled ticks, in the frame's coordinates (log10 of y for a log_y figure: the decades).
  std::vector<double> x_labels, y_labels;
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

// The drawing of render_figure on a PLplot stream already open, for figures of several panels:
// the caller sets the background (plscolbg) and subpages (plssub / plstar) before plinit, then
// calls pladv(k) and this for each panel. It draws into the current subpage (the viewport is set
// inside it, leaving room for the labels) and sets the colour-map-0 slots it uses (1..10).
// page_width × page_height is the page in pixels, for the returned frame. Throws std::runtime_error
// (naming `what`) when the figure has no finite data.
PlotFrame draw_figure_in_current_subpage(const Figure& figure, int page_width, int page_height,
                                         const std::string& what = "figure");

}  // namespace grancorr::analyze
