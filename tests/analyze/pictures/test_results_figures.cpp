// The figures `plot` draws from a results file (results_figures.hpp), made from a real sheared run
// (data-samples/dense_nu0.80_e0.5_mu0.h5: corr, xi with every estimator, aniso, forces) and read
// back as PNG: the size asked for, a plot area that is not blank, few tick labels, and the model
// lines (e^(−ℓ/ξ), the Eq. 5 fit) inside the frame that the data alone set.
#include <cairo.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/comparison_figures.hpp"
#include "grancorr/analyze/pictures/results_figures.hpp"

using namespace grancorr;
using namespace grancorr::analyze;

namespace {

const std::string analyze_exe = GRANCORR_ANALYZE_EXE;
const std::string dense = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dense_nu0.80_e0.5_mu0.h5";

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
  [[nodiscard]] std::array<int, 3> rgb(int x, int y) const {
    const auto v = *reinterpret_cast<const std::uint32_t*>(cairo_image_surface_get_data(s_) +
                                                           y * cairo_image_surface_get_stride(s_) + 4 * x);
    return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff), static_cast<int>(v & 0xff)};
  }
  // Pixels within `tol` per channel of colour c, inside (or outside) the box [x0, x1] × [y0, y1].
  [[nodiscard]] long count(std::array<int, 3> c, int tol, double x0, double x1, double y0, double y1,
                           bool inside) const {
    long n = 0;
    for (int y = 0; y < height(); ++y)
      for (int x = 0; x < width(); ++x) {
        const bool in = x >= x0 && x <= x1 && y >= y0 && y <= y1;
        if (in != inside) continue;
        const auto p = rgb(x, y);
        n += std::abs(p[0] - c[0]) <= tol && std::abs(p[1] - c[1]) <= tol && std::abs(p[2] - c[2]) <= tol;
      }
    return n;
  }

 private:
  cairo_surface_t* s_;
};

// The results file, made once for all test cases (about 10 s of CPU: corr, xi, aniso, forces).
const std::string& results_file() {
  static test::TempDir dir;
  static const std::string res = [] {
    const std::string out = dir.file("dense.results.h5");
    for (const std::string& cmd :
         {analyze_exe + " corr " + dense + " -q -o " + out, analyze_exe + " xi " + out + " --estimators all",
          analyze_exe + " aniso " + out, analyze_exe + " forces " + dense + " -o " + out}) {
      const auto r = test::run_command(cmd);
      INFO(cmd << "\n" << r.output);
      REQUIRE(r.exit_code == 0);
    }
    return out;
  }();
  return res;
}

std::map<std::string, Figure> figures() {
  std::map<std::string, Figure> m;
  for (auto& f : results_figures(formats::ResultsReader(results_file()))) m[f.name] = f.figure;
  return m;
}

// Non-white pixels strictly inside the frame (3 px off the box lines and their ticks).
long inked(const Image& im, const PlotFrame& fr) {
  long n = 0;
  for (int y = static_cast<int>(fr.top) + 8; y < static_cast<int>(fr.bottom) - 8; ++y)
    for (int x = static_cast<int>(fr.left) + 8; x < static_cast<int>(fr.right) - 8; ++x) {
      const auto p = im.rgb(x, y);
      n += p[0] + p[1] + p[2] < 3 * 250;
    }
  return n;
}

}  // namespace

TEST_CASE("plot figures of a dense run: size, ink in the plot area, at most 8 labels per axis", "[plot][figure]") {
  const auto figs = figures();
  for (const char* name : {"corr_C", "corr_C_shell", "corr_logC", "aniso_xi_theta", "aniso_polar", "forces_Pf"})
    REQUIRE(figs.count(name) == 1);
  test::TempDir dir;
  for (const auto& [name, fig] : figs) {
    INFO(name);
    const std::string png = dir.file(name + ".png");
    const PlotFrame fr = render_figure(fig, png, 800, 600);
    const Image im(png);
    CHECK(im.width() == 800);
    CHECK(im.height() == 600);
    // The frame is most of the picture, and the data put ink on ≥ 0.5 % of it (points, lines,
    // bands); a blank plot area has none away from the box.
    CHECK(fr.right - fr.left > (fig.polar ? 0.4 : 0.6) * 800);  // polar: a square above its legend
    CHECK(fr.bottom - fr.top > (fig.polar ? 0.55 : 0.6) * 600);
    CHECK(inked(im, fr) > static_cast<long>(0.005 * (fr.right - fr.left) * (fr.bottom - fr.top)));
    if (!fig.polar) {
      CHECK(fr.x_labels.size() >= 2);
      CHECK(fr.x_labels.size() <= 8);
      CHECK(fr.y_labels.size() >= 2);
      CHECK(fr.y_labels.size() <= 8);
    }
  }
}

TEST_CASE("plot figures: log|C| spans the data's decades only, the estimators' lines are clipped to them",
          "[plot][figure]") {
  auto figs = figures();
  const Figure& lg = figs.at("corr_logC");
  REQUIRE(lg.log_y);
  // The envelope and the other estimators of the dense run: at least three lines to clip.
  std::size_t models = 0;
  for (const auto& s : lg.series) models += s.model;
  REQUIRE(models >= 3);
  test::TempDir dir;
  const PlotFrame fr = render_figure(lg, dir.file("logC.png"), 800, 600);
  // The labelled decades lie in the frame, at most 8 of them, and the frame spans at most the
  // 5 decades the figure allows plus its 2 × 5 % pads: the model lines (tens of decades for a
  // short ξ) did not set it.
  CHECK(fr.y_labels.size() <= 8);
  CHECK(fr.ymax - fr.ymin <= 5.0 * 1.1 + 1e-9);
  for (double d : fr.y_labels) CHECK((d >= fr.ymin && d <= fr.ymax));
  // Without the model series the frame is the same: only the data choose it.
  Figure data_only = lg;
  data_only.series.clear();
  for (const auto& s : lg.series)
    if (!s.model) data_only.series.push_back(s);
  const PlotFrame fd = render_figure(data_only, dir.file("data.png"), 800, 600);
  CHECK(fd.ymin == Approx(fr.ymin));
  CHECK(fd.ymax == Approx(fr.ymax));
  CHECK(fd.xmin == Approx(fr.xmin));
  CHECK(fd.xmax == Approx(fr.xmax));
  // Each model line's colour appears inside the frame (drawn) and nowhere outside it (clipped).
  // Tolerance 12 per channel: the antialiased edge of a line blends toward white, so only its core
  // matches; outside the frame there is only white, black text and grey.
  const Image im(dir.file("logC.png"));
  for (std::size_t s = 0; s < lg.series.size(); ++s) {
    if (!lg.series[s].model) continue;
    INFO(lg.series[s].label);
    const auto c = series_colour(s);
    CHECK(im.count(c, 12, fr.left - 1, fr.right + 1, fr.top - 1, fr.bottom + 1, false) == 0);
  }
  long drawn = 0;
  for (std::size_t s = 0; s < lg.series.size(); ++s)
    if (lg.series[s].model) drawn += im.count(series_colour(s), 12, fr.left, fr.right, fr.top, fr.bottom, true);
  CHECK(drawn > 50);
}

TEST_CASE("plot figures: the shell view shows ℓ < 3σ with the y range of what it shows", "[plot][figure]") {
  auto figs = figures();
  const Figure& shell = figs.at("corr_C_shell");
  const Figure& whole = figs.at("corr_C");
  test::TempDir dir;
  const PlotFrame fs = render_figure(shell, dir.file("shell.png"), 800, 600);
  const PlotFrame fw = render_figure(whole, dir.file("whole.png"), 800, 600);
  // σ was found (the run is at its recorded path): ℓ in units of σ, and the view ends at 3σ.
  CHECK(shell.xlabel == "ℓ/σ");
  CHECK(fs.xmin == Approx(0.0).margin(1e-12));
  CHECK(fs.xmax == Approx(3.0));
  CHECK(fw.xmax > 2.0 * fs.xmax);
  // Every point of C ± se at ℓ < 3σ is inside the shell frame, and the frame is no more than the
  // points' range plus the 2 × 5 % pads.
  const auto& s = shell.series.front();
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (s.x[i] > 3.0 || !std::isfinite(s.y[i])) continue;
    lo = std::min(lo, s.y[i] - s.yerr[i]);
    hi = std::max(hi, s.y[i] + s.yerr[i]);
  }
  CHECK(fs.ymin <= lo);
  CHECK(fs.ymax >= hi);
  CHECK(fs.ymax - fs.ymin <= 1.1 * (hi - lo) + 1e-12);
  // The band is drawn: between the first shell's points, half an error above the data, the pixel
  // is tinted with the series colour (not white).
  const Image im(dir.file("shell.png"));
  long tinted = 0;
  for (std::size_t i = 0; i + 1 < s.x.size() && s.x[i + 1] < 3.0; ++i) {
    if (!(s.yerr[i] > 0.0)) continue;
    const auto px = fs.pixel(s.x[i], s.y[i] + 0.5 * s.yerr[i], false);
    const auto p = im.rgb(static_cast<int>(px[0]), static_cast<int>(px[1]));
    tinted += p[0] < 250 || p[1] < 250 || p[2] < 250;
  }
  CHECK(tinted > 10);
}

TEST_CASE("figure cl --log on a dense run: the decay above a marked noise floor, the noise bins left out",
          "[plot][figure][comparison]") {
  const formats::ResultsReader reader(results_file());
  const auto corr = formats::read_corr(reader);
  const auto xi = formats::read_xi(reader);
  const auto* ir = xi.find("integral_ratio");
  REQUIRE(ir != nullptr);
  CorrelationCurve c;
  c.label = "dense";
  c.l = corr.l_centers;
  c.C = corr.C.value;
  c.C_err = corr.C.error;
  c.xi = ir->value;
  c.xi_name = "integral_ratio";
  const Figure f = correlation_comparison({c}, true, "", "");
  // The floor: 2 × the median standard error of the bins with C ≠ 0 (computed here independently).
  std::vector<double> se;
  for (std::size_t i = 0; i < c.C.size(); ++i)
    if (c.C[i] != 0.0 && c.C_err[i] > 0.0) se.push_back(c.C_err[i]);
  std::sort(se.begin(), se.end());
  const double floor = 2.0 * se[se.size() / 2];
  REQUIRE(f.markers.size() == 1);
  CHECK(f.markers[0].at == Approx(floor).epsilon(1e-12));
  // The run has both: a significant decay (bins above 2 se, at least a decade above the floor) and
  // noise (bins within 2 se, left out), so the test can fail either way.
  const auto& d = f.series[0];
  REQUIRE(d.y.size() >= 5);
  std::size_t noisy = 0;
  for (std::size_t i = 0; i < c.C.size(); ++i) noisy += c.C[i] != 0.0 && !(std::abs(c.C[i]) > 2.0 * c.C_err[i]);
  CHECK(noisy > 0);
  CHECK(d.x.size() + noisy <= c.C.size());
  for (std::size_t i = 0; i < d.y.size(); ++i) CHECK(d.y[i] > 2.0 * d.yerr[i]);
  CHECK(*std::max_element(d.y.begin(), d.y.end()) > 10.0 * floor);
  CHECK(d.band);
  // Drawn: the frame's bottom is the floor / 3 (log10), so the floor line and the decay above it
  // are both inside it, and the plot area has ink.
  test::TempDir dir;
  const std::string png = dir.file("cl_log.png");
  const PlotFrame fr = render_figure(f, png, 800, 600);
  CHECK(fr.ymin == Approx(std::log10(floor / 3.0)).margin(1e-9));
  CHECK(std::log10(floor) < fr.ymax);
  const Image im(png);
  CHECK(inked(im, fr) > static_cast<long>(0.005 * (fr.right - fr.left) * (fr.bottom - fr.top)));
}
