// The block bootstrap: its standard error of a mean against the block standard error, the
// parametric fallback, block weights, and shape checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "grancorr/analyze/stats/bootstrap.hpp"

using namespace grancorr::analyze;

namespace {
BlockSamples gaussian_blocks(std::size_t K, std::size_t n, double sigma, std::uint64_t seed) {
  Rng rng(seed);
  BlockSamples b(K, std::vector<double>(n));
  for (auto& row : b)
    for (auto& v : row) v = 3.0 + rng.gaussian(sigma);
  return b;
}
}  // namespace

TEST_CASE("block bootstrap of a mean reproduces the block standard error", "[bootstrap]") {
  // For the mean, the bootstrap variance is (K−1)/K · s²/K; with the sqrt(K/(K−1)) correction the
  // bootstrap SE estimates s/sqrt(K). With B = 4000 replicates the bootstrap SE itself scatters by
  // ≈ 1/sqrt(2B) = 1.1 %: a 5 % tolerance is > 4 of those.
  const std::size_t K = 12;
  const BlockSamples blocks = gaussian_blocks(K, 3, 0.5, 11);
  std::vector<double> mean = resampled_mean(blocks, std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  const std::vector<double> se = block_standard_errors(blocks);
  ResampleInput in{&mean, &se, &blocks};
  BootstrapOptions o;
  o.replicates = 4000;
  BootstrapResult r = bootstrap(
      std::span<const ResampleInput>(&in, 1),
      [](const std::vector<std::vector<double>>& c) {
        return std::optional<std::vector<double>>(std::vector<double>{c[0][0], c[0][2]});
      },
      o);
  REQUIRE(r.method == BootstrapMethod::block);
  CHECK(r.blocks == K);
  CHECK(r.succeeded == 4000);
  CHECK(r.standard_error(0) == Approx(se[0]).epsilon(0.05));
  CHECK(r.standard_error(1) == Approx(se[2]).epsilon(0.05));
  CHECK(r.describe() == "block bootstrap, 12 blocks, 4000 replicates");
}

TEST_CASE("parametric fallback without blocks, none without errors", "[bootstrap]") {
  std::vector<double> mean{1.0, 2.0};
  std::vector<double> se{0.1, 0.2};
  ResampleInput in{&mean, &se, nullptr};
  BootstrapOptions o;
  o.replicates = 4000;
  auto stat = [](const std::vector<std::vector<double>>& c) {
    return std::optional<std::vector<double>>(std::vector<double>{c[0][0] + c[0][1]});
  };
  BootstrapResult r = bootstrap(std::span<const ResampleInput>(&in, 1), stat, o);
  REQUIRE(r.method == BootstrapMethod::parametric);
  CHECK(r.standard_error(0) == Approx(std::hypot(0.1, 0.2)).epsilon(0.05));
  // Too few blocks: parametric too.
  const BlockSamples two = gaussian_blocks(2, 2, 1.0, 3);
  ResampleInput in2{&mean, &se, &two};
  CHECK(bootstrap(std::span<const ResampleInput>(&in2, 1), stat, o).method == BootstrapMethod::parametric);
  // An unknown (NaN) error: no parametric bootstrap rather than one that treats the bin as exact.
  std::vector<double> se_nan{0.1, std::numeric_limits<double>::quiet_NaN()};
  ResampleInput in3{&mean, &se_nan, nullptr};
  CHECK(bootstrap(std::span<const ResampleInput>(&in3, 1), stat, o).method == BootstrapMethod::none);
  ResampleInput none{&mean, nullptr, nullptr};
  BootstrapResult n = bootstrap(std::span<const ResampleInput>(&none, 1), stat, o);
  CHECK(n.method == BootstrapMethod::none);
  CHECK(std::isnan(n.standard_error(0)));
}

TEST_CASE("replicates where the statistic does not apply are counted, not used", "[bootstrap]") {
  const BlockSamples blocks = gaussian_blocks(10, 1, 1.0, 5);
  std::vector<double> mean(1, 3.0);
  ResampleInput in{&mean, nullptr, &blocks};
  BootstrapOptions o;
  o.replicates = 500;
  BootstrapResult r = bootstrap(
      std::span<const ResampleInput>(&in, 1),
      [](const std::vector<std::vector<double>>& c) -> std::optional<std::vector<double>> {
        if (c[0][0] < 3.0) return std::nullopt;
        return std::vector<double>{c[0][0]};
      },
      o);
  CHECK(r.succeeded < r.requested);
  CHECK(r.succeeded > 0);
  CHECK(r.samples[0].size() == r.succeeded);
  CHECK_THAT(r.describe(), Catch::Contains("not applicable"));
}

TEST_CASE("weighted blocks and inconsistent shapes", "[bootstrap]") {
  BlockSamples b{{1.0}, {4.0}};
  std::vector<double> w{3.0, 1.0};
  CHECK(resampled_mean(b, std::vector<std::size_t>{0, 1}, &w)[0] == Approx(1.75));
  CHECK(resampled_mean(b, std::vector<std::size_t>{1, 1})[0] == Approx(4.0));
  std::vector<double> mean{1.0, 2.0};
  BlockSamples bad{{1.0, 2.0}, {1.0}, {1.0, 2.0}, {1.0, 2.0}};
  ResampleInput in{&mean, nullptr, &bad};
  auto stat = [](const std::vector<std::vector<double>>&) {
    return std::optional<std::vector<double>>(std::vector<double>{0.0});
  };
  CHECK_THROWS_WITH(bootstrap(std::span<const ResampleInput>(&in, 1), stat, BootstrapOptions{}),
                    Catch::Contains("block sample has 1 bins"));
}
