#include "grancorr/analyze/pictures/snapshot.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace grancorr::analyze {

namespace {
constexpr double margin = 40.0;     // around the cell, room for the shear arrows
constexpr double bar_space = 90.0;  // colour bar and its labels on the right

std::string extension_of(const std::string& path) {
  auto ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void arrow(cairo_t* cr, double x0, double y, double x1) {
  const double dir = x1 > x0 ? 1.0 : -1.0;
  cairo_move_to(cr, x0, y);
  cairo_line_to(cr, x1, y);
  cairo_stroke(cr);
  cairo_move_to(cr, x1, y);
  cairo_line_to(cr, x1 - dir * 10, y - 5);
  cairo_line_to(cr, x1 - dir * 10, y + 5);
  cairo_close_path(cr);
  cairo_fill(cr);
}
}  // namespace

SnapshotGeometry snapshot_geometry(const formats::LeesEdwardsBox& box, const SnapshotOptions& options) {
  SnapshotGeometry g;
  g.width = std::max(200, options.width);
  g.scale = (g.width - 2 * margin - bar_space) / box.Lx;
  g.origin_x = margin;
  g.origin_y = margin + (options.title.empty() ? 0.0 : 20.0);
  g.height = static_cast<int>(std::ceil(g.origin_y + box.Ly * g.scale + margin));
  return g;
}

Rgb force_colour(double f) {
  // viridis at 0, 1/4, 1/2, 3/4, 1
  static constexpr std::array<Rgb, 5> anchors{{{0.267, 0.005, 0.329},
                                               {0.231, 0.322, 0.545},
                                               {0.128, 0.567, 0.551},
                                               {0.369, 0.789, 0.383},
                                               {0.993, 0.906, 0.144}}};
  f = std::clamp(std::isfinite(f) ? f : 0.0, 0.0, 1.0) * 4.0;
  const auto k = std::min<std::size_t>(3, static_cast<std::size_t>(f));
  const double w = f - static_cast<double>(k);
  const Rgb& a = anchors[k];
  const Rgb& b = anchors[k + 1];
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

void render_snapshot(const SnapshotInput& in, const SnapshotOptions& options, const std::string& path) {
  const auto n = in.diameter.size();
  if (in.position.size() != 2 * n) throw std::runtime_error(path + ": positions and diameters disagree");
  if (!in.force.empty() && in.force.size() != 2 * n) throw std::runtime_error(path + ": forces and diameters disagree");
  const auto g = snapshot_geometry(in.box, options);
  const double Lx = in.box.Lx, Ly = in.box.Ly;
  const std::string ext = extension_of(path);
  const std::string tmp = path + ".tmp";
  using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
  SurfacePtr surface(nullptr, cairo_surface_destroy);
  if (ext == ".png") {
    surface.reset(cairo_image_surface_create(CAIRO_FORMAT_RGB24, g.width, g.height));
  } else if (ext == ".svg") {
    surface.reset(cairo_svg_surface_create(tmp.c_str(), g.width, g.height));
  } else if (ext == ".pdf") {
    surface.reset(cairo_pdf_surface_create(tmp.c_str(), g.width, g.height));
  } else {
    throw std::runtime_error(path + ": unknown picture format '" + ext + "' (use .png, .svg or .pdf)");
  }
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(
        path + ": cannot create the picture: " + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> ctx(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = ctx.get();

  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  // Force magnitudes, normalised by the largest.
  std::vector<double> fmag(n, 0.0);
  double fmax = 0.0;
  for (std::size_t i = 0; i < n && !in.force.empty(); ++i) {
    fmag[i] = std::hypot(in.force[2 * i], in.force[2 * i + 1]);
    if (std::isfinite(fmag[i])) fmax = std::max(fmax, fmag[i]);
  }

  // Everything inside the cell is clipped to it.
  cairo_save(cr);
  cairo_rectangle(cr, g.px(-0.5 * Lx, Lx), g.py(0.5 * Ly, Ly), Lx * g.scale, Ly * g.scale);
  cairo_clip(cr);
  // Discs, with the periodic images of those that straddle an edge (y images shifted by ±Δ).
  for (std::size_t i = 0; i < n; ++i) {
    const Rgb c = (fmax > 0.0 && fmag[i] > 0.0) ? force_colour(fmag[i] / fmax) : Rgb{0.85, 0.85, 0.85};
    const double r = 0.5 * in.diameter[i];
    for (int ky = -1; ky <= 1; ++ky) {
      // The image one cell up (ky = 1) is shifted by +Δ in x.
      const double y = in.position[2 * i + 1] + ky * Ly;
      if (y - r > 0.5 * Ly || y + r < -0.5 * Ly) continue;
      const double xs = std::remainder(in.position[2 * i] + ky * in.box.offset, Lx);
      for (double x : {xs - Lx, xs, xs + Lx}) {
        if (x - r > 0.5 * Lx || x + r < -0.5 * Lx) continue;
        cairo_arc(cr, g.px(x, Lx), g.py(y, Ly), r * g.scale, 0, 2 * M_PI);
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
        cairo_set_line_width(cr, std::max(0.5, 0.02 * g.scale));
        cairo_stroke(cr);
      }
    }
  }
  // Contact-force lines: width ∝ F_n (the largest 0.35 diameters of a mean grain wide).
  const auto K = in.contacts.force_normal.size();
  double fnmax = 0.0;
  for (double f : in.contacts.force_normal) fnmax = std::max(fnmax, std::isfinite(f) ? f : 0.0);
  double dmean = 0.0;
  for (double d : in.diameter) dmean += d;
  dmean /= static_cast<double>(std::max<std::size_t>(1, n));
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (std::size_t k = 0; k < K && fnmax > 0.0; ++k) {
    const auto i = static_cast<std::size_t>(in.contacts.pair[2 * k]);
    const auto j = static_cast<std::size_t>(in.contacts.pair[2 * k + 1]);
    const double xi = in.position[2 * i], yi = in.position[2 * i + 1];
    const double xj = in.position[2 * j], yj = in.position[2 * j + 1];
    const auto d = in.box.minimum_image(xj - xi, yj - yi);
    cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
    cairo_set_line_width(cr, std::max(1.0, 0.35 * dmean * g.scale * in.contacts.force_normal[k] / fnmax));
    // From each centre towards the other's image: across a boundary both halves show, clipped.
    cairo_move_to(cr, g.px(xi, Lx), g.py(yi, Ly));
    cairo_line_to(cr, g.px(xi + d.x, Lx), g.py(yi + d.y, Ly));
    cairo_stroke(cr);
    cairo_move_to(cr, g.px(xj, Lx), g.py(yj, Ly));
    cairo_line_to(cr, g.px(xj - d.x, Lx), g.py(yj - d.y, Ly));
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  // Cell outline and the shear direction: the top moves to +x, the bottom to −x (γ̇ > 0).
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.5);
  cairo_rectangle(cr, g.px(-0.5 * Lx, Lx), g.py(0.5 * Ly, Ly), Lx * g.scale, Ly * g.scale);
  cairo_stroke(cr);
  const double top = g.py(0.5 * Ly, Ly) - 15, bottom = g.py(-0.5 * Ly, Ly) + 15;
  const double x0 = g.px(-0.2 * Lx, Lx), x1 = g.px(0.2 * Lx, Lx);
  arrow(cr, x0, top, x1);
  arrow(cr, x1, bottom, x0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  // Left of the top arrow: on the right it would run into the colour bar's |F| title.
  const char* shear_label = "shear (flow along x)";
  cairo_text_extents_t extents;
  cairo_text_extents(cr, shear_label, &extents);
  cairo_move_to(cr, x0 - 8 - extents.x_advance, top + 4);
  cairo_show_text(cr, shear_label);
  if (!options.title.empty()) {
    cairo_move_to(cr, margin, 22);
    cairo_show_text(cr, options.title.c_str());
  }

  // Colour bar of |F| from 0 to the largest.
  const double bx = g.px(0.5 * Lx, Lx) + 20, by0 = g.py(0.5 * Ly, Ly), by1 = g.py(-0.5 * Ly, Ly);
  const int steps = 100;
  for (int s = 0; s < steps; ++s) {
    const double f = 1.0 - (s + 0.5) / steps;
    const Rgb c = force_colour(f);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_rectangle(cr, bx, by0 + (by1 - by0) * s / steps, 16, (by1 - by0) / steps + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, bx, by0, 16, by1 - by0);
  cairo_stroke(cr);
  for (int t = 0; t <= 4; ++t) {
    const double f = t / 4.0;
    const double y = by1 + (by0 - by1) * f;
    cairo_move_to(cr, bx + 20, y + 4);
    cairo_show_text(cr, fmt::format("{:.3g}", f * fmax).c_str());
  }
  cairo_move_to(cr, bx - 4, by0 - 10);
  cairo_show_text(cr, "|F|");

  cairo_status_t status = cairo_status(cr);
  ctx.reset();
  if (ext == ".png" && status == CAIRO_STATUS_SUCCESS) status = cairo_surface_write_to_png(surface.get(), tmp.c_str());
  cairo_surface_finish(surface.get());
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface.get());
  surface.reset();
  std::error_code ec;
  if (status != CAIRO_STATUS_SUCCESS) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write the picture: " + cairo_status_to_string(status));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot move the picture into place");
  }
}

}  // namespace grancorr::analyze
