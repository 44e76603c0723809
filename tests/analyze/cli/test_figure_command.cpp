// grancorr-analyze figure: each kind on results made here from two data-sample runs (corr, xi,
// aniso and forces run as a user runs them), read back as PNG (size, the runs' colours in the
// plot), and the refusals (exit 2, one line naming the file and what is missing, nothing written).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "analyze/pictures/png_check.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "refusal_check.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
const std::string samples = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/";

// Results of two sheared runs (ν = 0.70 and 0.80, e = 0.5), made once for all the cases here.
struct Results {
  test::TempDir dir;
  std::string a, b, corr_only;
  Results() {
    a = dir.file("transition.h5");
    b = dir.file("dense.h5");
    corr_only = dir.file("corr_only.h5");
    const std::pair<std::string, std::string> runs[] = {{"transition_nu0.70_e0.5_mu0.h5", a},
                                                        {"dense_nu0.80_e0.5_mu0.h5", b}};
    for (const auto& [run, res] : runs) {
      for (const std::string& step :
           {" corr " + samples + run + " --method direct --lmax 6 --dl 0.1 --ntheta 8 --threads 1 -q -o " + res,
            " xi " + res + " --bootstrap 50", " aniso " + res + " --bootstrap 20",
            " forces " + samples + run + " --bootstrap 20 -o " + res}) {
        const auto r = test::run_command(exe + step);
        INFO(step << ": " << r.output);
        REQUIRE(r.exit_code == 0);
      }
    }
    const auto r = test::run_command(exe + " corr " + samples + "transition_nu0.70_e0.5_mu0.h5" +
                                     " --method direct --lmax 4 --dl 0.1 --threads 1 -q -o " + corr_only);
    REQUIRE(r.exit_code == 0);
  }
};

const Results& results() {
  static const Results r;
  return r;
}

// The PNG is there at the size asked, and both runs' colours are drawn in quantity: markers and
// error bars of dozens of bins, far above the legend's sample of each colour (a few dozen pixels).
void check_two_runs(const std::string& png, int w, int h, long at_least) {
  const auto c = test::check_png(png);
  REQUIRE(c.ok);
  CHECK(c.width == w);
  CHECK(c.height == h);
  CHECK(c.non_white < static_cast<long>(w) * h / 2);
  for (std::size_t s = 0; s < 2; ++s) {
    const long n = c.count(analyze::series_colour(s));
    INFO("series " << s << ": " << n << " pixels");
    CHECK(n > at_least);
  }
}

}  // namespace

TEST_CASE("figure cl: C(l) of two runs with their exp(-l/xi), linear and log", "[figure_command]") {
  const auto& R = results();
  test::TempDir out;
  auto r = test::run_command(exe + " figure cl " + R.a + " " + R.b + " --label nu -o " + out.file("cl.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_two_runs(out.file("cl.png"), 800, 600, 300);
  r = test::run_command(exe + " figure cl " + R.a + " " + R.b + " --log --width 640 --height 480 -o " +
                        out.file("log.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_two_runs(out.file("log.png"), 640, 480, 200);
  r = test::run_command(exe + " figure cl " + R.a + " -o " + out.file("cl.svg"));
  REQUIRE(r.exit_code == 0);
  CHECK(fs::file_size(out.file("cl.svg")) > 1000);
}

TEST_CASE("figure xi-theta: two runs, and the collapse's pooled fit equals aniso's on one run", "[figure_command]") {
  const auto& R = results();
  test::TempDir out;
  auto r = test::run_command(exe + " figure xi-theta " + R.a + " " + R.b + " --label nu -o " + out.file("xt.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_two_runs(out.file("xt.png"), 800, 600, 100);
  r = test::run_command(exe + " figure xi-theta --collapse " + R.a + " " + R.b + " -o " + out.file("col.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_two_runs(out.file("col.png"), 800, 600, 100);
  // The same run twice: the pooled fit is the run's own Eq. 5 fit, as aniso wrote it.
  r = test::run_command(exe + " figure xi-theta --collapse " + R.a + " " + R.a + " -o " + out.file("twice.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // The line "... a0 = A +- E, theta0 = T +- E rad, ...": its words from "a0".
  const auto at = r.output.find("a0 = ");
  REQUIRE(at != std::string::npos);
  std::istringstream words(r.output.substr(at));
  std::string a0_name, eq_a0, a0, pm_a0, a0_se, theta0_name, eq_theta0, theta0, pm_theta0;
  words >> a0_name >> eq_a0 >> a0 >> pm_a0 >> a0_se >> theta0_name >> eq_theta0 >> theta0 >> pm_theta0;
  REQUIRE(pm_a0 == "+-");
  REQUIRE(theta0_name == "theta0");
  REQUIRE(pm_theta0 == "+-");
  const auto aniso = formats::read_aniso(formats::ResultsReader(R.a));
  REQUIRE(aniso.fit);
  // Printed with 4 significant digits.
  CHECK(std::stod(a0) == Approx(aniso.fit->a0).epsilon(1e-3));
  CHECK(std::stod(theta0) == Approx(aniso.fit->theta0).epsilon(1e-3).margin(1e-4));
}

TEST_CASE("figure pdf: one panel per run, P(f) and P(f_bc)", "[figure_command]") {
  const auto& R = results();
  test::TempDir out;
  const auto r =
      test::run_command(exe + " figure pdf " + R.a + " " + R.b + " --label nu --xi-el 1.0 -o " + out.file("pdf.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto c = test::check_png(out.file("pdf.png"));
  REQUIRE(c.ok);
  CHECK(c.width == 1120);  // two panels side by side, 560 × 420 each
  CHECK(c.height == 420);
  // Each panel shows P(f) (colour 0) and P(f_bc) (colour 1), counted below the legend (the top
  // 30 % of a panel), where nothing else has these colours: 0 pixels if a curve were missing.
  for (double x0 : {0.0, 0.5}) {
    CHECK(c.count(analyze::series_colour(0), 12, x0, x0 + 0.5, 0.3, 1.0) > 100);
    CHECK(c.count(analyze::series_colour(1), 12, x0, x0 + 0.5, 0.3, 1.0) > 10);
  }
}

TEST_CASE("figure xy: a CSV table, one series per group, error bars and lines", "[figure_command]") {
  test::TempDir out;
  const auto csv = out.file("t.csv");
  std::ofstream(csv) << "path,e,nu,xi,xi_se\n";
  {
    std::ofstream f(csv, std::ios::app);
    for (int i = 0; i < 10; ++i) {
      const double nu = 0.5 + 0.03 * i;
      f << "r" << i << ",0.25," << nu << "," << 1 + 10 * std::pow(nu, 4) << ",0.1\n";
      f << "s" << i << ",0.75," << nu << "," << 1 + 3 * std::pow(nu, 4) << ",0.1\n";
    }
  }
  const auto r = test::run_command(exe + " figure xy " + csv + " --x nu --y xi --yerr xi_se --group e --log-y" +
                                   " --hline 1.25 --vline 0.8 -o " + out.file("xy.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_two_runs(out.file("xy.png"), 800, 600, 100);
  // A line option takes one value: the table after it is still the table.
  const auto r2 =
      test::run_command(exe + " figure xy --x nu --y xi --hline 1.25 --hline 2 " + csv + " -o " + out.file("xy2.png"));
  INFO(r2.output);
  CHECK(r2.exit_code == 0);
  CHECK(fs::exists(out.file("xy2.png")));
}

TEST_CASE("figure: bad input is one line naming the file and what is missing, nothing written", "[figure_command]") {
  const auto& R = results();
  test::TempDir out;
  const auto png = out.file("f.png");
  std::ofstream(out.file("text.h5")) << "not HDF5\n";
  std::ofstream(out.file("t.csv")) << "x,y\n1,NaN\n2,NaN\n";
  const test::Refusal cases[] = {
      {" figure xi-theta " + R.a + " " + R.corr_only + " -o " + png, R.corr_only},  // no /aniso
      {" figure pdf " + R.corr_only + " -o " + png, "/forces"},
      {" figure cl " + R.a + " " + out.file("text.h5") + " -o " + png, out.file("text.h5")},
      {" figure cl " + samples + "dense_nu0.80_e0.5_mu0.h5 -o " + png, "dense_nu0.80"},  // a run, not results
      {" figure cl " + R.a + " -o " + out.file("f.gif"), "unknown figure format"},
      {" figure cl " + R.a + " -o " + out.file("nodir/f.png"), "no directory"},
      {" figure cl " + R.a + " --label temperature -o " + png, "--label"},
      {" figure cl " + R.a + " --estimator nonesuch -o " + png, "no estimator nonesuch"},
      {" figure xy " + out.file("t.csv") + " --x x --y z -o " + png, "no column 'z'"},
      {" figure xy " + out.file("t.csv") + " --x x --y y -o " + png, "no row with finite"},
      {" figure xy " + out.file("none.csv") + " --x x --y y -o " + png, "cannot open"},
      {" figure pdf " + R.a + " --xi-el -1 -o " + png, "--xi-el"},
  };
  for (const auto& c : cases) {
    test::check_refused(exe + c.args, c.says);
    CHECK_FALSE(fs::exists(png));
  }
  // Nothing but the inputs: no figure, no temporary, no scratch directory of the panels.
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(out.path())) ++entries;
  CHECK(entries == 2);
}

TEST_CASE("figure --label needs the run: a results file whose run is gone is refused", "[figure_command]") {
  test::TempDir dir;
  const auto run = dir.file("run.h5"), res = dir.file("res.h5");
  fs::copy_file(samples + "transition_nu0.70_e0.5_mu0.h5", run);
  auto r = test::run_command(exe + " corr " + run + " --method direct --lmax 3 --dl 0.1 --threads 1 -q -o " + res);
  REQUIRE(r.exit_code == 0);
  r = test::run_command(exe + " figure cl " + res + " --label e -o " + dir.file("ok.png"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  fs::remove(run);
  test::check_refused(exe + " figure cl " + res + " --label e -o " + dir.file("f.png"), "cannot be opened");
  CHECK_FALSE(fs::exists(dir.file("f.png")));
  // Without --label it still draws, in the run's own length unit, and says so.
  r = test::run_command(exe + " figure cl " + res + " -o " + dir.file("f.png"));
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("own units") != std::string::npos);
}
