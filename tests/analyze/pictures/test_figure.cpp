// Figures come out at the requested size and format, with something drawn on them.
#include <cairo.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/figure.hpp"

using namespace grancorr;

namespace {
analyze::Figure damped() {
  analyze::Figure f;
  f.title = "test";
  f.xlabel = "ℓ/σ";
  f.ylabel = "C(ℓ)";
  analyze::Series s;
  for (int i = 0; i < 50; ++i) {
    s.x.push_back(0.1 * i);
    s.y.push_back(std::exp(-0.1 * i) * std::cos(i * 0.3));
    s.yerr.push_back(0.05);
  }
  s.label = "C";
  s.points = true;
  f.series.push_back(s);
  f.markers.push_back({1.0, true, "mark"});
  return f;
}
}  // namespace

TEST_CASE("figure: PNG of the requested size with non-background pixels", "[figure]") {
  test::TempDir dir;
  const auto p = dir.file("f.png");
  analyze::render_figure(damped(), p, 640, 480);
  cairo_surface_t* s = cairo_image_surface_create_from_png(p.c_str());
  REQUIRE(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
  CHECK(cairo_image_surface_get_width(s) == 640);
  CHECK(cairo_image_surface_get_height(s) == 480);
  cairo_surface_flush(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* d = cairo_image_surface_get_data(s);
  long coloured = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const auto v = *reinterpret_cast<const std::uint32_t*>(d + y * stride + 4 * x) & 0xffffffu;
      coloured += v != 0xffffffu;
    }
  cairo_surface_destroy(s);
  // Axes, labels, points and error bars: well above a few hundred pixels, far below the whole picture.
  CHECK(coloured > 2000);
  CHECK(coloured < 640 * 480 / 2);
}

TEST_CASE("figure: log axes, polar, SVG and PDF; bad format and empty data fail cleanly", "[figure]") {
  test::TempDir dir;
  auto f = damped();
  f.log_y = true;
  analyze::render_figure(f, dir.file("log.svg"));
  CHECK(std::filesystem::file_size(dir.file("log.svg")) > 1000);
  auto p = damped();
  p.polar = true;
  analyze::render_figure(p, dir.file("polar.pdf"));
  CHECK(std::filesystem::file_size(dir.file("polar.pdf")) > 1000);
  CHECK_THROWS_WITH(analyze::render_figure(f, dir.file("f.gif")), Catch::Contains("unknown figure format"));
  analyze::Figure empty;
  empty.series.push_back({{1.0}, {std::nan("")}, {}, "", false, false});
  CHECK_THROWS_WITH(analyze::render_figure(empty, dir.file("e.png")), Catch::Contains("nothing to plot"));
  CHECK_FALSE(std::filesystem::exists(dir.file("f.gif")));
  CHECK_FALSE(std::filesystem::exists(dir.file("e.png")));
}
