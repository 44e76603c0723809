// grancorr-analyze plot and snapshot end to end on sample files; bad input gives exit code 2.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "formats/random_run.hpp"
#include "common/batch_table.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {
const std::string exe = GRANCORR_ANALYZE_EXE;

// A results file with the groups the plot command draws (corr, xi, aniso, forces), through the
// typed writers; only what the figures show is filled in with care. zero_forces: P(f) is 0
// everywhere, so that the forces figure (drawn last, on a log axis) has nothing to draw.
std::string sample_results(const test::TempDir& dir, bool zero_forces = false) {
  const auto input = dir.file("run.h5");
  test::write_random_run(input, 10, 1, formats::WriterOptions{});
  const auto path = dir.file("res.h5");
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::create);
  formats::Provenance p;
  p.analysis = "corr";
  p.inputs.push_back(formats::InputIdentity::of(input));
  formats::CorrResults c;
  c.method = "direct";
  c.dl = 0.1;
  c.n_l = 60;
  c.n_theta = 1;
  c.l_max = 6.0;
  for (int i = 0; i <= 60; ++i) c.l_edges.push_back(0.1 * i);
  for (int i = 0; i < 60; ++i) {
    c.l_centers.push_back(0.05 + 0.1 * i);
    c.C.value.push_back(std::exp(-c.l_centers.back() / 1.2) * std::cos(c.l_centers.back() * 4));
    c.C.error.push_back(0.01);
  }
  c.theta_edges = {0.0, M_PI};
  c.theta_centers = {M_PI / 2};
  c.C_theta = c.C_pair = c.C_pair_theta = c.pair_count = c.pair_sum = c.C;
  c.pair_count_theta = c.pair_sum_theta = c.C.value;
  formats::write(w, p, c);
  p.analysis = "xi";
  formats::XiResults x;
  x.source = "/corr/C";
  x.estimators.resize(2);
  x.estimators[0].name = "integral_ratio";
  x.estimators[0].value = 1.1;
  x.estimators[1].name = "envelope";
  x.estimators[1].value = 1.25;
  formats::write(w, p, x);
  p.analysis = "aniso";
  formats::AnisoResults a;
  a.fit.emplace();
  for (int i = 0; i < 12; ++i) {
    a.theta.push_back(M_PI * (i + 0.5) / 12);
    a.fit->ratio.push_back(1 - 0.21 * std::sin(2 * (a.theta.back() - 0.013)));
    a.fit->ratio_se.push_back(0.02);
  }
  a.xi = a.xi_se = a.fit->ratio;
  a.xi_not_applicable.assign(12, "");
  a.fit->a0 = 0.21;
  a.fit->theta0 = 0.013;
  formats::write(w, p, a);
  p.analysis = "forces";
  formats::ForcesResults f;
  for (int i = 0; i < 30; ++i) {
    const double x0 = 0.05 + 0.15 * i;
    f.pdf_log.centers.push_back(x0);
    f.pdf_log.density.push_back(zero_forces ? 0.0 : std::exp(-x0));
    f.pdf_log.error.push_back(0.01);
    f.pdf_bc_log.density.push_back(zero_forces ? 0.0 : x0 * std::exp(-x0));
  }
  f.pdf_log.count = f.pdf_log.error;
  f.pdf_log.edges.assign(31, 0.0);
  f.pdf_bc_log.centers = f.pdf_log.centers;
  f.pdf_bc_log.error = f.pdf_bc_log.count = f.pdf_log.error;
  f.pdf_bc_log.edges = f.pdf_log.edges;
  f.pdf_linear = f.pdf_log;
  f.pdf_bc_linear = f.pdf_bc_log;
  f.fmax.f_max = 0.0;
  formats::write(w, p, f);
  w.commit();
  return path;
}
}  // namespace

TEST_CASE("plot draws every result of a results file", "[cli][plot]") {
  test::TempDir dir;
  const auto res = sample_results(dir);
  for (const char* format : {"png", "svg"}) {
    const auto out = dir.file(std::string("figs_") + format);
    const auto r = test::run_command(exe + " plot " + res + " --out " + out + " --format " + format);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    for (const char* name : {"corr_C", "corr_logC", "aniso_xi_theta", "aniso_polar", "forces_Pf"}) {
      const auto p = fs::path(out) / (std::string(name) + "." + format);
      INFO(p);
      REQUIRE(fs::exists(p));
      CHECK(fs::file_size(p) > 1000);
    }
  }
}

TEST_CASE("plot and snapshot: bad input gives one line and exit code 2, no output", "[cli][plot][bad]") {
  test::TempDir dir;
  const auto text = dir.file("t.h5");
  std::ofstream(text) << "not hdf5";
  const auto out = dir.file("none");
  for (const std::string& args : {"plot " + dir.file("missing.h5") + " --out " + out, "plot " + text + " --out " + out,
                                  "plot " + text + " --format gif --out " + out,
                                  "snapshot " + dir.file("missing.h5") + " -o " + dir.file("s.png")}) {
    const auto r = test::run_command(exe + " " + args);
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(dir.file("s.png")));
  }
  // A results file with nothing to plot.
  {
    formats::ResultsWriter w(dir.file("empty.h5"), formats::ResultsWriter::Mode::create);
    w.attribute("/", "note", std::string("empty"));
    w.commit();
  }
  const auto r = test::run_command(exe + " plot " + dir.file("empty.h5") + " --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no results to plot") != std::string::npos);
}

TEST_CASE("plot writes all its figures or none: an error in the last one leaves --out as it was", "[cli][plot][bad]") {
  test::TempDir dir;
  const auto res = sample_results(dir, true);
  const std::vector<std::string> names{"corr_C.png", "corr_logC.png", "aniso_xi_theta.png", "aniso_polar.png"};
  // --out did not exist: it is not left behind.
  {
    const auto out = dir.file("new");
    const auto r = test::run_command(exe + " plot " + res + " --out " + out);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(out + "/forces_Pf.png: nothing to plot") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // --out holds an earlier figure: it is kept as it was, and nothing is added.
  {
    const auto out = dir.file("old");
    fs::create_directories(out);
    std::ofstream(fs::path(out) / "corr_C.png") << "earlier figure";
    const auto r = test::run_command(exe + " plot " + res + " --out " + out);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    std::ifstream f(fs::path(out) / "corr_C.png");
    std::string kept;
    std::getline(f, kept);
    CHECK(kept == "earlier figure");
    CHECK(std::distance(fs::directory_iterator(out), fs::directory_iterator()) == 1);
  }
  // A figure's place taken by a directory: found before anything is written.
  {
    const test::TempDir other;
    const auto good = sample_results(other);
    const auto out = other.file("taken");
    fs::create_directories(fs::path(out) / "forces_Pf.png");
    const auto r = test::run_command(exe + " plot " + good + " --out " + out);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("forces_Pf.png") != std::string::npos);
    for (const auto& n : names) CHECK_FALSE(fs::exists(fs::path(out) / n));
  }
}

TEST_CASE("plot removes the staging directories of killed plots in --out, not a live one's", "[cli][plot]") {
  test::TempDir dir;
  const auto res = sample_results(dir);
  const auto out = dir.file("figs");
  // A pid that is certainly dead: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  REQUIRE(::waitpid(child, nullptr, 0) == child);
  const fs::path stale = fs::path(out) / (".plot.tmp." + std::to_string(child));
  const fs::path live = fs::path(out) / (".plot.tmp." + std::to_string(::getppid()));
  for (const auto& d : {stale, live}) {
    fs::create_directories(d);
    std::ofstream(d / "corr_C.png") << "half-drawn";
  }
  const auto r = test::run_command(exe + " plot " + res + " --out " + out);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(live / "corr_C.png"));
  CHECK(fs::exists(fs::path(out) / "corr_C.png"));
}

TEST_CASE("plot draws the figures of a batch table in each format", "[cli][plot][batch]") {
  test::TempDir dir;
  const auto table = dir.file("batch.h5");
  test::write_batch_table(table);
  // The first bytes of each format: PNG signature, an XML/SVG document, %PDF.
  const std::vector<std::pair<std::string, std::string>> formats{{"png", "\x89PNG"}, {"svg", "<?xml"}, {"pdf", "%PDF"}};
  for (const auto& [format, magic] : formats) {
    const auto out = dir.file("figs_" + format);
    const auto r = test::run_command(exe + " plot " + table + " --out " + out + " --format " + format +
                                     " --width 640 --height 480");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    for (const char* name : {"batch_xi_nu", "batch_nu_bc", "batch_fmax_nu", "batch_state_diagram"}) {
      const auto p = fs::path(out) / (std::string(name) + "." + format);
      INFO(p);
      REQUIRE(fs::exists(p));
      CHECK(fs::file_size(p) > 1000);
      std::string head(magic.size(), '\0');
      std::ifstream(p, std::ios::binary).read(head.data(), static_cast<std::streamsize>(head.size()));
      CHECK(head == magic);
    }
  }
}

TEST_CASE("plot: a damaged batch table gives one line naming the column and exit code 2, no figures",
          "[cli][plot][batch][bad]") {
  test::TempDir dir;
  for (const std::string broken : {"missing:xi_integral_ratio_err", "short:nu", "missing:status"}) {
    const auto table = dir.file("bad.h5");
    test::write_batch_table(table, broken);
    const auto out = dir.file("none");
    const auto r = test::run_command(exe + " plot " + table + " --out " + out);
    INFO(broken << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(r.output.find(table) != std::string::npos);
    CHECK(r.output.find("/batch/runs/" + broken.substr(broken.find(':') + 1)) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("snapshot writes a picture of a frame, or a numbered series", "[cli][snapshot]") {
  test::TempDir dir;
  const auto run = dir.file("run.h5");
  test::write_random_run(run, 40, 4);
  auto r = test::run_command(exe + " snapshot " + run + " --frame 2 -o " + dir.file("one.png") + " --width 400");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::file_size(dir.file("one.png")) > 1000);
  r = test::run_command(exe + " snapshot " + run + " --frames 1:4:2 -o " + dir.file("series.png"));
  REQUIRE(r.exit_code == 0);
  CHECK(fs::exists(dir.file("series_00001.png")));
  CHECK(fs::exists(dir.file("series_00003.png")));
  CHECK_FALSE(fs::exists(dir.file("series_00002.png")));
  r = test::run_command(exe + " snapshot " + run + " --frame 9 -o " + dir.file("bad.png"));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("outside the file's 4 frames") != std::string::npos);
}
