// Block errors of streamed frames: blocking keeps totals, τ_int of an AR(1) series, the block
// length rule, jackknife = standard error.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "grancorr/support/block_statistics.hpp"

using namespace grancorr::support;

namespace {
std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double v = g(rng) / std::sqrt(1 - rho * rho);
  for (auto& e : x) {
    v = rho * v + g(rng);
    e = v;
  }
  return x;
}
}  // namespace

TEST_CASE("BlockSeries keeps the totals through coarsening and merging", "[support][blocks]") {
  BlockSeries a(2, 8), b(2, 8), all(2, 8);
  for (int t = 0; t < 37; ++t) {
    const double v[2] = {static_cast<double>(t), 1.0};
    (t < 20 ? a : b).add(v);
    all.add(v);
  }
  a.merge(b);
  for (auto* s : {&a, &all}) {
    REQUIRE(s->blocks() <= 8);
    CHECK(s->frames() == 37.0);
    double sum = 0.0, ones = 0.0;
    for (std::size_t k = 0; k < s->blocks(); ++k) {
      sum += s->block_sum(k)[0];
      ones += s->block_sum(k)[1];
      CHECK(s->block_sum(k)[1] == s->block_frames(k));  // each block knows its frame count
    }
    CHECK(sum == 666.0);
    CHECK(ones == 37.0);
  }
  // Blocks are consecutive in time: the first block holds the smallest values.
  CHECK(all.block_sum(0)[0] < all.block_sum(1)[0]);
}

TEST_CASE("integrated autocorrelation time of AR(1) series", "[support][blocks]") {
  // τ_int = (1 + ρ)/(2(1 − ρ)): 0.5 (ρ = 0), 4.5 (ρ = 0.8). With 2·10⁵ samples and window 5τ the
  // statistical error is ~ τ·sqrt(2(2W+1)/n) ≈ 3 %, the window bias ~ e^{−W/τ_exp} < 1 %: 10 %.
  CHECK(integrated_autocorrelation_time(ar1(200000, 0.0, 1)) == Approx(0.5).margin(0.05));
  CHECK(integrated_autocorrelation_time(ar1(200000, 0.8, 2)) == Approx(4.5).epsilon(0.1));
  const std::vector<double> constant(100, 3.0);
  CHECK(integrated_autocorrelation_time(constant) == 0.5);
}

TEST_CASE("the block length: at least 2 tau_int, whole frames, at least one", "[support][blocks]") {
  CHECK(min_block_length(0.5) == 1.0);  // uncorrelated: single frames
  CHECK(min_block_length(0.2) == 1.0);  // never below one frame
  CHECK(min_block_length(1.5) == 3.0);
  CHECK(min_block_length(4.51) == 10.0);  // rounded up: a block of 9 would be shorter than 2 tau
  // From an AR(1) series (tau = 4.5): blocks of ~9-10 frames.
  const double tau = integrated_autocorrelation_time(ar1(200000, 0.8, 2));
  CHECK(min_block_length(tau) == std::max(1.0, std::ceil(2.0 * tau)));
  CHECK(min_block_length(tau) >= 8.0);
  CHECK(min_block_length(tau) <= 11.0);
}

TEST_CASE("jackknife of a mean over equal groups equals the block standard error", "[support][blocks]") {
  BlockSeries s(1, 64);
  const auto x = ar1(6400, 0.5, 3);
  for (double v : x) s.add(std::span<const double>(&v, 1));
  // 6400 frames in ≤ 64 blocks: blocks of 128 frames (50 of them); groups of ≥ 100 frames = blocks.
  const auto groups = group_blocks(s, 100.0);
  REQUIRE(groups.size() == 50);
  std::vector<double> m;
  for (std::size_t g = 0; g < groups.size(); ++g) m.push_back(groups.sums[g][0] / groups.frames[g]);
  const double G = static_cast<double>(m.size());
  const double mean = std::accumulate(m.begin(), m.end(), 0.0) / G;
  double var = 0.0;
  for (double v : m) var += (v - mean) * (v - mean);
  const double se = std::sqrt(var / (G - 1.0) / G);
  // The mean as a ratio with the frame count carried in the totals, as the accumulator does.
  BlockSeries s2(2, 64);
  for (double v : x) {
    const double row[2] = {v, 1.0};
    s2.add(row);
  }
  const auto g2 = group_blocks(s2, 100.0);
  const auto j2 =
      jackknife(g2, [](std::span<const double> T, std::vector<double>& out) { out.assign(1, T[0] / T[1]); });
  CHECK(j2.value[0] == Approx(mean).epsilon(1e-12));
  CHECK(j2.error[0] == Approx(se).epsilon(1e-9));
  // The true standard error of the mean of AR(1), ρ = 0.5: sqrt(2τ_int σ²/n), σ² = 1/(1−ρ²),
  // τ_int = 1.5 → 0.0144. The block estimate from 50 blocks has ~10 % relative scatter: 30 %.
  CHECK(j2.error[0] == Approx(std::sqrt(3.0 / 0.75 / 6400.0)).epsilon(0.3));
  // One group: no error.
  const auto g1 = group_blocks(s2, 1e9);
  CHECK(g1.size() == 1);
  CHECK(std::isnan(
      jackknife(g1, [](std::span<const double> T, std::vector<double>& out) { out.assign(1, T[0]); }).error[0]));
}
