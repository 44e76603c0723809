// Tests of the reflected kernel density estimate and its maximum (analyze/kde.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "grancorr/analyze/stats/kde.hpp"

using namespace grancorr::analyze;

namespace {
std::vector<double> gamma_sample(double shape, std::size_t n, std::uint64_t seed) {
  // Scale 1/shape: mean 1, so the values are already f = F/<F>; mode (shape − 1)/shape.
  std::mt19937_64 rng(seed);
  std::gamma_distribution<double> g(shape, 1.0 / shape);
  std::vector<double> v(n);
  for (auto& x : v) x = g(rng);
  return v;
}
double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
}  // namespace

TEST_CASE("Silverman's rule matches a hand computation", "[kde]") {
  const std::vector<double> v{0.0, 1.0, 2.0, 3.0, 4.0};  // s = sqrt(2.5), IQR = 2 (GSL quantiles: 1, 3)
  const double expect = 0.9 * std::min(std::sqrt(2.5), 2.0 / 1.349) * std::pow(5.0, -0.2);
  CHECK(silverman_bandwidth(v) == Approx(expect).epsilon(1e-12));
  CHECK_THROWS_AS(silverman_bandwidth({1.0}), std::invalid_argument);
  CHECK_THROWS_AS(silverman_bandwidth({2.0, 2.0, 2.0}), std::invalid_argument);
}

TEST_CASE("reflected KDE integrates to one and matches its exact expectation for an exponential", "[kde]") {
  // For Exp(1) data the reflected Gaussian KDE has the closed-form expectation
  //   E f̂(x) = e^{h²/2} [e^{−x} Φ(x/h − h) + e^{x} Φ(−x/h − h)].
  // Its standard deviation is at most sqrt(2 f(x) R(K) / (n h)) with R(K) = 1/(2√π) (the factor 2
  // covers the reflected image near 0); we allow 5 of them plus the binning error (δ = h/20:
  // relative O(δ²/h²) = 0.25 %).
  const std::size_t n = 200000;
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> ex(1.0);
  std::vector<double> v(n);
  for (auto& x : v) x = ex(rng);
  const double h = 0.08;
  const ReflectedKde kde(v, h, h / 20.0);
  for (double x : {0.0, 0.02, 0.1, 0.3, 0.7, 1.5, 3.0}) {
    const double expect =
        std::exp(0.5 * h * h) * (std::exp(-x) * normal_cdf(x / h - h) + std::exp(x) * normal_cdf(-x / h - h));
    const double sd = std::sqrt(2.0 * std::exp(-x) / (2.0 * std::sqrt(M_PI)) / (static_cast<double>(n) * h));
    INFO("x = " << x);
    CHECK(std::abs(kde(x) - expect) <= 5.0 * sd + 0.0025 * expect);
  }
  // ∫_0^∞ f̂ = 1 exactly for the reflected estimator; trapezoid on the grid (which ends at the
  // largest value; the kernel mass beyond it is < 1e-4 for this n).
  const auto grid = kde.on_grid();
  double integral = 0.0;
  for (std::size_t j = 1; j < grid.size(); ++j) integral += 0.5 * (grid[j] + grid[j - 1]) * kde.grid_step();
  CHECK(integral == Approx(1.0).margin(2e-4));
  // Grid and continuous evaluation agree (same binned data).
  CHECK(grid[37] == Approx(kde(37 * kde.grid_step())).epsilon(1e-9));
}

TEST_CASE("f_max of a gamma density with a positive mode is recovered, tolerance shrinking with n", "[kde][fmax]") {
  // Gamma(k = 2), mean 1: mode 0.5. With Silverman's h ≈ 0.58 n^{-1/5}, the asymptotic standard
  // deviation of the KDE mode is sqrt(f(m) R(K') / (n h³)) / |f''(m)| ≈ 0.25 n^{-1/5}
  // (f(m) = 2/e, f''(m) = −8/e, R(K') = 1/(4√π)), and its smoothing bias is
  // −(h²/2) f'''(m)/f''(m) = 2h² ≈ 0.67 n^{-2/5}. Tolerance: 4 standard deviations + bias,
  // rounded up: tol(n) = 1.2 n^{-1/5} (0.26 at n = 2e3, 0.10 at 2e5, 0.066 at 2e6).
  for (std::size_t n : {2000u, 20000u, 200000u, 2000000u}) {
    const auto v = gamma_sample(2.0, n, 100 + n);
    KdeOptions o;
    o.bootstrap = n > 200000 ? 40 : 100;
    const auto m = estimate_mode(v, {}, o);
    const double tol = 1.2 * std::pow(static_cast<double>(n), -0.2);
    INFO("n = " << n << " mode = " << m.mode << " h = " << m.bandwidth << " CI [" << m.ci_low << ", " << m.ci_high
                << "]");
    CHECK(std::abs(m.mode - 0.5) <= tol);
    CHECK_FALSE(m.at_zero);
    CHECK(m.p_zero < 0.05);
    CHECK(m.ci_low < m.mode);
    CHECK(m.ci_high > m.mode);
    CHECK(m.density_at_mode > m.density_at_zero);
  }
}

TEST_CASE("f_max near the paper's 0.2 is resolved from 0, tolerance shrinking with n", "[kde][fmax]") {
  // Gamma(k = 1.25), mean 1: mode 0.2, the paper's f_max just below the network transition. The
  // density rises like f^{1/4} from 0, so smoothing pulls the estimated mode right by a fraction
  // of h (≈ 0.6 n^{-1/5}); measured with these seeds: +0.08, +0.03, +0.02, +0.001 for n = 2e3 …
  // 2e6. Tolerance tol(n) = 0.8 n^{-1/5} ≈ 1.3 h (0.17 at 2e3, 0.044 at 2e6), and the verdict
  // must be "peak at f > 0" with the bootstrap agreeing (p_zero < 0.05).
  for (std::size_t n : {2000u, 20000u, 200000u, 2000000u}) {
    const auto v = gamma_sample(1.25, n, 7 + n);
    KdeOptions o;
    o.bootstrap = 40;
    const auto m = estimate_mode(v, {}, o);
    INFO("n = " << n << " mode = " << m.mode << " h = " << m.bandwidth);
    CHECK(std::abs(m.mode - 0.2) <= 0.8 * std::pow(static_cast<double>(n), -0.2));
    CHECK_FALSE(m.at_zero);
    CHECK(m.p_zero < 0.05);
  }
}

TEST_CASE("an exponential density has its maximum reported at f = 0", "[kde][fmax]") {
  // Exp(1): the expected reflected KDE is symmetric-unimodal about 0 (a Laplace density smoothed
  // by a Gaussian), so the estimate must be within one bandwidth of 0; h ∝ n^{-1/5} shrinks.
  for (std::size_t n : {2000u, 20000u, 200000u}) {
    std::mt19937_64 rng(5 + n);
    std::exponential_distribution<double> ex(1.0);
    std::vector<double> v(n);
    for (auto& x : v) x = ex(rng);
    KdeOptions o;
    o.bootstrap = 100;
    const auto m = estimate_mode(v, {}, o);
    INFO("n = " << n << " mode = " << m.mode << " h = " << m.bandwidth);
    CHECK(m.at_zero);
    CHECK(m.mode <= m.bandwidth);
    CHECK(m.bandwidth <= 1.0 * std::pow(static_cast<double>(n), -0.2));
    CHECK(m.p_zero > 0.9);
    // f̂(0) against its exact expectation 2 e^{h²/2} Φ(−h) (≈ 1 − 0.8h), within 4 standard
    // deviations sqrt(4 f(0) R(K) / (n h)) = sqrt(1.128 / (n h)).
    const double h = m.bandwidth;
    const double expect0 = 2.0 * std::exp(0.5 * h * h) * normal_cdf(-h);
    CHECK(std::abs(m.density_at_zero - expect0) <= 4.0 * std::sqrt(1.128 / (static_cast<double>(n) * h)));
  }
}

TEST_CASE("block bootstrap uses the given blocks and rejects bad input", "[kde]") {
  const auto v = gamma_sample(3.0, 30000, 3);
  std::vector<std::size_t> ends;
  for (std::size_t b = 1; b <= 30; ++b) ends.push_back(b * 1000);
  KdeOptions o;
  o.bootstrap = 50;
  const auto m = estimate_mode(v, ends, o);
  CHECK(m.blocks == 30);
  CHECK_FALSE(m.blocks_were_chunks);
  CHECK(m.replicates == 50);
  CHECK(std::abs(m.mode - 2.0 / 3.0) <= 1.2 * std::pow(30000.0, -0.2));
  const auto one = estimate_mode(v, {}, o);
  CHECK(one.blocks_were_chunks);
  CHECK(one.blocks == o.min_blocks);
  CHECK(one.mode == Approx(m.mode).epsilon(1e-12));  // the point estimate does not depend on blocks
  CHECK_THROWS_AS(estimate_mode({1.0, -0.5, 2.0}, {}, o), std::invalid_argument);
  CHECK_THROWS_AS(estimate_mode({}, {}, o), std::invalid_argument);
  CHECK_THROWS_AS(estimate_mode(v, {10, 5, 30000}, o), std::invalid_argument);
}
