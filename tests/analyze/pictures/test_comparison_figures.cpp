// The multi-run figures (comparison_figures.hpp, panels.hpp): the pooled Eq. 5 fit on known
// ξ(θ), model lines kept inside the data's range, the CSV reader, and panels on one page.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "analyze/pictures/png_check.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/comparison_figures.hpp"
#include "grancorr/analyze/pictures/panels.hpp"

using namespace grancorr;
using Catch::Matchers::Contains;

namespace {
constexpr double pi = std::numbers::pi;

// ξ(θ) = ⟨ξ⟩(1 − a0 sin 2(θ − θ0)) on 12 bins, with Gaussian noise of relative sd `noise`.
analyze::AngularCurve eq5_run(double a0, double theta0, double noise, unsigned seed) {
  analyze::AngularCurve c;
  c.label = "synthetic";
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int j = 0; j < 12; ++j) {
    const double t = pi * (j + 0.5) / 12;
    const double r = 1.0 - a0 * std::sin(2 * (t - theta0)) + noise * g(rng);
    c.theta.push_back(t);
    c.ratio.push_back(r);
    c.ratio_err.push_back(noise > 0 ? noise : 0.01);
    c.xi.push_back(2.0 * r);
    c.xi_err.push_back(2.0 * c.ratio_err.back());
  }
  c.mean_xi = 2.0;
  c.a0 = a0;
  c.theta0 = theta0;
  return c;
}
}  // namespace

TEST_CASE("pooled Eq. 5 fit: the paper's a0, theta0 back from exact and from noisy xi(theta)", "[comparison]") {
  // Exact data: the linear least squares in (u, v) is exact, so only rounding remains.
  const auto exact = analyze::pooled_eq5_fit({eq5_run(0.21, 0.013, 0.0, 1)});
  REQUIRE(exact.ok);
  CHECK(exact.a0 == Approx(0.21).margin(1e-12));
  CHECK(exact.theta0 == Approx(0.013).margin(1e-12));
  // Noise of sd 0.02 on every ratio, pooled over 8 runs: the fit's own errors must cover the
  // truth (4 se: a 1-in-10^4 miss for a Gaussian estimate, the fixed seeds make it repeatable).
  std::vector<analyze::AngularCurve> runs;
  for (unsigned s = 0; s < 8; ++s) runs.push_back(eq5_run(0.21, 0.013, 0.02, 10 + s));
  const auto noisy = analyze::pooled_eq5_fit(runs);
  REQUIRE(noisy.ok);
  CHECK(std::abs(noisy.a0 - 0.21) < 4 * noisy.a0_se);
  CHECK(std::abs(noisy.theta0 - 0.013) < 4 * noisy.theta0_se);
  // The se of the pooled fit is that of 96 points of sd 0.02: a0_se ≈ 0.02·sqrt(2/96) = 0.0029.
  CHECK(noisy.a0_se == Approx(0.02 * std::sqrt(2.0 / 96)).epsilon(0.05));
}

TEST_CASE("pooled Eq. 5 fit: two identical runs give the single run's fit, errors / sqrt 2", "[comparison]") {
  const auto run = eq5_run(0.3, -0.4, 0.03, 7);
  const auto one = analyze::pooled_eq5_fit({run});
  const auto two = analyze::pooled_eq5_fit({run, run});
  // The same fit as aniso's own (fit_eq5 on the run's ratios and errors).
  const auto own = analyze::fit_eq5(run.theta, run.ratio, run.ratio_err);
  REQUIRE(one.ok);
  REQUIRE(two.ok);
  CHECK(one.a0 == Approx(own.a0).margin(1e-14));
  CHECK(one.theta0 == Approx(own.theta0).margin(1e-14));
  CHECK(two.a0 == Approx(one.a0).margin(1e-12));
  CHECK(two.theta0 == Approx(one.theta0).margin(1e-12));
  // Weighted by the given σ, the covariance is (XᵀWX)⁻¹: each point twice halves it.
  CHECK(two.a0_se == Approx(one.a0_se / std::sqrt(2.0)).epsilon(1e-9));
  CHECK(two.theta0_se == Approx(one.theta0_se / std::sqrt(2.0)).epsilon(1e-9));
}

TEST_CASE("C(l) comparison: model lines in the run's colour, inside the data's range", "[comparison]") {
  std::vector<analyze::CorrelationCurve> runs(2);
  for (int r = 0; r < 2; ++r) {
    auto& c = runs[static_cast<std::size_t>(r)];
    c.label = "run" + std::to_string(r);
    c.xi = 0.02 + r;  // run 0: a line that would fall 400 decades over the range
    c.xi_name = "integral_ratio";
    for (int i = 0; i < 100; ++i) {
      c.l.push_back(1.0 + 0.1 * i);
      c.C.push_back(0.5 * std::exp(-0.1 * i / 2.0) * std::cos(i * 0.4));
      c.C_err.push_back(0.01);
    }
  }
  const auto f = analyze::correlation_comparison(runs, true, "", "σ");
  // Data at 0, 1; models at 8, 9 (the same colours: the palette repeats after 8).
  REQUIRE(f.series.size() == 10);
  CHECK(f.series[0].points);
  CHECK(f.series[8].dashed);
  CHECK(f.series[9].dashed);
  CHECK(analyze::series_colour(8) == analyze::series_colour(0));
  for (std::size_t s = 2; s < 8; ++s) CHECK(f.series[s].x.empty());
  // The noise floor is 2 × the median standard error, 0.02: only bins above 2 se are drawn (with
  // a band), the model lines stop at the floor, and the floor is marked and inside the frame.
  const double floor = 0.02;
  for (std::size_t s = 0; s < 2; ++s) {
    CHECK(f.series[s].band);
    REQUIRE_FALSE(f.series[s].y.empty());
    for (double y : f.series[s].y) CHECK(y > floor);
  }
  for (std::size_t s = 8; s < 10; ++s) {
    REQUIRE_FALSE(f.series[s].y.empty());
    for (double y : f.series[s].y) CHECK(y >= floor * (1 - 1e-12));
  }
  // The steep line stops at the floor, well before the end of the data.
  CHECK(f.series[8].x.back() < 2.0);
  CHECK(f.series[8].y.back() == Approx(floor).epsilon(1e-9));
  REQUIRE(f.markers.size() == 1);
  CHECK_FALSE(f.markers[0].vertical);
  CHECK(f.markers[0].at == Approx(floor).epsilon(1e-12));
  CHECK_THAT(f.markers[0].label, Contains("noise"));
  CHECK(f.y_min == Approx(floor / 3).epsilon(1e-12));
  // Of the 100 bins of run 1 (|C| = 0.5 e^(−i/20) |cos 0.4 i|), exactly those above 0.02 remain.
  std::size_t above = 0;
  for (int i = 0; i < 100; ++i) above += std::abs(0.5 * std::exp(-0.1 * i / 2.0) * std::cos(i * 0.4)) > floor;
  CHECK(f.series[1].x.size() == above);
  CHECK(above < 100);
  // The linear view keeps every bin, with error bars and no floor.
  const auto lin = analyze::correlation_comparison(runs, false, "", "σ");
  CHECK(lin.series[1].x.size() == 100);
  CHECK_FALSE(lin.series[1].band);
}

TEST_CASE("comparison legends: a sweep's file stems read as nu and e, the collapse keeps its legend above the data",
          "[comparison]") {
  std::vector<analyze::AngularCurve> runs;
  const char* stems[] = {"nu0.700_e0.00_mu0.00.results", "nu0.790_e0.25_mu0.50.results", "my run"};
  for (unsigned s = 0; s < 3; ++s) {
    runs.push_back(eq5_run(0.21, 0.013, 0.02, 20 + s));
    runs.back().label = stems[s];
  }
  const auto fit = analyze::pooled_eq5_fit(runs);
  const auto f = analyze::angular_collapse(runs, fit, "");
  REQUIRE(f.series.size() == 4);
  CHECK(f.series[0].label == "ν = 0.7, e = 0");
  CHECK(f.series[1].label == "ν = 0.79, e = 0.25, μ = 0.5");
  CHECK(f.series[2].label == "my run");  // not a stem: as given
  // 4 legend rows (3 runs, the fit; the 3π/4 line is unlabelled): 0.34 of the frame above the data.
  for (const auto& m : f.markers) CHECK(m.label.empty());
  CHECK(f.headroom == Approx(0.34 / 0.66).epsilon(1e-12));
  // The same shortening in the P(f) panels' titles.
  analyze::ForceCurve fc;
  fc.label = stems[0];
  fc.f = fc.P = fc.P_err = {0.5};
  fc.ratio = 1.1;
  const auto panels = analyze::force_panels({fc});
  REQUIRE(panels.size() == 1);
  CHECK_THAT(panels[0].title, Contains("ν = 0.7, e = 0: "));
}

TEST_CASE("CSV table: quoted fields, groups in x order, refusals name the file", "[comparison]") {
  test::TempDir dir;
  const auto p = dir.file("t.csv");
  std::ofstream(p) << "path,e,nu,xi,xi_se\n"
                      "\"a,1\",0.25,0.7,3,0.1\n"
                      "b,0.25,0.6,2,0.1\n"
                      "c,0.75,0.6,1.5,NaN\n"
                      "d,0.75,0.7,,0.2\n"
                      "e,0.75,0.8,2.5,0.2\n";
  const auto t = analyze::read_csv(p);
  REQUIRE(t.columns.size() == 5);
  REQUIRE(t.rows.size() == 5);
  CHECK(t.rows[0][0] == "a,1");
  analyze::XYOptions o;
  o.x = "nu";
  o.y = "xi";
  o.yerr = "xi_se";
  o.group = "e";
  o.hlines = {1.25};
  const auto f = analyze::xy_figure(t, o);
  REQUIRE(f.series.size() == 2);
  CHECK(f.series[0].label == "e = 0.25");
  CHECK(f.series[0].x == std::vector<double>{0.6, 0.7});  // sorted by x
  CHECK(f.series[1].x == std::vector<double>{0.6, 0.8});  // the empty xi cell left out
  CHECK(f.series[1].yerr[0] == 0.0);                      // NaN error: no bar
  REQUIRE(f.markers.size() == 1);
  CHECK_FALSE(f.markers[0].vertical);
  CHECK(std::isnan(f.x_min));  // lines inside the data's range leave the ranges to the data
  CHECK(std::isnan(f.y_max));

  // Lines outside the data (x in [0.6, 0.8], y in [2, 3] and [1.5, 2.5]) widen the axes to show them.
  o.vlines = {0.845};
  o.hlines = {4.0};
  const auto w = analyze::xy_figure(t, o);
  CHECK(w.x_max > 0.845);
  CHECK(w.x_min < 0.6);
  CHECK(w.y_max > 4.0);
  CHECK(std::isnan(w.y_min));
  o.vlines.clear();
  o.hlines = {1.25};
  // A group value that names itself ("nu=0.7 xi/xi_el=1.03") is the label as it is.
  std::ofstream(dir.file("named.csv")) << "run,f,p\n\"nu=0.7 xi/xi_el=1.03\",1,2\nplain,1,3\n";
  analyze::XYOptions on;
  on.x = "f";
  on.y = "p";
  on.group = "run";
  const auto named = analyze::xy_figure(analyze::read_csv(dir.file("named.csv")), on);
  REQUIRE(named.series.size() == 2);
  CHECK(named.series[0].label == "nu=0.7 xi/xi_el=1.03");
  CHECK(named.series[1].label == "run = plain");

  o.y = "missing";
  CHECK_THROWS_WITH(analyze::xy_figure(t, o), Contains(p) && Contains("no column 'missing'"));
  o.y = "path";
  CHECK_THROWS_WITH(analyze::xy_figure(t, o), Contains("row 2, column 'path': 'a,1' is not a number"));
  std::ofstream(dir.file("nan.csv")) << "x,y\n1,NaN\n2,nan\n";
  o.x = "x";
  o.y = "y";
  o.yerr = o.group = "";
  CHECK_THROWS_WITH(analyze::xy_figure(analyze::read_csv(dir.file("nan.csv")), o), Contains("no row with finite"));
  std::ofstream(dir.file("ragged.csv")) << "x,y\n1,2,3\n";
  CHECK_THROWS_WITH(analyze::read_csv(dir.file("ragged.csv")), Contains("row 2 has 3 fields"));
  CHECK_THROWS_WITH(analyze::read_csv(dir.file("none.csv")), Contains("cannot open"));
}

TEST_CASE("panels: a 2 x 2 page of figures, every panel drawn, all or nothing", "[comparison]") {
  test::TempDir dir;
  std::vector<analyze::Figure> figs;
  for (int k = 0; k < 4; ++k) {
    analyze::Figure f;
    f.title = "panel " + std::to_string(k);
    analyze::Series s;
    for (int i = 0; i < 40; ++i) {
      s.x.push_back(i);
      s.y.push_back(std::exp(-0.1 * i * (k + 1)));
    }
    s.points = true;
    f.log_y = true;
    f.series.push_back(s);
    figs.push_back(f);
  }
  const auto p = dir.file("page.png");
  analyze::render_panels(figs, 2, 2, p, 800, 632, "page");
  const auto png = test::check_png(p);
  REQUIRE(png.ok);
  CHECK(png.width == 800);
  CHECK(png.height == 632);
  // The series' colour in each quadrant (below the 32-pixel title strip): every panel was drawn
  // where it belongs. Nothing else is in that colour (no legend: the series has no label), so an
  // empty panel has 0 such pixels; 40 markers give about 80.
  const auto blue = analyze::series_colour(0);
  for (double x0 : {0.0, 0.5})
    for (double y0 : {0.05, 0.525}) CHECK(png.count(blue, 12, x0, x0 + 0.5, y0, y0 + 0.475) > 40);
  analyze::render_panels(figs, 2, 2, dir.file("page.svg"), 800, 600);
  CHECK(std::filesystem::file_size(dir.file("page.svg")) > 1000);
  analyze::render_panels(figs, 2, 2, dir.file("page.pdf"), 800, 600);
  CHECK(std::filesystem::file_size(dir.file("page.pdf")) > 1000);
  // Refusals leave nothing: too many panels, a panel without data, an unknown format.
  CHECK_THROWS(analyze::render_panels(figs, 1, 2, dir.file("few.png"), 800, 600));
  auto bad = figs;
  bad[2].series[0].y.assign(40, -1.0);  // nothing positive on a log axis
  CHECK_THROWS_WITH(analyze::render_panels(bad, 2, 2, dir.file("bad.png"), 800, 600), Contains("panel 3"));
  CHECK_THROWS_WITH(analyze::render_panels(figs, 2, 2, dir.file("x.gif"), 800, 600), Contains("unknown figure format"));
  for (const char* n : {"few.png", "bad.png", "x.gif"}) CHECK_FALSE(std::filesystem::exists(dir.file(n)));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  CHECK(entries == 3);  // page.png/svg/pdf: no scratch directory or temporary left
  CHECK(analyze::panel_grid(6).cols == 3);
  CHECK(analyze::panel_grid(6).rows == 2);
  CHECK(analyze::panel_grid(1).cols == 1);
}
