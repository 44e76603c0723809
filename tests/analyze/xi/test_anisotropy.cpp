// Anisotropy ξ(θ) (Eq. 5 of the seed paper) on synthetic C(ℓ,θ) with known a0, θ0.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "grancorr/analyze/xi/anisotropy.hpp"
#include "analyze/xi/test_xi_synthetic.hpp"

using namespace grancorr::analyze;
using xi_test::make_curve;
using xi_test::Spec;

namespace {
constexpr double pi = std::numbers::pi;

// C(ℓ,θ_j) = e^(−ℓ/ξ(θ_j)), ξ(θ) = ξ̄ (1 − a0 sin 2(θ − θ0) + h4 cos 4θ), nθ equal bins on [0, π).
AngularCorrelation make(int nt, double a0, double theta0, double h4, double noise, std::uint64_t seed) {
  AngularCorrelation ac;
  for (int j = 0; j < nt; ++j) {
    const double th = pi * (j + 0.5) / nt;
    const double xi = 1.0 * (1 - a0 * std::sin(2 * (th - theta0)) + h4 * std::cos(4 * th));
    Spec s;
    s.x_max = 15;
    s.noise = noise;
    s.seed = seed * 100 + static_cast<std::uint64_t>(j);
    ac.theta.push_back(th);
    ac.curves.push_back(make_curve(s, xi_test::exponential(xi)));
  }
  return ac;
}
}  // namespace

TEST_CASE("wrap and the Eq. 5 fit on exact ratios", "[aniso]") {
  CHECK(wrap_half_pi(0.1) == Approx(0.1));
  CHECK(wrap_half_pi(pi + 0.1) == Approx(0.1));
  CHECK(wrap_half_pi(-pi / 2) == Approx(pi / 2));
  CHECK(wrap_half_pi(3 * pi / 4) == Approx(-pi / 4));
  std::vector<double> th, y;
  for (int j = 0; j < 12; ++j) {
    th.push_back(pi * (j + 0.5) / 12);
    y.push_back(1 - 0.3 * std::sin(2 * (th.back() + 0.4)));
  }
  Eq5Fit f = fit_eq5(th, y, {});
  REQUIRE(f.ok);
  CHECK(f.a0 == Approx(0.3).epsilon(1e-12));
  CHECK(f.theta0 == Approx(-0.4).epsilon(1e-12));
  CHECK(f.chi2 < 1e-20);
}

TEST_CASE("noise-free anisotropic C(ℓ,θ): a0, θ0 and the axis of maximum", "[aniso]") {
  // Per-bin integral ratios carry the midpoint bias (Δ/ξ)²/12 ≤ 3·10⁻⁴ and a truncation at 15ℓ
  // below 10⁻⁴: a0 to 2·10⁻³ and θ0 to 5·10⁻³ rad are ample and still far below the effects tested.
  SECTION("the paper's values a0 = 0.21, θ0 = 0.013") {
    AnisotropyResult r = anisotropy(make(16, 0.21, 0.013, 0.0, 0.0, 1), AnisotropyOptions{});
    REQUIRE(r.applicable());
    CHECK(r.a0 == Approx(0.21).margin(2e-3));
    CHECK(r.theta0 == Approx(0.013).margin(5e-3));
    CHECK(r.theta_max == Approx(0.013 + 3 * pi / 4).margin(5e-3));
    CHECK(r.compression_offset == Approx(0.013).margin(5e-3));
    CHECK(r.mean_xi == Approx(1.0).margin(2e-3));
    // The bin of largest ξ is the one containing 3π/4.
    CHECK(std::abs(r.theta_max_bin - 3 * pi / 4) < pi / 16);
    REQUIRE(r.harmonics.size() == 3);
    CHECK(r.harmonics[0].amplitude == Approx(0.21).margin(2e-3));
    CHECK(r.harmonics[1].amplitude < 2e-3);
    CHECK(r.harmonics[2].amplitude < 2e-3);
    for (std::size_t j = 0; j < r.theta.size(); ++j)
      CHECK(r.ratio[j] == Approx(1 - 0.21 * std::sin(2 * (r.theta[j] - 0.013))).margin(2e-3));
  }
  SECTION("another axis, a0 = 0.35, θ0 = −0.6") {
    AnisotropyResult r = anisotropy(make(12, 0.35, -0.6, 0.0, 0.0, 2), AnisotropyOptions{});
    REQUIRE(r.applicable());
    CHECK(r.a0 == Approx(0.35).margin(3e-3));
    CHECK(r.theta0 == Approx(-0.6).margin(5e-3));
    CHECK(r.theta_max == Approx(-0.6 + 3 * pi / 4).margin(5e-3));
  }
}

TEST_CASE("noisy C(ℓ,θ): a0 and θ0 within their errors at the 1σ rate", "[aniso][coverage]") {
  // 100 data sets, 16 angular bins of 16 blocks each, noise 0.01 per ℓ bin (ξ(θ) to ≈ 5 %). Joint
  // block bootstrap of 200 replicates. The 1σ interval must cover the truth in
  // 100·0.683 ± 3·sqrt(100·0.683·0.317) → [54, 82] data sets.
  int cov_a0 = 0, cov_t0 = 0;
  double mean_a0 = 0;
  AnisotropyOptions o;
  o.xi.bootstrap_options.replicates = 200;
  for (int i = 0; i < 100; ++i) {
    o.xi.bootstrap_options.seed = 777 + static_cast<std::uint64_t>(i);
    AnisotropyResult r = anisotropy(make(16, 0.21, 0.3, 0.0, 0.01, 300 + static_cast<std::uint64_t>(i)), o);
    REQUIRE(r.applicable());
    mean_a0 += r.a0 / 100;
    if (std::abs(r.a0 - 0.21) <= r.a0_se) ++cov_a0;
    if (std::abs(wrap_half_pi(r.theta0 - 0.3)) <= r.theta0_se) ++cov_t0;
  }
  INFO("a0 covered " << cov_a0 << ", θ0 covered " << cov_t0 << ", mean a0 " << mean_a0);
  CHECK(cov_a0 >= 54);
  CHECK(cov_a0 <= 82);
  CHECK(cov_t0 >= 54);
  CHECK(cov_t0 <= 82);
  CHECK(mean_a0 == Approx(0.21).margin(0.01));
}

TEST_CASE("a cos 4θ term shows as a significant second harmonic", "[aniso]") {
  AnisotropyOptions o;
  o.xi.bootstrap_options.replicates = 300;
  AnisotropyResult with = anisotropy(make(16, 0.21, 0.0, 0.08, 0.004, 41), o);
  REQUIRE(with.applicable());
  REQUIRE(with.harmonics.size() == 3);
  CHECK(with.harmonics[1].amplitude == Approx(0.08).margin(0.015));
  CHECK(with.harmonics[1].significance() > 5);
  CHECK(with.p_value < 1e-3);  // two Fourier terms do not suffice
  AnisotropyResult without = anisotropy(make(16, 0.21, 0.0, 0.0, 0.004, 41), o);
  REQUIRE(without.applicable());
  CHECK(without.harmonics[1].significance() < 3.5);
  CHECK(without.p_value > 1e-3);
}

TEST_CASE("anisotropy declines when ξ(θ) does not apply in a bin, and rejects bad input", "[aniso][na]") {
  AngularCorrelation ac = make(8, 0.2, 0.0, 0.0, 0.0, 3);
  for (auto& v : ac.curves[5].y) v = 0.0;
  ac.curves[5].se.assign(ac.curves[5].y.size(), 0.01);
  AnisotropyResult r = anisotropy(ac, AnisotropyOptions{});
  CHECK_FALSE(r.applicable());
  CHECK_THAT(r.not_applicable, Catch::Contains("bin θ = "));
  ac.theta[0] = 4.0;
  CHECK_THROWS_WITH(anisotropy(ac, AnisotropyOptions{}), Catch::Contains("outside [0, π)"));
  ac.theta.pop_back();
  CHECK_THROWS_WITH(anisotropy(ac, AnisotropyOptions{}), Catch::Contains("7 angles but 8 curves"));
}
