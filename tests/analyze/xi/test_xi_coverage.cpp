// Noise of known size: every estimator recovers ξ without significant bias, its spread scales
// with the noise, and its block-bootstrap standard error covers the truth at the 1σ rate.
//
// Each scenario draws R = 200 independent synthetic data sets (K = 16 blocks, Gaussian noise of
// known standard deviation per bin of the mean), runs the estimator with a 200-replicate block
// bootstrap, and checks:
//  - coverage: #{|ξ̂ − ξ| ≤ SE} within the binomial band 200·0.683 ± 3·sqrt(200·0.683·0.317),
//    i.e. [117, 156] (a calibrated SE fails this 0.3 % of the time; an SE off by a factor 1.5
//    gives 52 % or 86 % and fails);
//  - bias: |mean ξ̂ − ξ| ≤ 3·sd/sqrt(R) + the estimator's deterministic bias (stated per case);
//  - the mean reported SE agrees with the actual spread sd of ξ̂ within 25 % (sd from 200 draws
//    scatters by 5 %, the bootstrap SEs add a little).
// The seeds are fixed, so the test is reproducible; the bands are what make it able to fail.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>

#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "analyze/xi/test_xi_synthetic.hpp"

using namespace grancorr::analyze;
using xi_test::make_curve;
using xi_test::Spec;

namespace {

struct Tally {
  int applicable = 0;
  int covered = 0;
  double mean = 0, sd = 0, mean_se = 0;
};

Tally run(Estimator e, Spec spec, const std::function<double(double)>& truth_curve, double truth, XiOptions o,
          int R = 200, std::size_t B = 200) {
  Tally t;
  std::vector<double> v;
  double se_sum = 0;
  o.bootstrap = true;
  o.bootstrap_options.replicates = B;
  for (int i = 0; i < R; ++i) {
    spec.seed = 1000 + static_cast<std::uint64_t>(i);
    o.bootstrap_options.seed = 50000 + static_cast<std::uint64_t>(i);
    const Curve c = make_curve(spec, truth_curve);
    XiEstimate r = estimate_xi(e, c, o);
    if (!r.applicable() || !std::isfinite(r.standard_error)) continue;
    ++t.applicable;
    v.push_back(*r.value);
    se_sum += r.standard_error;
    if (std::abs(*r.value - truth) <= r.standard_error) ++t.covered;
  }
  for (double x : v) t.mean += x / static_cast<double>(v.size());
  for (double x : v) t.sd += (x - t.mean) * (x - t.mean) / static_cast<double>(v.size() - 1);
  t.sd = std::sqrt(t.sd);
  t.mean_se = se_sum / static_cast<double>(v.size());
  return t;
}

void check(const Tally& t, double truth, double allowed_bias, int R = 200) {
  INFO("applicable " << t.applicable << "  covered " << t.covered << "  mean " << t.mean << "  sd " << t.sd
                     << "  mean SE " << t.mean_se);
  CHECK(t.applicable == R);
  CHECK(t.covered >= 117);
  CHECK(t.covered <= 156);
  CHECK(std::abs(t.mean - truth) <= 3 * t.sd / std::sqrt(static_cast<double>(R)) + allowed_bias);
  CHECK(t.mean_se / t.sd > 0.8);
  CHECK(t.mean_se / t.sd < 1.25);
}

}  // namespace

TEST_CASE("coverage: pure exponential with noise", "[xi][coverage]") {
  Spec s;
  s.noise = 0.01;  // of C(0) = 1; 240 bins of 0.05 up to 12ξ
  const auto C = xi_test::exponential(1.0);
  XiOptions o;
  SECTION("integral ratio") {
    // Deterministic bias: midpoint rule +2·10⁻⁴, truncation −7·10⁻⁵.
    check(run(Estimator::integral_ratio, s, C, 1.0, o), 1.0, 3e-4);
  }
  SECTION("second moment") { check(run(Estimator::second_moment, s, C, 1.0, o), 1.0, 1e-3); }
  SECTION("envelope") {
    // Decay mode: bins from the peak to the first below 3 se (ℓ ≲ 3.5). Selection at the noise
    // floor favours upward fluctuations of the last points; they carry weight (C/se)² ≈ 10 against
    // 10⁴ at the peak, and the test shows their bias stays within the statistical band.
    check(run(Estimator::envelope, s, C, 1.0, o), 1.0, 0.0);
  }
}

TEST_CASE("coverage: damped oscillation with noise", "[xi][coverage]") {
  Spec s;
  s.noise = 0.01;
  const auto C = xi_test::damped(1.5, 2.0, 0.3);
  XiOptions o;
  SECTION("damped oscillation fit") {
    // 100 bootstrap replicates (SE to ≈ 7 %) to keep 20 000 nonlinear fits within a few seconds.
    check(run(Estimator::damped_oscillation, s, C, 1.5, o, 200, 100), 1.5, 0.0);
  }
  SECTION("envelope through the extrema") {
    // Allowed bias 1 %: the extrema near the floor are selected for being above it (see above),
    // and each is refined by a 5-bin parabola whose vertex is biased by O(se²/curvature).
    check(run(Estimator::envelope, s, C, 1.5, o), 1.5, 0.015);
  }
}

TEST_CASE("coverage: Ornstein-Zernike S(k) with noise", "[xi][coverage]") {
  Spec s;
  s.dx = 2 * std::numbers::pi / 50;
  s.x_first = 0.5 * s.dx;
  s.x_max = s.x_first + 40 * s.dx;
  s.noise = 0.05;  // S runs from 6 at k → 0 to ≈ 1.1 at k = 5
  XiOptions o;
  check(run(Estimator::ornstein_zernike, s, xi_test::lorentzian(2.0, 5.0, 1.0), 2.0, o), 2.0, 0.0);
  // With block samples of S (what corr's fft and hybrid paths store as /corr/blocks/S) the SE is
  // the block bootstrap over those blocks, not the parametric fallback.
  s.seed = 7;
  o.bootstrap = true;
  const auto r = estimate_xi(Estimator::ornstein_zernike, make_curve(s, xi_test::lorentzian(2.0, 5.0, 1.0)), o);
  INFO(r.error_method);
  CHECK(r.error_method.rfind("block bootstrap", 0) == 0);
}

TEST_CASE("the spread of ξ scales with the noise, and correlated noise is covered too", "[xi][coverage]") {
  const auto C = xi_test::exponential(1.0);
  XiOptions o;
  Spec lo, hi;
  lo.noise = 0.005;
  hi.noise = 0.02;
  const Tally a = run(Estimator::integral_ratio, lo, C, 1.0, o, 100);
  const Tally b = run(Estimator::integral_ratio, hi, C, 1.0, o, 100);
  // The integral ratio is linear in the noise to first order: sd ∝ noise, ratio 4. From 100
  // draws each sd scatters by 7 %, the ratio by 10 %: [3.2, 5] is a ±2.5σ band.
  INFO("sd at 0.005: " << a.sd << ", at 0.02: " << b.sd);
  CHECK(b.sd / a.sd > 3.2);
  CHECK(b.sd / a.sd < 5.0);
  // Noise correlated between bins (AR(1), length 0.5): the pair-sum C(ℓ) of real data has this
  // kind. The block bootstrap resamples whole curves, so its SE stays calibrated.
  Spec corr;
  corr.noise = 0.005;
  corr.smooth = 0.5;
  check(run(Estimator::integral_ratio, corr, C, 1.0, o), 1.0, 3e-4);
}
