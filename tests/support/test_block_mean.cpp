// Block means of a whole series (the simulator's benchmarks): the plain mean, the block error
// against the exact variance of AR(1) means, pooled and scatter errors over independent windows.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "grancorr/support/block_statistics.hpp"

using namespace grancorr::support;

namespace {
// x_t = φ x_{t−1} + ε_t, ε ~ N(0, 1), started from the stationary law N(0, 1/(1 − φ²)).
std::vector<double> ar1(std::mt19937_64& rng, std::size_t n, double phi) {
  std::normal_distribution<double> eps(0.0, 1.0);
  std::vector<double> x(n);
  double v = eps(rng) / std::sqrt(1.0 - phi * phi);
  for (auto& xi : x) {
    xi = v;
    v = phi * v + eps(rng);
  }
  return x;
}

// Exact variance of the mean of n values of the stationary AR(1) series:
// (σ²/n) [1 + 2 Σ_{k=1}^{n−1} (1 − k/n) φ^k], σ² = 1/(1 − φ²).
double ar1_variance_of_mean(std::size_t n, double phi) {
  double s = 1.0, pk = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    pk *= phi;
    s += 2.0 * (1.0 - static_cast<double>(k) / static_cast<double>(n)) * pk;
  }
  return s / (1.0 - phi * phi) / static_cast<double>(n);
}

// Mean over replicas of the estimated variance of the mean.
double mean_estimated_variance(std::size_t replicas, std::size_t n, double phi, std::size_t blocks) {
  std::mt19937_64 rng(12345);
  double sum = 0.0;
  for (std::size_t r = 0; r < replicas; ++r) {
    const auto x = ar1(rng, n, phi);
    const auto m = block_mean(x, blocks);
    sum += m.error * m.error;
  }
  return sum / static_cast<double>(replicas);
}

// Mean over replicas of error² of a pooled estimate: each replica draws `windows` independent
// AR(1) windows of n values, block-averages each into `blocks`, and joins them with `error_of`.
template <class ErrorOf>
double mean_pooled_variance(std::uint64_t seed, int replicas, int windows, std::size_t n, double phi,
                            std::size_t blocks, ErrorOf error_of) {
  std::mt19937_64 rng(seed);
  double sum = 0.0;
  for (int r = 0; r < replicas; ++r) {
    std::vector<MeanWithError> w;
    for (int k = 0; k < windows; ++k) w.push_back(block_mean(ar1(rng, n, phi), blocks));
    const double e = error_of(w);
    sum += e * e;
  }
  return sum / replicas;
}
}  // namespace

TEST_CASE("block_mean: the mean is the plain mean, blocks of unequal length included", "[support][blocks]") {
  std::vector<double> x(1003);
  std::iota(x.begin(), x.end(), 1.0);  // mean (1 + 1003)/2 = 502 exactly
  const auto m = block_mean(x, 20);
  CHECK(m.mean == Approx(502.0).epsilon(1e-15));
  CHECK(m.blocks == 20);
  const std::vector<double> c(100, 3.25);
  const auto mc = block_mean(c, 10);
  CHECK(mc.mean == 3.25);
  CHECK(mc.error == 0.0);
}

TEST_CASE("block_mean: two blocks give the textbook value", "[support][blocks]") {
  // Block means 1 and 3: m = 2, s² = ((1−2)² + (3−2)²)/1 = 2, Var = s²/B = 1.
  const std::vector<double> x{0.0, 2.0, 3.0, 3.0};
  const auto m = block_mean(x, 2);
  CHECK(m.mean == 2.0);
  CHECK(m.error == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("block_mean: i.i.d. values give sigma^2/n on average", "[support][blocks]") {
  // φ = 0: the block estimator is unbiased; the average of 1000 estimates with 19 degrees of
  // freedom each has a relative spread √(2/19)/√1000 = 1.0 %: 4 % is 4 standard deviations.
  const double v = mean_estimated_variance(1000, 1000, 0.0, 20);
  CHECK(v == Approx(1.0 / 1000.0).epsilon(0.04));
}

TEST_CASE("block_mean: an AR(1) series gets the exact variance of its mean", "[support][blocks]") {
  // φ = 0.9: correlation time ~ 10 steps, variance of the mean 19× the naive σ²/n. Blocks of
  // 1000 ≫ 10: the estimator is low by ~1–2 % (adjacent blocks correlate, O(τ/L)); 400 replicas
  // leave a relative spread of √(2/19)/√400 = 1.6 %. Tolerance 8 %: the bias plus ~4 spreads.
  const std::size_t n = 20000;
  const double exact = ar1_variance_of_mean(n, 0.9);
  CHECK(exact / (1.0 / (1.0 - 0.81) / n) == Approx(19.0).epsilon(0.01));  // (1+φ)/(1−φ), the formula itself
  CHECK(mean_estimated_variance(400, n, 0.9, 20) == Approx(exact).epsilon(0.08));
  // Blocks of 2 steps are far shorter than the correlation time: the estimate is then ~(1+φ)/19
  // of the truth. The test above can fail: this shows what too short blocks give.
  CHECK(mean_estimated_variance(50, n, 0.9, n / 2) < 0.3 * exact);
}

TEST_CASE("pooled_mean joins independent estimates with equal weights", "[support][blocks]") {
  const std::vector<MeanWithError> parts{{1.0, 0.3, 20}, {2.0, 0.4, 20}};
  const auto p = pooled_mean(parts);
  CHECK(p.mean == 1.5);
  CHECK(p.error == Approx(0.25).epsilon(1e-15));  // √(0.09 + 0.16)/2
  CHECK(p.blocks == 40);
  // Four i.i.d. windows of 250 pooled: on average σ²/1000, the variance of the mean of all 1000.
  const double v = mean_pooled_variance(7, 1000, 4, 250, 0.0, 10, [](const auto& w) { return pooled_mean(w).error; });
  CHECK(v == Approx(1.0 / 1000.0).epsilon(0.03));
}

TEST_CASE("scatter_error: the error of the pooled mean from the parts' means alone", "[support][blocks]") {
  // Means 1, 2, 3, 6: m̄ = 3, Σ(m − m̄)² = 4 + 1 + 0 + 9 = 14, error √(14/12); the parts' own errors play no part.
  const std::vector<MeanWithError> parts{{1.0, 9.0, 2}, {2.0, 0.0, 2}, {3.0, 0.1, 2}, {6.0, 0.2, 2}};
  CHECK(scatter_error(parts) == Approx(std::sqrt(14.0 / 12.0)).epsilon(1e-15));
  CHECK(std::isnan(scatter_error(std::vector<MeanWithError>{{1.0, 0.1, 2}})));
  // AR(1), φ = 0.9, 8 windows of 4000: on average over replicas the same variance of the pooled
  // mean as the exact one (the scatter estimator is unbiased for independent windows; 300
  // replicas of 7 degrees of freedom: relative spread √(2/7)/√300 = 3.1 %, tolerance 12 %).
  const double v = mean_pooled_variance(99, 300, 8, 4000, 0.9, 4, [](const auto& w) { return scatter_error(w); });
  CHECK(v == Approx(ar1_variance_of_mean(4000, 0.9) / 8.0).epsilon(0.12));
}

TEST_CASE("block_mean and pooled_mean refuse what they cannot estimate", "[support][blocks]") {
  const std::vector<double> x(10, 1.0);
  CHECK_THROWS_AS(block_mean(x, 1), std::invalid_argument);
  CHECK_THROWS_AS(block_mean(x, 11), std::invalid_argument);
  std::vector<double> bad(10, 1.0);
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(block_mean(bad, 2), Catch::Contains("non-finite"));
  CHECK_THROWS_AS(pooled_mean({}), std::invalid_argument);
}
