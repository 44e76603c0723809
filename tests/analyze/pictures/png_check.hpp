#pragma once
// Reads a PNG back with cairo for the figure tests: its size and how many pixels have a colour.
#include <cairo.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace grancorr::test {

struct PngCheck {
  bool ok = false;
  int width = 0, height = 0;
  long non_white = 0;
  // Pixels within `tol` of `rgb` in every channel, in the rectangle [x0, x1) × [y0, y1) (fractions
  // of the width and height; default the whole picture).
  [[nodiscard]] long count(const std::array<int, 3>& rgb, int tol = 12, double x0 = 0, double x1 = 1, double y0 = 0,
                           double y1 = 1) const;
  std::string path;
};

inline long PngCheck::count(const std::array<int, 3>& rgb, int tol, double x0, double x1, double y0, double y1) const {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return -1;
  }
  cairo_surface_flush(s);
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* d = cairo_image_surface_get_data(s);
  long n = 0;
  for (int y = static_cast<int>(y0 * h); y < static_cast<int>(y1 * h); ++y)
    for (int x = static_cast<int>(x0 * w); x < static_cast<int>(x1 * w); ++x) {
      const auto v = *reinterpret_cast<const std::uint32_t*>(d + y * stride + 4 * x);
      const int r = static_cast<int>((v >> 16) & 0xff), g = static_cast<int>((v >> 8) & 0xff),
                b = static_cast<int>(v & 0xff);
      n += std::abs(r - rgb[0]) <= tol && std::abs(g - rgb[1]) <= tol && std::abs(b - rgb[2]) <= tol;
    }
  cairo_surface_destroy(s);
  return n;
}

inline PngCheck check_png(const std::string& path) {
  PngCheck c;
  c.path = path;
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    c.ok = true;
    c.width = cairo_image_surface_get_width(s);
    c.height = cairo_image_surface_get_height(s);
  }
  cairo_surface_destroy(s);
  if (c.ok) c.non_white = c.width * c.height - c.count({255, 255, 255}, 0);
  return c;
}

}  // namespace grancorr::test
