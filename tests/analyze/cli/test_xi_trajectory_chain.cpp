// The whole chain through files and the command line: a synthetic particle force field with a known
// correlation, written as a trajectory through formats/, then `grancorr-analyze corr` and
// `grancorr-analyze xi` recover its ξ (the library-level version is test_xi_chain.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr;

TEST_CASE("chain through files: smoothed force field trajectory -> corr -> xi recovers xi", "[cli][xi][chain]") {
  // Forces F_i = Σ_k K(r_ik) w_k, K(r) = e^(−r²/2a²), grains Poisson with density ρ: C(ℓ) is the
  // sum of two Gaussians of widths a and √2a with weights 2 and ρπa² (derivation in
  // test_xi_chain.cpp), so Eq. 3 gives ξ = Σ w s² / Σ w s √(π/2). Every grain is in a contact (pairs
  // 2k, 2k+1), so all take part. Cut-offs and the midpoint rule bias ξ by < 0.5 %: allowed as 0.01
  // on top of 4 bootstrap standard errors.
  const std::size_t n = 2000;
  const double L = 40.0, a = 1.2;
  const double rho = static_cast<double>(n - 2) / (L * L);
  const double w1 = 2.0, s1 = a, w2 = rho * std::numbers::pi * a * a, s2 = std::sqrt(2.0) * a;
  const double xi_true = (w1 * s1 * s1 + w2 * s2 * s2) / ((w1 * s1 + w2 * s2) * std::sqrt(std::numbers::pi / 2));

  test::TempDir dir;
  const auto run = dir.file("field.h5");
  {
    formats::RunDescription desc;
    desc.Lx = desc.Ly = L;
    desc.diameter.assign(n, 1.0);
    desc.mass.assign(n, 1.0);
    desc.parameters["shear_rate"] = 1.0;
    formats::WriterOptions opt;
    opt.elements = formats::parse_elements("force,contacts");
    formats::TrajectoryWriter w(run, desc, opt);
    for (int t = 0; t < 100; ++t) {
      const auto f =
          grancorr::test::smooth_field_frame(n, L, std::fmod(0.13 * L * t, L), a, 500 + static_cast<std::uint64_t>(t));
      formats::FrameData fr;
      fr.step = t;
      fr.time = 0.01 * t;
      fr.offset = f.box.offset;
      for (std::size_t i = 0; i < n; ++i) {
        fr.position.insert(fr.position.end(), {f.x[i], f.y[i]});
        fr.force.insert(fr.force.end(), {f.fx[i], f.fy[i]});
      }
      for (std::size_t i = 0; i + 1 < n; i += 2) {
        fr.pair.insert(fr.pair.end(), {static_cast<std::int32_t>(i), static_cast<std::int32_t>(i + 1)});
        fr.normal.insert(fr.normal.end(), {1.0, 0.0});
        fr.force_normal.push_back(1.0);
      }
      w.append(fr);
    }
  }
  const std::string exe = GRANCORR_ANALYZE_EXE;
  const auto res = dir.file("res.h5");
  auto r = test::run_command(exe + " corr " + run + " --method direct --lmax 10 --dl 0.05 --ntheta 1 -o " + res);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  r = test::run_command(exe + " xi " + res + " --estimators ratio --bootstrap 300 --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  const nlohmann::json* e = nullptr;
  for (const auto& row : j["estimators"])
    if (row["estimator"] == "integral_ratio") e = &row;
  REQUIRE(e != nullptr);
  REQUIRE((*e)["applicable"] == true);
  const double xi = (*e)["xi"].get<double>(), se = (*e)["standard_error"].get<double>();
  INFO("xi " << xi << " ± " << se << ", truth " << xi_true);
  CHECK(se < 0.05 * xi_true);  // the check below must have teeth
  CHECK(std::abs(xi - xi_true) < 4 * se + 0.01);
  CHECK(formats::ResultsReader(res).exists("/xi/integral_ratio"));
}
