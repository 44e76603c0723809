// grancorr-analyze corr end to end: synthetic trajectories written through formats::TrajectoryWriter,
// read back through FrameSource and through the command; results file layout; bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

using namespace grancorr;
using namespace grancorr::analyze;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
constexpr double L = 40.0;
constexpr int pairs_per_side = 5;  // 25 isolated contacts, centres 8 apart (jitter ±0.5)
constexpr int loose = 20;          // grains without contact, with large forces
constexpr int N = 2 * pairs_per_side * pairs_per_side + loose;
constexpr double dcontact = 1.25;

formats::FrameData make_frame(std::int64_t t, bool with_contacts = true) {
  std::mt19937_64 rng(7919ULL * static_cast<std::uint64_t>(t) + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  formats::FrameData f;
  f.step = 5 * t;
  f.time = 0.01 * static_cast<double>(t);
  f.offset = std::fmod(1.3 * static_cast<double>(t), L);
  const formats::LeesEdwardsBox box{L, L, f.offset};
  const double sp = L / pairs_per_side;
  for (int a = 0; a < pairs_per_side; ++a)
    for (int b = 0; b < pairs_per_side; ++b) {
      const double cx = -0.5 * L + (a + 0.5) * sp + (u(rng) - 0.5);
      const double cy = -0.5 * L + (b + 0.5) * sp + (u(rng) - 0.5);
      const double phi = 2 * std::numbers::pi * u(rng);
      const double nx = std::cos(phi), ny = std::sin(phi), fn = 0.5 + u(rng);
      double x0 = cx - 0.5 * dcontact * nx, y0 = cy - 0.5 * dcontact * ny;
      double x1 = cx + 0.5 * dcontact * nx, y1 = cy + 0.5 * dcontact * ny;
      box.wrap(x0, y0);
      box.wrap(x1, y1);
      const auto i = static_cast<std::int32_t>(f.position.size() / 2);
      f.position.insert(f.position.end(), {x0, y0, x1, y1});
      f.force.insert(f.force.end(), {-fn * nx, -fn * ny, fn * nx, fn * ny});  // repulsive, n from i to j
      if (with_contacts) {
        f.pair.insert(f.pair.end(), {i, i + 1});
        f.normal.insert(f.normal.end(), {nx, ny});
        f.force_normal.push_back(fn);
      }
    }
  for (int k = 0; k < loose; ++k) {
    double x = L * (u(rng) - 0.5), y = L * (u(rng) - 0.5);
    box.wrap(x, y);
    f.position.insert(f.position.end(), {x, y});
    f.force.insert(f.force.end(), {1e3 * (u(rng) - 0.5), 1e3 * (u(rng) - 0.5)});
  }
  return f;
}

std::string write_run(const test::TempDir& dir, const std::string& name, int frames, formats::ElementMask elements,
                      bool with_contacts = true, std::int64_t t0 = 0) {
  formats::RunDescription run;
  run.Lx = L;
  run.Ly = L;
  run.diameter.assign(N, 1.0);
  run.mass.assign(N, 1.0);
  run.parameters["grain_count"] = std::int64_t{N};
  formats::WriterOptions opt;
  opt.elements = elements;
  const auto p = dir.file(name);
  formats::TrajectoryWriter w(p, run, opt);
  for (int t = 0; t < frames; ++t) w.append(make_frame(t0 + t, with_contacts));
  w.close();
  return p;
}

constexpr formats::ElementMask force_and_contacts =
    static_cast<unsigned>(formats::Element::force) | static_cast<unsigned>(formats::Element::contacts);

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("corr: frames read through FrameSource equal the frames written", "[corr][command]") {
  test::TempDir dir;
  const auto p = write_run(dir, "a.h5", 6, force_and_contacts);
  FrameNeeds needs;
  needs.force = needs.contacts = true;
  FrameSource src({p}, FrameSelection::parse(":"), needs);
  REQUIRE(src.size() == 6);
  const auto b = CorrelationBinning::make(3.0, 0.05, 4);
  DirectCorrelator d(b, 2);
  for (std::size_t k = 0; k < src.size(); ++k) {
    const auto fr = src.load(k);
    const auto ff = make_force_frame(fr.box, fr.position, fr.force, fr.contacts.pair);
    CHECK(ff.size() == 50);  // the loose grains are left out
    const auto w = make_frame(static_cast<std::int64_t>(k));
    const auto fw = make_force_frame({L, L, w.offset}, w.position, w.force, w.pair);
    FrameHistogram h1, h2;
    d.compute(ff, h1);
    d.compute(fw, h2);
    CHECK(h1.pair_sum == h2.pair_sum);
    CHECK(h1.pair_count == h2.pair_count);
    // Isolated pairs: 25 pairs in the bin of 1.25 (bin 25 of width 0.05), nowhere else.
    double total = 0.0;
    for (double c : h1.pair_count) total += c;
    CHECK(total == 25.0);
  }
}

TEST_CASE("corr command: results file, JSON and CSV agree with the library", "[corr][command]") {
  test::TempDir dir;
  const auto p = write_run(dir, "a.h5", 12, force_and_contacts);
  const auto out = dir.file("r.h5");
  const auto r = test::run_command(exe + " corr " + p + " --method direct --lmax 3 --dl 0.1 --ntheta 4 -o " + out +
                                   " --csv " + dir.file("csv") + " --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["method"] == "direct");
  CHECK(j["frames"] == 12);
  CHECK(j["n_l"] == 30);
  CHECK(j["mean_grains"].get<double>() == 50.0);
  // Eq. 3 on isolated pairs at 1.25 (the centre of bin 12): exactly 1.25.
  CHECK(j["xi_eq3_C_full_range"].get<double>() == Approx(1.25).epsilon(1e-12));

  formats::ResultsReader rr(out);
  const formats::CorrResults c = formats::read_corr(rr);
  const auto& C = c.C.value;
  REQUIRE(C.size() == 30);
  CHECK(c.C_theta.value.size() == 30 * 4);
  CHECK(c.n_theta == 4);
  CHECK(c.l_edges.back() == Approx(3.0));
  CHECK(rr.provenance(formats::ResultsGroup::corr).analysis == "corr");
  CHECK(c.method == "direct");
  // ∫ C d²ℓ = −1/2 in every frame, hence in the mean; C_pair = −1 in the contact bin.
  const auto b = CorrelationBinning::make(3.0, 0.1, 4);
  double integral = 0.0;
  for (int il = 0; il < 30; ++il) integral += C[static_cast<std::size_t>(il)] * b.annulus_area(il);
  CHECK(integral == Approx(-0.5).epsilon(1e-12));
  CHECK(c.C_pair.value[12] == Approx(-1.0).epsilon(1e-12));
  CHECK(c.pair_count.value[12] == 25.0);
  CHECK(c.frame_norm.size() == 12);
  CHECK(c.blocks.has_value());
  // Same numbers from the library on the written frames.
  CorrelationAccumulator acc(b);
  DirectCorrelator d(b, 1);
  FrameHistogram h;
  for (int t = 0; t < 12; ++t) {
    const auto w = make_frame(t);
    d.compute(make_force_frame({L, L, w.offset}, w.position, w.force, w.pair), h);
    acc.add(h);
  }
  const auto lib = acc.finish();
  for (std::size_t k = 0; k < 30; ++k) CHECK(C[k] == Approx(lib.C.value[k]).margin(1e-15));
  std::ifstream csv(dir.file("csv") + "/corr_l.csv");
  std::string header;
  std::getline(csv, header);
  CHECK(header == "l,C,C_err,C_pair,C_pair_err,pair_count");
}

TEST_CASE("corr command: forces recomputed from the contacts, and the consistency check", "[corr][command]") {
  test::TempDir dir;
  const auto p = write_run(dir, "a.h5", 5, force_and_contacts);
  auto r = test::run_command(exe + " corr " + p + " --method direct --lmax 3 --dl 0.1 --check-forces --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  auto j = nlohmann::json::parse(r.output);
  // Stored forces are exactly ∓f_n n of each contact: the check finds rounding only.
  CHECK(j["force_check_max_relative_deviation"].get<double>() < 1e-12);
  const double xi_grain = j["xi_eq3_C_full_range"].get<double>();
  r = test::run_command(exe + " corr " + p + " --method direct --lmax 3 --dl 0.1 --forces contacts --json");
  REQUIRE(r.exit_code == 0);
  j = nlohmann::json::parse(r.output);
  CHECK(j["xi_eq3_C_full_range"].get<double>() == Approx(xi_grain).epsilon(1e-12));
  // A file whose contacts disagree with its forces: the check says how much.
  formats::RunDescription run;
  run.Lx = run.Ly = L;
  run.diameter.assign(N, 1.0);
  run.mass.assign(N, 1.0);
  formats::WriterOptions opt;
  opt.elements = force_and_contacts;
  const auto bad = dir.file("bad.h5");
  {
    formats::TrajectoryWriter w(bad, run, opt);
    auto f = make_frame(0);
    for (auto& v : f.force_normal) v *= 2.0;  // contacts say twice the stored force
    w.append(f);
  }
  r = test::run_command(exe + " corr " + bad + " --lmax 3 --dl 0.1 --check-forces --json");
  REQUIRE(r.exit_code == 0);
  j = nlohmann::json::parse(r.output);
  CHECK(j["force_check_max_relative_deviation"].get<double>() > 0.5);
}

TEST_CASE("corr command: fft and auto, pooled runs", "[corr][command]") {
  test::TempDir dir;
  const auto a = write_run(dir, "a.h5", 6, force_and_contacts);
  const auto b = write_run(dir, "b.h5", 5, force_and_contacts, true, 100);
  const auto out = dir.file("r.h5");
  auto r = test::run_command(exe + " corr " + a + " " + b +
                             " --method fft --grid 128 --assignment pcs --interlace --lmax 6 "
                             "--dl 0.5 --ntheta 2 -o " +
                             out + " --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  auto j = nlohmann::json::parse(r.output);
  CHECK(j["method"] == "fft");
  CHECK(j["frames"] == 11);
  CHECK(j["runs"] == 2);
  const formats::CorrResults c = formats::read_corr(formats::ResultsReader(out));
  REQUIRE(c.sk.has_value());
  CHECK(c.sk->S[0] == Approx(0.0).margin(1e-9));  // Σ F = 0 in every frame
  CHECK(c.sk->block_S.size() == c.blocks->frames.size() * c.sk->S.size());
  r = test::run_command(exe + " corr " + a + " --lmax 6 --dl 0.5 --json");
  REQUIRE(r.exit_code == 0);
  j = nlohmann::json::parse(r.output);
  CHECK(j["method_reason"].get<std::string>().rfind("auto: estimated", 0) == 0);
}

TEST_CASE("corr command: bad input gives one line, exit code 2 and no output file", "[corr][command][bad]") {
  test::TempDir dir;
  const auto good = write_run(dir, "good.h5", 4, force_and_contacts);
  const auto no_contacts = write_run(dir, "nc.h5", 3, static_cast<unsigned>(formats::Element::force));
  const auto no_forces = write_run(dir, "nf.h5", 3, static_cast<unsigned>(formats::Element::contacts));
  const auto empty_contacts = write_run(dir, "ec.h5", 3, force_and_contacts, false);
  const auto out = dir.file("r.h5");
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {no_contacts, "/contacts"},
           {no_forces, "/particles/grains/force"},
           {empty_contacts, "no contact"},
           {good + " --frames 2:9", "outside"},
           {good + " --lmax 1000", "exceeds"},
           {good + " --method fast", "--method"},
           {good + " --assignment quadratic", "--assignment"},
       }) {
    const auto r = test::run_command(exe + " corr " + args + " -q -o " + out);
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(lines(r.output) == 1);
    CHECK(r.output.find(expect) != std::string::npos);
    CHECK(!std::filesystem::exists(out));
  }
}
