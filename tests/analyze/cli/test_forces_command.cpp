// grancorr-analyze forces end to end, on synthetic trajectories written through
// formats::TrajectoryWriter: summaries, results layout, CSV, pooling, bad input (exit 2, one line,
// no output file).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

using namespace grancorr;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;

struct SynthOptions {
  int grains = 200;  // even: grain 2p and 2p+1 form pair p
  int frames = 40;
  bool dense = false;  // F_n = F_bc W, W ~ Exp(1); else F_n = F_bc exactly
  bool frictional = false;
  bool contacts = true;  // false: frames without any contact
  bool velocities = true;
  bool restitution = true;  // write the restitution_normal parameter
  std::uint64_t seed = 1;
};

constexpr double e_n = 0.75, dt = 2e-3, mu = 0.4, L = 40.0;

// Pairs of touching grains spread over the cell; pair p is in contact in a frame with
// probability 1/2, approaching with u_n ~ −Gamma(2, 1/2). Some pairs straddle the Lees–Edwards
// boundary (positions wrapped through LeesEdwardsBox::wrap). Frictional runs: every other contact
// slides (|F_t| = μ F_n), the others have |F_t| = 0.3 μ F_n.
std::string synth(const test::TempDir& dir, const std::string& name, const SynthOptions& o) {
  formats::RunDescription run;
  run.Lx = L;
  run.Ly = L;
  for (int i = 0; i < o.grains; ++i) {
    run.diameter.push_back(1.0 + 0.2 * (i % 3));
    run.mass.push_back(run.diameter.back() * run.diameter.back());
  }
  run.parameters["grain_count"] = std::int64_t{o.grains};
  if (o.restitution) run.parameters["restitution_normal"] = e_n;
  run.parameters["time_step"] = dt;
  run.parameters["friction"] = o.frictional ? mu : 0.0;
  run.parameters["shear_rate"] = 1.0;
  formats::WriterOptions wo;
  wo.frictional = o.frictional;
  if (!o.velocities) wo.elements = formats::all_elements & ~static_cast<unsigned>(formats::Element::contact_velocities);
  const auto path = dir.file(name);
  formats::TrajectoryWriter w(path, run, wo);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::gamma_distribution<double> speed(2.0, 0.5);
  std::exponential_distribution<double> ex(1.0);
  for (int t = 0; t < o.frames; ++t) {
    formats::FrameData f;
    f.step = 10 * t;
    f.time = dt * static_cast<double>(f.step);
    f.offset = std::fmod(3.7 * t, L);
    const formats::LeesEdwardsBox box{L, L, f.offset};
    for (int p = 0; p < o.grains / 2; ++p) {
      // Pair centre: every fifth pair sits on the top edge, so the pair straddles it.
      double cx = L * u(rng), cy = p % 5 == 0 ? 0.5 * L - 0.2 : L * u(rng);
      const double a = 6.283185307179586 * (u(rng) + 0.5);
      const double d = 0.5 * (run.diameter[2 * p] + run.diameter[2 * p + 1]);
      double xi = cx - 0.5 * d * std::cos(a), yi = cy - 0.5 * d * std::sin(a);
      double xj = cx + 0.5 * d * std::cos(a), yj = cy + 0.5 * d * std::sin(a);
      box.wrap(xi, yi);
      box.wrap(xj, yj);
      f.position.insert(f.position.end(), {xi, yi, xj, yj});
      f.velocity.insert(f.velocity.end(), {u(rng), u(rng), u(rng), u(rng)});
      f.force.insert(f.force.end(), {0, 0, 0, 0});
      if (o.frictional) f.angular_velocity.insert(f.angular_velocity.end(), {0.0, 0.0});
      if (!o.contacts || rng() % 2) continue;
      const double un = -speed(rng);
      const double mi = run.mass[2 * p], mj = run.mass[2 * p + 1];
      const double fbc = (1 + e_n) * mi * mj / (mi + mj) * (-un) / dt;
      const double fn = o.dense ? fbc * ex(rng) : fbc;
      f.pair.insert(f.pair.end(), {static_cast<std::int32_t>(2 * p), static_cast<std::int32_t>(2 * p + 1)});
      f.normal.insert(f.normal.end(), {std::cos(a), std::sin(a)});
      f.force_normal.push_back(fn);
      if (o.frictional) f.force_tangential.push_back((p % 2 ? 1.0 : 0.3) * mu * fn * (p % 4 < 2 ? 1 : -1));
      f.velocity_normal_pre.push_back(un);
      f.velocity_tangential_pre.push_back(u(rng));
    }
    w.append(f);
  }
  w.close();
  return path;
}

}  // namespace

TEST_CASE("forces on a binary-collision run: P(f) = P(f_bc), z = 1, pairs as clusters", "[cli][forces]") {
  test::TempDir dir;
  const auto run = synth(dir, "binary.h5", {});
  const auto res = dir.file("results.h5");
  const auto csv = dir.file("csv");
  const auto r = test::run_command(exe + " forces " + run + " -o " + res + " --csv " + csv + " --bootstrap 50");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("f_max") != std::string::npos);
  CHECK(r.output.find("KS = 0.0000") != std::string::npos);
  CHECK(r.output.find("coordination z = 1") != std::string::npos);

  formats::ResultsReader rr(res);
  CHECK(rr.provenance(formats::ResultsGroup::forces).analysis == "forces");
  CHECK(rr.provenance(formats::ResultsGroup::forces).inputs.size() == 1);
  const formats::ForcesResults f = formats::read_forces(rr);
  // F_n = F_bc exactly for every contact; stored as float64, read back, compared in float32
  // inside the accumulator (6e-8 relative), far below the 1e-4 tolerance.
  CHECK(f.comparison.match_fraction == 1.0);
  CHECK(f.comparison.ks <= 1e-3);
  CHECK(f.coordination.z == 1.0);
  CHECK(f.clusters.size == std::vector<std::int64_t>{2});
  // Every pair is a non-winding cluster whose R_g is half its contact distance (d/2 ∈ {0.5, 0.55, 0.6, …}).
  CHECK(f.clusters.mean_rg > 0.5);
  CHECK(f.clusters.mean_rg < 0.61);
  CHECK(f.clusters.wrapping_clusters == 0);
  CHECK(f.pdf_linear.density.size() == 50);
  CHECK(f.pdf_linear.edges.size() == 51);
  CHECK(f.pdf_bc_log.density.size() == 30);
  // u_n ~ Gamma(2) and F_bc ∝ μ_ij u_n: f_max is a peak at f > 0.
  CHECK_FALSE(f.fmax.at_zero);
  CHECK_FALSE(f.friction);  // frictionless run
  std::ifstream lin(csv + "/pdf_linear.csv");
  int lines = 0;
  for (std::string s; std::getline(lin, s);) ++lines;
  CHECK(lines == 51);
  CHECK(std::filesystem::exists(csv + "/kde.csv"));
  CHECK(std::filesystem::exists(csv + "/clusters.csv"));
}

TEST_CASE("forces --json; dense run separates P(f) from P(f_bc); pooling adds frames", "[cli][forces]") {
  test::TempDir dir;
  SynthOptions d;
  d.dense = true;
  const auto dense = synth(dir, "dense.h5", d);
  SynthOptions d2 = d;
  d2.seed = 2;
  const auto dense2 = synth(dir, "dense2.h5", d2);
  const auto r = test::run_command(exe + " forces --json --bootstrap 20 " + dense + " " + dense2);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["frames"] == 80);
  // F_n = F_bc W, W ~ Exp(1): KS ≈ 0.24 in law (test_force_statistics), sampling scatter ~0.02 here.
  CHECK(j["ks"].get<double>() > 0.1);
  CHECK(j["fmax"]["at_zero"] == true);
  CHECK(j["fmax_bc"]["at_zero"] == false);
  CHECK(j["match_fraction"][0].get<double>() < 0.01);
  CHECK(j["coordination"]["z"].get<double>() == 1.0);
  const auto one =
      nlohmann::json::parse(test::run_command(exe + " forces --json --bootstrap 0 --frames 0:20 " + dense).output);
  CHECK(one["frames"] == 20);
}

TEST_CASE("forces on a frictional run: mobilisation and sliding fraction", "[cli][forces][friction]") {
  test::TempDir dir;
  SynthOptions o;
  o.frictional = true;
  const auto run = synth(dir, "fr.h5", o);
  const auto res = dir.file("r.h5");
  const auto r = test::run_command(exe + " forces --friction --bootstrap 0 -o " + res + " " + run);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const formats::ForcesResults f = formats::read_forces(formats::ResultsReader(res));
  REQUIRE(f.friction);
  // Pairs p odd slide (|F_t| = μ F_n); the sample has about half of each: within 5 binomial σ.
  const double s = f.friction->sliding_fraction;
  const double n = static_cast<double>(f.friction->contacts);
  CHECK(std::abs(s - 0.5) <= 5.0 * std::sqrt(0.25 / n));
  CHECK(f.friction->coulomb_violation_fraction == 0.0);
  const auto& m = f.friction->mobilisation.density;
  REQUIRE(m.size() == 20);
  // Mobilisation 0.3 exactly for the others: bin [0.3, 0.35) holds them.
  CHECK(m[6] * 0.05 == Approx(1.0 - s).epsilon(1e-9));
}

TEST_CASE("forces keeps other analyses' groups in an existing results file", "[cli][forces]") {
  test::TempDir dir;
  const auto run = synth(dir, "b.h5", {});
  const auto res = dir.file("r.h5");
  {
    formats::ResultsWriter w(res, formats::ResultsWriter::Mode::create);
    formats::Provenance p;
    p.analysis = "other";
    w.begin_group("other", p);
    w.write("/other/x", std::vector<double>{1, 2, 3}, {3});
    w.commit();
  }
  const auto r = test::run_command(exe + " forces --bootstrap 0 -o " + res + " " + run);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  formats::ResultsReader rr(res);
  CHECK(rr.exists("/other/x"));
  CHECK(rr.has(formats::ResultsGroup::forces));
}

TEST_CASE("forces: bad input gives one line, exit code 2 and no output file", "[cli][forces][bad]") {
  test::TempDir dir;
  SynthOptions none;
  none.contacts = false;
  SynthOptions novel;
  novel.velocities = false;
  SynthOptions noe;
  noe.restitution = false;
  const auto empty = synth(dir, "empty.h5", none);
  const auto no_vel = synth(dir, "novel.h5", novel);
  const auto no_e = synth(dir, "noe.h5", noe);
  const auto frictionless = synth(dir, "fl.h5", {});
  for (const auto& [args, expect] :
       std::vector<std::pair<std::string, std::string>>{{empty, "no contacts"},
                                                        {no_vel, "pre-solve"},
                                                        {no_e, "restitution_normal"},
                                                        {"--friction " + frictionless, "frictionless"},
                                                        {"--frames 0:99 " + frictionless, "outside"},
                                                        {dir.file("missing.h5"), "missing.h5"}}) {
    const auto out = dir.file("out.h5");
    const auto r = test::run_command(exe + " forces -o " + out + " " + args);
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(expect) != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);  // one line
    CHECK_FALSE(std::filesystem::exists(out));
    // Nothing but the output file was meant to appear: no temporary left beside it.
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      CHECK(e.path().extension() == ".h5");
    }
  }
}
