// grancorr-analyze xi and aniso end to end: on results files holding a synthetic /corr group
// (written through formats' typed writer, FORMAT.md "Results files"), on a synthetic
// trajectory (C computed first by the corr step), and on bad input (exit 2, one line, no output).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

using namespace grancorr;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
constexpr double pi = std::numbers::pi;

// A /corr group: C(ℓ) = e^(−ℓ/ξ) and C(ℓ,θ) = e^(−ℓ/ξ(θ)), ξ(θ) = ξ(1 − a0 sin 2(θ − θ0)), on
// ℓ ∈ [0, 12) with dℓ = 0.05, nθ = 12, K = 20 blocks of Gaussian noise (sd of the mean `noise`),
// the block samples stored unless `blocks` is false. C_pair is a copy of C (the commands read one).
void write_corr(const std::string& path, double xi, double a0, double theta0, double noise, std::uint64_t seed,
                bool blocks = true, double oz_xi = 0.0) {
  const int nl = 240, nt = 12, K = 20;
  const double dl = 0.05;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise * std::sqrt(static_cast<double>(K)));
  std::vector<double> le(nl + 1), lc(nl), th(nt), te(nt + 1);
  for (int i = 0; i <= nl; ++i) le[static_cast<std::size_t>(i)] = dl * i;
  for (int i = 0; i < nl; ++i) lc[static_cast<std::size_t>(i)] = dl * (i + 0.5);
  for (int j = 0; j < nt; ++j) th[static_cast<std::size_t>(j)] = pi * (j + 0.5) / nt;
  for (int j = 0; j <= nt; ++j) te[static_cast<std::size_t>(j)] = pi * j / nt;
  // blocks[k][il*nt + it]
  std::vector<std::vector<double>> bt(K, std::vector<double>(nl * nt));
  for (int k = 0; k < K; ++k)
    for (int il = 0; il < nl; ++il)
      for (int it = 0; it < nt; ++it) {
        const double x = xi * (1 - a0 * std::sin(2 * (th[static_cast<std::size_t>(it)] - theta0)));
        bt[static_cast<std::size_t>(k)][static_cast<std::size_t>(il * nt + it)] =
            std::exp(-lc[static_cast<std::size_t>(il)] / x) + g(rng);
      }
  auto mean_se = [&](const std::vector<std::vector<double>>& b, std::vector<double>& m, std::vector<double>& se) {
    const std::size_t n = b[0].size();
    m.assign(n, 0.0);
    se.assign(n, 0.0);
    for (const auto& row : b)
      for (std::size_t i = 0; i < n; ++i) m[i] += row[i] / K;
    for (const auto& row : b)
      for (std::size_t i = 0; i < n; ++i) se[i] += (row[i] - m[i]) * (row[i] - m[i]) / (K - 1);
    for (auto& v : se) v = std::sqrt(v / K);
  };
  // The isotropic C is a pure exponential with ξ (its own noise, independent of the angular one).
  std::vector<std::vector<double>> bi(K, std::vector<double>(nl));
  for (auto& row : bi)
    for (int il = 0; il < nl; ++il)
      row[static_cast<std::size_t>(il)] = std::exp(-lc[static_cast<std::size_t>(il)] / xi) + g(rng);
  std::vector<double> C, Ce, Ct, Cte;
  mean_se(bi, C, Ce);
  mean_se(bt, Ct, Cte);
  std::vector<double> flat_i, flat_t, frames(K, 50.0);
  for (const auto& row : bi) flat_i.insert(flat_i.end(), row.begin(), row.end());
  for (const auto& row : bt) flat_t.insert(flat_t.end(), row.begin(), row.end());

  formats::CorrResults c;
  c.method = "direct";
  c.method_reason = "synthetic";
  c.l_max = dl * nl;
  c.dl = dl;
  c.n_l = nl;
  c.n_theta = nt;
  c.box_limit = c.l_max;
  c.frames = 50 * K;
  c.runs = 1;
  c.forces = "grain";
  c.l_edges = le;
  c.l_centers = lc;
  c.theta_edges = te;
  c.theta_centers = th;
  c.C = {C, Ce};
  c.C_pair = c.C;
  c.C_theta = {Ct, Cte};
  c.C_pair_theta = c.C_theta;
  c.pair_count = {std::vector<double>(nl, 1.0), std::vector<double>(nl, 0.0)};
  c.pair_sum = c.pair_count;
  c.pair_count_theta.assign(nl * nt, 1.0);
  c.pair_sum_theta = c.pair_count_theta;
  if (blocks) c.blocks = formats::CorrBlocks{frames, flat_i, flat_i, flat_t, flat_t, frames};
  if (oz_xi > 0) {
    // S(k) = 4/(1 + k²ξ²) + 1 on k = 2πn/60, n = 1..40, noise 2 % of S (no block samples).
    formats::CorrStructureFactor sk;
    const double dk = 2 * pi / 60;
    for (int n = 0; n <= 40; ++n) sk.k_edges.push_back(dk * (n + 0.5));
    for (int n = 1; n <= 40; ++n) {
      const double k = dk * n, v = 4 / (1 + k * k * oz_xi * oz_xi) + 1;
      std::normal_distribution<double> e(0.0, 0.02 * v);
      sk.k_centers.push_back(k);
      sk.S.push_back(v + e(rng));
      sk.S_err.push_back(0.02 * v);
    }
    sk.S_theta = sk.S;
    sk.modes.assign(sk.S.size(), 1.0);
    c.sk = std::move(sk);
  }
  formats::Provenance p;
  p.analysis = "corr";
  p.command_line = "synthetic";
  p.options_json = "{}";
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::create);
  formats::write(w, p, c);
  w.commit();
}

nlohmann::json parse_json(const std::string& out) {
  const auto b = out.find('{');
  REQUIRE(b != std::string::npos);
  return nlohmann::json::parse(out.substr(b));
}

// Runs grancorr-analyze with `args` (which ask for --json); it must succeed. Its JSON output.
nlohmann::json run_json(const std::string& args) {
  const auto r = test::run_command(exe + args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return parse_json(r.output);
}

const nlohmann::json* row(const nlohmann::json& j, const std::string& name) {
  for (const auto& r : j["estimators"])
    if (r["estimator"] == name) return &r;
  return nullptr;
}

}  // namespace

TEST_CASE("xi on a results file: table, JSON, /xi group, xi_el and regime", "[cli][xi]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5");
  write_corr(res, 1.0, 0.0, 0.0, 0.005, 1);

  const auto t = test::run_command(exe + " xi " + res + " --bootstrap 100 --xi-el 0.5");
  INFO(t.output);
  REQUIRE(t.exit_code == 0);
  CHECK(t.output.find("integral_ratio") != std::string::npos);
  CHECK(t.output.find("not applicable: C has no sign change") != std::string::npos);  // damped oscillation
  CHECK(t.output.find("no S(k)") != std::string::npos);                               // OZ without the FFT path
  CHECK(t.output.find("network") != std::string::npos);                               // ξ/ξ_el ≈ 2

  const auto j = run_json(" xi " + res + " --bootstrap 100 --json --estimators ratio,env,m2");
  REQUIRE(j["estimators"].size() == 3);
  for (const char* name : {"integral_ratio", "envelope", "second_moment"}) {
    const auto* e = row(j, name);
    REQUIRE(e != nullptr);
    INFO(name);
    REQUIRE((*e)["applicable"] == true);
    // A calibrated SE makes a 5σ miss a 1-in-10⁶ event; 0.002 covers the midpoint-rule bias.
    CHECK(std::abs((*e)["xi"].get<double>() - 1.0) < 5 * (*e)["standard_error"].get<double>() + 0.002);
    CHECK((*e)["error_method"].get<std::string>().find("block bootstrap, 20 blocks") != std::string::npos);
  }
  formats::ResultsReader rr(res);
  CHECK(rr.has(formats::ResultsGroup::corr));  // the other group is kept
  CHECK(rr.provenance(formats::ResultsGroup::xi).analysis == "xi");
  const formats::XiResults x = formats::read_xi(rr);
  CHECK(x.estimators.size() == 3);
  const auto* ir = x.find("integral_ratio");
  REQUIRE(ir != nullptr);
  CHECK(ir->applicable);
  CHECK(std::abs(ir->value - 1.0) < 0.05);
  CHECK(x.cutoff_scan_xi.size() == 240);
  CHECK(ir->rule.find("midpoint rule") != std::string::npos);
  CHECK(x.source == "/corr/C");

  // A later analysis updating the same file keeps /xi (its groups must survive the copy).
  const auto a = test::run_command(exe + " aniso " + res + " --bootstrap 20");
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  formats::ResultsReader r2(res);
  CHECK(formats::read_xi(r2).estimators.size() == 3);
  CHECK(formats::read_aniso(r2).theta.size() == 12);
  CHECK(r2.has(formats::ResultsGroup::corr));
}

TEST_CASE("xi reads S(k) of the FFT path for the Ornstein-Zernike fit", "[cli][xi]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5");
  write_corr(res, 1.0, 0.0, 0.0, 0.005, 7, true, 3.0);
  const auto j = run_json(" xi " + res + " --estimators oz --bootstrap 200 --json");
  const auto* e = row(j, "ornstein_zernike");
  REQUIRE(e != nullptr);
  REQUIRE((*e)["applicable"] == true);
  // Without block samples of S the bootstrap is parametric (independent bins, as simulated here).
  CHECK((*e)["error_method"].get<std::string>().find("parametric") != std::string::npos);
  CHECK(std::abs((*e)["xi"].get<double>() - 3.0) < 5 * (*e)["standard_error"].get<double>());
  CHECK((*e)["standard_error"].get<double>() < 0.3);
  CHECK(std::abs((*e)["details"]["background"].get<double>() - 1.0) < 0.2);
}

TEST_CASE("xi_el from a reference results file, same estimators and options", "[cli][xi]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5"), ref = dir.file("ref.h5"), out = dir.file("out.h5");
  write_corr(res, 1.0, 0.0, 0.0, 0.003, 2);
  write_corr(ref, 0.9, 0.0, 0.0, 0.003, 3);
  const auto j = run_json(" xi " + res + " --estimators ratio --bootstrap 100 --json --xi-el " + ref + " -o " + out);
  const auto* e = row(j, "integral_ratio");
  REQUIRE(e != nullptr);
  const double ratio = (*e)["ratio_to_xi_el"].get<double>(), se = (*e)["ratio_standard_error"].get<double>();
  CHECK(std::abs(ratio - 1.0 / 0.9) < 5 * se + 0.003);
  CHECK((*e)["regime"] == "binary-collision");
  formats::ResultsReader o(out);
  CHECK(formats::read_xi(o).find("integral_ratio") != nullptr);
  CHECK(o.provenance(formats::ResultsGroup::xi).inputs.size() == 2);
}

TEST_CASE("aniso on a results file recovers a0 and theta0", "[cli][aniso]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5");
  write_corr(res, 1.0, 0.21, 0.013, 0.003, 4);
  const auto j = run_json(" aniso " + res + " --bootstrap 200 --json");
  REQUIRE(j["applicable"] == true);
  const double a0 = j["a0"][0], a0_se = j["a0"][1], t0 = j["theta0"][0], t0_se = j["theta0"][1];
  CHECK(std::abs(a0 - 0.21) < 5 * a0_se + 0.003);
  CHECK(std::abs(t0 - 0.013) < 5 * t0_se + 0.01);
  CHECK(std::abs(j["compression_offset"].get<double>() - 0.013) < 5 * t0_se + 0.01);
  CHECK(j["blocks"].get<std::string>().find("20 block samples") != std::string::npos);
  const formats::AnisoResults an = formats::read_aniso(formats::ResultsReader(res));
  REQUIRE(an.fit);
  CHECK(an.theta.size() == 12);
  CHECK(an.fit->harmonics.size() == 3);
  CHECK(an.fit->a0 == Approx(a0));
  // Without block samples the command says it falls back to the parametric bootstrap.
  const auto res2 = dir.file("res2.h5");
  write_corr(res2, 1.0, 0.21, 0.013, 0.003, 5, false);
  const auto r2 = test::run_command(exe + " aniso " + res2 + " --bootstrap 50");
  INFO(r2.output);
  REQUIRE(r2.exit_code == 0);
  CHECK(r2.output.find("parametric bootstrap") != std::string::npos);
}

// The /corr group written by `corr` has 25 string attributes; this chain (corr, then /xi written into
// the same file by an update) is what crashed HDF5 1.10.8 before formats/ stored them fixed-length.
TEST_CASE("xi on a trajectory computes C first (equal and opposite pairs at d: xi = d)", "[cli][xi]") {
  // Isolated pairs of grains at distance d = 1.02 with F^i = −F^j: C(ℓ) is a single negative bin
  // at [1.0, 1.05) (dℓ = 0.05), so the integral ratio over ℓ ≤ 2 is that bin's centre, 1.025, up
  // to the noise of cross-pair products (checked against the reported error).
  test::TempDir dir;
  const auto run = dir.file("run.h5");
  {
    formats::RunDescription d;
    const double L = 40;
    d.Lx = L;
    d.Ly = L;
    const int pairs = 60;
    for (int i = 0; i < 2 * pairs; ++i) {
      d.diameter.push_back(1.02);
      d.mass.push_back(1.0);
    }
    d.parameters["grain_count"] = std::int64_t{2 * pairs};
    d.parameters["time_step"] = 1e-3;
    d.parameters["restitution_normal"] = 0.5;
    d.parameters["friction"] = 0.0;
    d.parameters["shear_rate"] = 1.0;
    formats::WriterOptions wo;
    formats::TrajectoryWriter w(run, d, wo);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int t = 0; t < 30; ++t) {
      formats::FrameData f;
      f.step = t;
      f.time = 1e-3 * t;
      f.offset = 0.0;
      const formats::LeesEdwardsBox box{L, L, 0.0};
      for (int p = 0; p < pairs; ++p) {
        const double cx = L * u(rng), cy = L * u(rng), a = 2 * pi * (u(rng) + 0.5), fn = 1 + u(rng);
        double xi = cx - 0.51 * std::cos(a), yi = cy - 0.51 * std::sin(a);
        double xj = cx + 0.51 * std::cos(a), yj = cy + 0.51 * std::sin(a);
        box.wrap(xi, yi);
        box.wrap(xj, yj);
        f.position.insert(f.position.end(), {xi, yi, xj, yj});
        f.velocity.insert(f.velocity.end(), {0, 0, 0, 0});
        f.force.insert(f.force.end(), {-fn * std::cos(a), -fn * std::sin(a), fn * std::cos(a), fn * std::sin(a)});
        f.pair.insert(f.pair.end(), {2 * p, 2 * p + 1});
        f.normal.insert(f.normal.end(), {std::cos(a), std::sin(a)});
        f.force_normal.push_back(fn);
        f.velocity_normal_pre.push_back(-1.0);
        f.velocity_tangential_pre.push_back(0.0);
      }
      w.append(f);
    }
    w.close();
  }
  const auto out = dir.file("out.h5");
  const auto j = run_json(" xi " + run + " --estimators ratio --lmax 2 --bootstrap 100 --json -o " + out +
                          " --corr-args \"--method direct --dl 0.05\"");
  const auto* e = row(j, "integral_ratio");
  REQUIRE(e != nullptr);
  REQUIRE((*e)["applicable"] == true);
  CHECK(std::abs((*e)["xi"].get<double>() - 1.025) < 5 * (*e)["standard_error"].get<double>() + 1e-6);
  formats::ResultsReader rr(out);
  CHECK(formats::read_corr(rr).dl == 0.05);
  CHECK(formats::read_xi(rr).find("integral_ratio") != nullptr);
}

TEST_CASE("xi and aniso on bad input: exit 2, one line, no output", "[cli][xi][aniso]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5"), out = dir.file("out.h5");
  write_corr(res, 1.0, 0.0, 0.0, 0.005, 6);
  auto one_line = [](const std::string& s) {
    return !s.empty() && s.find('\n') == s.size() - 1 && s.rfind("grancorr-analyze: ", 0) == 0;
  };
  for (const std::string& args :
       {std::string(" xi ") + dir.file("missing.h5") + " -o " + out,
        " xi " + res + " --estimators ratio,bogus -o " + out, " xi " + res + " --xi-el -1 -o " + out,
        " xi " + res + " --xi-el " + dir.file("nope.h5") + " -o " + out,
        " xi " + res + " --lmax-rule sometimes -o " + out, " aniso " + res + " --estimator oz -o " + out,
        " aniso " + dir.file("missing.h5") + " -o " + out}) {
    const auto r = test::run_command(exe + args);
    INFO(args << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(one_line(r.output));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  // A results file without /corr.
  const auto empty = dir.file("empty.h5");
  {
    formats::Provenance p;
    p.analysis = "other";
    formats::ResultsWriter w(empty, formats::ResultsWriter::Mode::create);
    w.begin_group("other", p);
    w.commit();
  }
  const auto r = test::run_command(exe + " xi " + empty + " -o " + out);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no correlation results") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}
