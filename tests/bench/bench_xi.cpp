// bench_xi: bias and spread of the ξ estimators against noise level and run length, on synthetic
// binned C(ℓ) with known ξ (the validation table of docs/analyses/xi.md).
//
// A run of K frame blocks is modelled by K block samples of C(ℓ), each the truth plus independent
// Gaussian noise of standard deviation s per bin (s: noise of one block's mean; the noise of the
// time average is s/sqrt(K), so K is the run length in blocks). For every (curve, s, K) the program
// draws R data sets, runs every estimator with a B-replicate block bootstrap and prints
//   bias = (mean ξ̂ − ξ)/ξ, spread = sd(ξ̂)/ξ, SE/sd = mean reported error over the actual spread,
//   cover = fraction of data sets with |ξ̂ − ξ| ≤ SE (68 % expected), n/a = data sets where the
//   estimator declined.
// Usage: bench_xi R [B]   (e.g. 100 100; no argument or --help: the usage)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "../analyze/xi/test_xi_synthetic.hpp"
#include "bench_cli.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"

using namespace grancorr::analyze;

int main(int argc, char** argv) {
  CLI::App app{
      "Bias, spread, SE calibration and coverage of the xi estimators on synthetic C(l) with known xi "
      "against noise and run length (docs/measurements/xi-estimators.md)",
      "bench_xi"};
  int R = 100, replicates = 100;
  app.add_option("R", R, "synthetic data sets per row (e.g. 100)")->required()->check(CLI::Range(2, 1000000));
  app.add_option("B", replicates, "bootstrap replicates per estimate")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  if (auto code = grancorr::bench::parse(app, argc, argv, true)) return *code;
  const auto B = static_cast<std::size_t>(replicates);
  std::printf("# bench_xi: command `%s %d %zu`; R = %d data sets per row, B = %zu bootstrap replicates\n", argv[0], R,
              B, R, B);
  std::printf("# bins dl = 0.05 on [0, 12); s = noise per bin of one block mean (C(0) = 1); K = blocks\n\n");
  struct Case {
    const char* name;
    std::function<double(double)> c;
    double xi;
    std::vector<std::pair<Estimator, LmaxRule>> est;
  };
  const std::vector<Case> cases = {
      {"exp(-l/1)",
       xi_test::exponential(1.0),
       1.0,
       {{Estimator::integral_ratio, LmaxRule::all},
        {Estimator::integral_ratio, LmaxRule::noise},
        {Estimator::second_moment, LmaxRule::all},
        {Estimator::envelope, LmaxRule::all}}},
      {"exp(-l/1.5)cos(pi l+0.3)",
       xi_test::damped(1.5, 2.0, 0.3),
       1.5,
       {{Estimator::damped_oscillation, LmaxRule::all}, {Estimator::envelope, LmaxRule::all}}},
  };
  std::printf("| C(l) | estimator | s | K | bias %% | spread %% | SE/sd | cover %% | n/a |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& cs : cases) {
    for (const auto& [e, rule] : cs.est) {
      for (double s : {0.02, 0.05, 0.1}) {
        for (std::size_t K : {10u, 40u, 160u}) {
          std::vector<double> v;
          double se_sum = 0;
          int cover = 0, na = 0;
          for (int i = 0; i < R; ++i) {
            xi_test::Spec sp;
            sp.blocks = K;
            sp.noise = s / std::sqrt(static_cast<double>(K));
            sp.seed = 7000 + static_cast<std::uint64_t>(i);
            const Curve c = xi_test::make_curve(sp, cs.c);
            XiOptions o;
            o.lmax_rule = rule;
            o.bootstrap_options.replicates = B;
            o.bootstrap_options.seed = 90000 + static_cast<std::uint64_t>(i);
            const XiEstimate r = estimate_xi(e, c, o);
            if (!r.applicable() || !std::isfinite(r.standard_error)) {
              ++na;
              continue;
            }
            v.push_back(*r.value);
            se_sum += r.standard_error;
            if (std::abs(*r.value - cs.xi) <= r.standard_error) ++cover;
          }
          double m = 0, sd = 0;
          for (double x : v) m += x / static_cast<double>(v.size());
          for (double x : v) sd += (x - m) * (x - m) / static_cast<double>(v.size() > 1 ? v.size() - 1 : 1);
          sd = std::sqrt(sd);
          const std::string label =
              std::string(estimator_name(e)) + (e == Estimator::integral_ratio
                                                    ? std::string(" (lmax ") + std::string(lmax_rule_name(rule)) + ")"
                                                    : std::string());
          if (v.size() < 2) {
            std::printf("| %s | %s | %.2g | %zu | - | - | - | - | %d |\n", cs.name, label.c_str(), s, K, na);
            continue;
          }
          std::printf("| %s | %s | %.2g | %zu | %+.2f | %.2f | %.2f | %.0f | %d |\n", cs.name, label.c_str(), s, K,
                      100 * (m - cs.xi) / cs.xi, 100 * sd / cs.xi, se_sum / static_cast<double>(v.size()) / sd,
                      100.0 * cover / static_cast<double>(v.size()), na);
          std::fflush(stdout);
        }
      }
    }
  }
  std::printf("\n# %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
