#pragma once
// Several figures on one page, in a grid of rows × cols panels filled row by row. Each panel is
// drawn by render_figure (figure.hpp) at its share of the page, so it looks as that figure does
// alone; the page is assembled with cairo (PNG, or SVG/PDF holding the panels as images).
#include <string>
#include <vector>

#include "grancorr/analyze/pictures/figure.hpp"

namespace grancorr::analyze {

// Writes `path` (.png, .svg or .pdf) of width × height; written to a temporary and renamed, so
// an error leaves nothing. A title, if any, takes a strip across the top. Throws std::runtime_error
// naming the path (or std::invalid_argument when the grid cannot hold the figures).
void render_panels(const std::vector<Figure>& figures, int rows, int cols, const std::string& path, int width,
                   int height, const std::string& title = "");

// The grid for n panels: as square as possible, wider than tall.
struct Grid {
  int rows = 1, cols = 1;
};
[[nodiscard]] Grid panel_grid(std::size_t n);

}  // namespace grancorr::analyze
