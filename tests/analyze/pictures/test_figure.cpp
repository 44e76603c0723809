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

TEST_CASE("figure: a model line over 49 decades neither sets the log range nor crowds its labels", "[figure]") {
  // Issue 20 §5: |C| over three decades and e^(−ℓ/ξ) with ξ = 0.14 anchored at its first bin,
  // 49 decades down at ℓ = 16. Drawn as before (the line a data series), PLplot labelled every
  // one of the ~50 decades the frame spanned, one over another.
  analyze::Figure f;
  f.log_y = true;
  analyze::Series data, model;
  for (int i = 0; i <= 150; ++i) {
    const double l = 1.0 + 0.1 * i;
    data.x.push_back(l);
    data.y.push_back(std::pow(10.0, -3.0 * (l - 1.0) / 15.0) * (1.2 + std::sin(3.0 * l)) / 2.2);
    model.x.push_back(l);
    model.y.push_back(data.y.front() * std::exp(-(l - 1.0) / 0.14));
  }
  data.points = true;
  model.dashed = true;
  model.model = true;
  f.series = {data, model};
  test::TempDir dir;
  const auto fr = analyze::render_figure(f, dir.file("logC.png"));
  // The decades in the frame (what PLplot labels when every decade is labelled) and the labels
  // written: at most 8, and the frame the data's range (≈ 3.7 decades) plus 2 × 5 %.
  const double decades_in_frame = std::floor(fr.ymax) - std::ceil(fr.ymin) + 1.0;
  CHECK(decades_in_frame <= 8.0);
  CHECK(fr.y_labels.size() <= 8);
  CHECK(fr.y_labels.size() >= 2);
  CHECK(fr.ymax - fr.ymin < 4.5);
  double lo = 1e300, hi = -1e300;
  for (double y : data.y) lo = std::min(lo, std::log10(y)), hi = std::max(hi, std::log10(y));
  CHECK(fr.ymin == Approx(lo - 0.05 * (hi - lo)));
  CHECK(fr.ymax == Approx(hi + 0.05 * (hi - lo)));
}

TEST_CASE("figure: sparse decade labels over a wide data range; bands tint the area between y ± err", "[figure]") {
  analyze::Figure f;
  f.log_y = true;
  analyze::Series s;
  for (int i = 0; i <= 40; ++i) {
    s.x.push_back(i);
    s.y.push_back(std::pow(10.0, -i));  // 40 decades of data
    s.yerr.push_back(0.5 * s.y.back());
  }
  s.band = true;
  f.series = {s};
  test::TempDir dir;
  auto fr = analyze::render_figure(f, dir.file("wide.png"));
  CHECK(fr.y_labels.size() <= 7);
  CHECK(fr.y_labels.size() >= 3);
  // Labels at every k-th decade (k = 10 here: 1, 1e-10, ..., 1e-40).
  for (double d : fr.y_labels) CHECK(std::fmod(std::abs(d), 10.0) == Approx(0.0).margin(1e-9));
  // max_decades cuts the axis 6 decades below the top of the data.
  f.max_decades = 6.0;
  fr = analyze::render_figure(f, dir.file("cut.png"));
  CHECK(fr.ymin == Approx(std::log10(1.5) - 6.0 - 0.05 * 6.0));

  // A linear band: y = 1 ± 0.5; its middle half-way to the edge is tinted with the series colour
  // at alpha 0.25 over white, well away from white and from the full colour.
  analyze::Figure lin;
  analyze::Series b{{0.0, 1.0, 2.0, 3.0}, {1.0, 1.0, 1.0, 1.0}, {0.5, 0.5, 0.5, 0.5}, "", false, false};
  b.band = true;
  analyze::Series far{{0.0, 3.0}, {-1.0, 3.0}, {}, "", true, false};
  lin.series = {b, far};
  fr = analyze::render_figure(lin, dir.file("band.png"), 640, 480);
  cairo_surface_t* img = cairo_image_surface_create_from_png(dir.file("band.png").c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  cairo_surface_flush(img);
  auto rgb = [&](std::array<double, 2> at) {
    const auto* d = cairo_image_surface_get_data(img);
    const auto v = *reinterpret_cast<const std::uint32_t*>(
        d + static_cast<int>(at[1]) * cairo_image_surface_get_stride(img) + 4 * static_cast<int>(at[0]));
    return std::array<int, 3>{static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff),
                              static_cast<int>(v & 0xff)};
  };
  const auto c = analyze::series_colour(0);
  const auto in = rgb(fr.pixel(1.5, 1.25, false)), out = rgb(fr.pixel(1.5, 1.75, false));
  for (int k = 0; k < 3; ++k) {
    CHECK(std::abs(in[k] - (255 - 0.25 * (255 - c[k]))) <= 8);  // alpha blending of 0.25
    CHECK(out[k] == 255);
  }
  cairo_surface_destroy(img);
}
