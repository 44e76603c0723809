// The batch-table figures (batch_plots.hpp): each drawn with the known points of
// tests/support/batch_table.hpp where they belong, in their series' colour; failed runs not drawn;
// a damaged table refused with the file and the column named.
#include <cairo.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>

#include "common/batch_table.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/batch_plots.hpp"

using namespace grancorr;
using namespace grancorr::analyze;

namespace {

class Image {
 public:
  explicit Image(const std::string& png) : s_(cairo_image_surface_create_from_png(png.c_str())) {
    REQUIRE(cairo_surface_status(s_) == CAIRO_STATUS_SUCCESS);
    cairo_surface_flush(s_);
  }
  ~Image() { cairo_surface_destroy(s_); }
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  [[nodiscard]] int width() const { return cairo_image_surface_get_width(s_); }
  [[nodiscard]] int height() const { return cairo_image_surface_get_height(s_); }
  // Whether a pixel within `radius` of (x, y) is within `tol` (per channel) of the colour. The
  // radius covers the marker (a filled dot of ~4 px) and the rounding of the data → pixel map.
  [[nodiscard]] bool near(std::array<double, 2> at, std::array<int, 3> c, int radius = 3, int tol = 40) const {
    const int stride = cairo_image_surface_get_stride(s_);
    const unsigned char* d = cairo_image_surface_get_data(s_);
    for (int y = static_cast<int>(at[1]) - radius; y <= static_cast<int>(at[1]) + radius; ++y)
      for (int x = static_cast<int>(at[0]) - radius; x <= static_cast<int>(at[0]) + radius; ++x) {
        if (x < 0 || y < 0 || x >= width() || y >= height()) continue;
        const auto v = *reinterpret_cast<const std::uint32_t*>(d + y * stride + 4 * x);  // ARGB32, native order
        const int r = static_cast<int>((v >> 16) & 0xff), g = static_cast<int>((v >> 8) & 0xff),
                  b = static_cast<int>(v & 0xff);
        if (std::abs(r - c[0]) <= tol && std::abs(g - c[1]) <= tol && std::abs(b - c[2]) <= tol) return true;
      }
    return false;
  }

 private:
  cairo_surface_t* s_;
};

std::map<std::string, Figure> figures_of(const std::string& table, std::vector<std::string>& skipped) {
  std::map<std::string, Figure> m;
  for (auto& f : batch_figures(formats::read_batch(formats::ResultsReader(table)), skipped)) m[f.name] = f.figure;
  return m;
}

}  // namespace

TEST_CASE("batch figures: the known points are drawn where they belong in their series colour", "[plot][batch]") {
  test::TempDir dir;
  const auto table = dir.file("batch.h5");
  test::write_batch_table(table);
  std::vector<std::string> skipped;
  const auto figs = figures_of(table, skipped);
  CHECK(skipped.empty());
  REQUIRE(figs.size() == 4);
  const test::BatchTablePoints p;
  auto render = [&](const std::string& name, int w = 800, int h = 600) {
    REQUIRE(figs.count(name));
    const auto file = dir.file(name + ".png");
    const PlotFrame frame = render_figure(figs.at(name), file, w, h);
    return std::make_pair(frame, file);
  };

  SECTION("xi/sigma against nu, log axis, one series per e with error bars") {
    const auto& f = figs.at("batch_xi_nu");
    REQUIRE(f.series.size() == 2);
    CHECK(f.log_y);
    CHECK(f.series[0].label == "e = 0.5");
    CHECK(f.series[0].yerr.size() == 4);  // the failed run (e = 0.7) is not a series
    CHECK(f.series[0].yerr[2] == Approx(0.05 * 3.0));
    const auto [frame, file] = render("batch_xi_nu", 700, 500);
    const Image img(file);
    CHECK(img.width() == 700);
    CHECK(img.height() == 500);
    // ν = 0.5: ξ/σ = 1.5 (e = 0.5) and 1.1 (e = 0.9); ν = 0.7: 3.0 and 1.8.
    CHECK(img.near(frame.pixel(0.5, 1.5, true), series_colour(0)));
    CHECK(img.near(frame.pixel(0.5, 1.1, true), series_colour(1)));
    CHECK(img.near(frame.pixel(0.7, 3.0, true), series_colour(0)));
    CHECK(img.near(frame.pixel(0.7, 1.8, true), series_colour(1)));
    // Not a linear axis: on a linear map ξ/σ = 3.0 would sit elsewhere.
    CHECK_FALSE(img.near(
        {frame.left + (0.7 - frame.xmin) / (frame.xmax - frame.xmin) * (frame.right - frame.left),
         frame.bottom - (3.0 - std::pow(10.0, frame.ymin)) / (std::pow(10.0, frame.ymax) - std::pow(10.0, frame.ymin)) *
                            (frame.bottom - frame.top)},
        series_colour(0)));
  }
  SECTION("nu_bc against e with error bars") {
    const auto [frame, file] = render("batch_nu_bc");
    const Image img(file);
    CHECK(img.near(frame.pixel(0.5, p.nu_bc[0], false), series_colour(0)));
    CHECK(img.near(frame.pixel(0.9, p.nu_bc[1], false), series_colour(0)));
    // Error bar of e = 0.5: ± 0.02, its end drawn (in the series colour) 0.02 above the point.
    CHECK(img.near(frame.pixel(0.5, p.nu_bc[0] + 0.02, false), series_colour(0), 2));
  }
  SECTION("f_max against nu per e") {
    const auto [frame, file] = render("batch_fmax_nu");
    const Image img(file);
    CHECK(img.near(frame.pixel(0.5, 0.4, false), series_colour(0)));
    CHECK(img.near(frame.pixel(0.5, 0.3, false), series_colour(1)));
    CHECK_FALSE(img.near(frame.pixel(0.6, 0.45, false), series_colour(0)));  // the failed run
    CHECK_FALSE(img.near(frame.pixel(0.6, 0.45, false), series_colour(1)));
  }
  SECTION("state diagram: runs by regime, the nu_bc(e) line, failed runs left out") {
    const auto& f = figs.at("batch_state_diagram");
    REQUIRE(f.series.size() == 4);
    CHECK(f.series[0].label == "binary-collision");
    CHECK(f.series[0].x.size() == 4);  // ν = 0.3, 0.5 for both e
    CHECK(f.series[1].x.size() == 4);
    const auto [frame, file] = render("batch_state_diagram");
    const Image img(file);
    CHECK(img.near(frame.pixel(0.3, 0.5, false), series_colour(0)));  // binary-collision
    CHECK(img.near(frame.pixel(0.5, 0.9, false), series_colour(0)));
    CHECK(img.near(frame.pixel(0.7, 0.5, false), series_colour(1)));  // network
    CHECK_FALSE(img.near(frame.pixel(0.3, 0.5, false), series_colour(1)));
    // ν_bc(e): the segment from (0.6, 0.5) to (0.65, 0.9), at its middle.
    CHECK(img.near(frame.pixel(0.625, 0.7, false), series_colour(2), 2));
    // The failed run at (0.6, 0.7): no regime colour there.
    CHECK_FALSE(img.near(frame.pixel(0.6, 0.7, false), series_colour(0)));
    CHECK_FALSE(img.near(frame.pixel(0.6, 0.7, false), series_colour(1)));
  }
}

TEST_CASE("batch figures: a damaged table is refused naming the file and the column", "[plot][batch][bad]") {
  test::TempDir dir;
  std::vector<std::string> skipped;
  for (const auto& [broken, expect] : std::vector<std::pair<std::string, std::string>>{
           {"missing:f_max", "/batch/runs/f_max: missing dataset"},
           {"short:xi_integral_ratio", "/batch/runs/xi_integral_ratio: expected shape [9], found [8]"},
           {"short:regime", "/batch/runs/regime: expected shape [9], found [8]"},
           {"missing:path", "/batch/runs/path: missing dataset"}}) {
    const auto table = dir.file("bad.h5");
    test::write_batch_table(table, broken);
    INFO(broken);
    CHECK_THROWS_WITH(figures_of(table, skipped), Catch::Contains(table) && Catch::Contains(expect));
  }
}

TEST_CASE("batch figures: a figure with nothing to draw is left out and said so", "[plot][batch]") {
  test::TempDir dir;
  const auto table = dir.file("t.h5");
  test::write_batch_table(table, "no-crossing");
  std::vector<std::string> skipped;
  const auto figs = figures_of(table, skipped);
  CHECK(figs.count("batch_nu_bc") == 0);
  REQUIRE(skipped.size() == 1);
  CHECK(skipped[0].find("batch_nu_bc") == 0);
  CHECK(figs.count("batch_state_diagram") == 1);  // the runs are still there
}
