#include "grancorr/analyze/pictures/panels.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace grancorr::analyze {

namespace fs = std::filesystem;

namespace {

std::string extension_of(const std::string& path) {
  auto ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Removes a directory when it goes out of scope (the panels drawn on the way).
struct Scratch {
  fs::path dir;
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

Grid panel_grid(std::size_t n) {
  Grid g;
  g.cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
  g.rows = std::max(1, static_cast<int>((n + static_cast<std::size_t>(g.cols) - 1) / static_cast<std::size_t>(g.cols)));
  return g;
}

void render_panels(const std::vector<Figure>& figures, int rows, int cols, const std::string& path, int width,
                   int height, const std::string& title) {
  if (rows < 1 || cols < 1 || figures.empty() || figures.size() > static_cast<std::size_t>(rows * cols))
    throw std::invalid_argument(path + ": " + std::to_string(figures.size()) + " panels do not fit a " +
                                std::to_string(rows) + " × " + std::to_string(cols) + " grid");
  const std::string ext = extension_of(path);
  if (ext != ".png" && ext != ".svg" && ext != ".pdf")
    throw std::runtime_error(path + ": unknown figure format '" + ext + "' (use .png, .svg or .pdf)");
  const int strip = title.empty() ? 0 : 32;  // room for the page title
  const int pw = width / cols, ph = (height - strip) / rows;
  if (pw < 100 || ph < 80)
    throw std::runtime_error(path + ": panels of " + std::to_string(pw) + " × " + std::to_string(ph) +
                             " are too small to read (make the figure larger)");
  // Each panel is drawn by PLplot as a figure of its own (the renderer of `plot`), then placed.
  Scratch scratch{fs::path(path).parent_path() / (".panels.tmp." + std::to_string(::getpid()))};
  if (scratch.dir.parent_path().empty()) scratch.dir = fs::path(".") / scratch.dir;
  fs::create_directories(scratch.dir);
  std::vector<std::string> drawn;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const std::string p = (scratch.dir / ("panel" + std::to_string(i) + ".png")).string();
    try {
      render_figure(figures[i], p, pw, ph);
    } catch (const std::runtime_error& e) {
      std::string what = e.what();  // name the panel, not its scratch file
      if (what.compare(0, p.size() + 2, p + ": ") == 0) what.erase(0, p.size() + 2);
      throw std::runtime_error(path + ": panel " + std::to_string(i + 1) + " (" + figures[i].title + "): " + what);
    }
    drawn.push_back(p);
  }
  const std::string tmp = path + ".tmp";
  cairo_surface_t* page = nullptr;
  if (ext == ".png")
    page = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  else if (ext == ".svg")
    page = cairo_svg_surface_create(tmp.c_str(), width, height);
  else
    page = cairo_pdf_surface_create(tmp.c_str(), width, height);
  cairo_t* cr = cairo_create(page);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (!title.empty()) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 18);
    cairo_text_extents_t te;
    cairo_text_extents(cr, title.c_str(), &te);
    cairo_move_to(cr, std::max(4.0, 0.5 * (width - te.width)), 0.5 * strip + 0.5 * te.height);
    cairo_show_text(cr, title.c_str());
  }
  bool ok = cairo_status(cr) == CAIRO_STATUS_SUCCESS;
  for (std::size_t i = 0; i < drawn.size() && ok; ++i) {
    cairo_surface_t* img = cairo_image_surface_create_from_png(drawn[i].c_str());
    ok = cairo_surface_status(img) == CAIRO_STATUS_SUCCESS;
    if (ok) {
      const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
      cairo_set_source_surface(cr, img, c * pw, strip + r * ph);
      cairo_paint(cr);
    }
    cairo_surface_destroy(img);
  }
  ok = ok && cairo_status(cr) == CAIRO_STATUS_SUCCESS;
  cairo_destroy(cr);
  if (ok && ext == ".png") ok = cairo_surface_write_to_png(page, tmp.c_str()) == CAIRO_STATUS_SUCCESS;
  cairo_surface_finish(page);
  ok = ok && cairo_surface_status(page) == CAIRO_STATUS_SUCCESS;
  cairo_surface_destroy(page);
  std::error_code ec;
  if (!ok || !fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write the panels");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot move the figure into place");
  }
}

}  // namespace grancorr::analyze
