// The whole chain, library level: synthetic particle force fields with a known correlation →
// direct C(ℓ) with block errors (correlation library) → ξ estimators with the block
// bootstrap over the stored block means.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr::analyze;

TEST_CASE("chain: Gaussian-smoothed force field -> direct C(l) -> integral ratio and second moment", "[xi][chain]") {
  // Forces F_i = Σ_k K(r_ik) w_k with K(r) = e^(−r²/2a²) (self term included), w_k iid, grains
  // Poisson with density ρ. For two grains at distance ℓ,
  //   ⟨F_i·F_j⟩ ∝ 2 K(ℓ) + ρ ∫ K(r) K(|r − ℓ|) d²r = 2 e^(−ℓ²/2a²) + ρπa² e^(−ℓ²/4a²),
  // a sum of two Gaussians (widths a and √2a); the area-normalised C(ℓ) of Eq. 2 has that shape.
  // With M_m(s) = ∫0^∞ ℓ^m e^(−ℓ²/2s²) dℓ (M0 = s√(π/2), M1 = s², M2 = s³√(π/2)):
  //   ξ_ratio = Σ w M1 / Σ w M0,   ξ_m2 = sqrt(Σ w M2 / (2 Σ w M0)).
  // Approximations: the kernel is cut at 4a (e^(−8)), ℓ_max = 10 cuts e^(−10.4) of the wide part,
  // midpoint rule (Δ/s)²/12 ≈ 10⁻³: all below 0.5 %, allowed as 0.01 on top of 4 bootstrap SE.
  const std::size_t n = 3000;
  const double L = 50.0, a = 1.2;
  const double rho = static_cast<double>(n - 2) / (L * L);
  const double w1 = 2.0, s1 = a, w2 = rho * std::numbers::pi * a * a, s2 = std::sqrt(2.0) * a;
  const double r2 = std::sqrt(std::numbers::pi / 2);
  auto M0 = [&](double s) { return s * r2; };
  auto M1 = [](double s) { return s * s; };
  auto M2 = [&](double s) { return s * s * s * r2; };
  const double xi_ratio = (w1 * M1(s1) + w2 * M1(s2)) / (w1 * M0(s1) + w2 * M0(s2));
  const double xi_m2 = std::sqrt((w1 * M2(s1) + w2 * M2(s2)) / (2 * (w1 * M0(s1) + w2 * M0(s2))));

  const auto binning = CorrelationBinning::make(10.0, 0.05, 1);
  DirectCorrelator dc(binning, 2);
  CorrelationAccumulator acc(binning);
  FrameHistogram h;
  for (int t = 0; t < 64; ++t) {
    const auto f = grancorr::test::smooth_field_frame(n, L, 0.13 * L * t, a, 100 + static_cast<std::uint64_t>(t));
    dc.compute(f, h);
    acc.add(h);
  }
  const CorrelationResult r = acc.finish();
  Curve c;
  for (int il = 0; il < binning.n_l; ++il) c.x.push_back(binning.l_center(il));
  for (int il = 0; il <= binning.n_l; ++il) c.edges.push_back(binning.dl * il);
  c.y = r.C.value;
  c.se = r.C.error;
  const std::size_t nl = c.x.size(), K = r.block_frames.size();
  REQUIRE(r.block_C.size() == K * nl);
  for (std::size_t k = 0; k < K; ++k)
    c.blocks.emplace_back(r.block_C.begin() + k * nl, r.block_C.begin() + (k + 1) * nl);
  c.block_weights = r.block_frames;
  REQUIRE(K >= 4);

  XiOptions o;
  o.bootstrap_options.replicates = 300;
  const XiEstimate ratio = xi_integral_ratio(c, o);
  const XiEstimate m2 = xi_second_moment(c, o);
  INFO("truth: ratio " << xi_ratio << ", m2 " << xi_m2 << "; blocks " << K);
  REQUIRE(ratio.applicable());
  REQUIRE(m2.applicable());
  INFO("ratio " << *ratio.value << " ± " << ratio.standard_error << ", m2 " << *m2.value << " ± " << m2.standard_error);
  CHECK(ratio.error_method.find("block bootstrap") != std::string::npos);
  CHECK(ratio.standard_error < 0.05 * xi_ratio);  // the check below must have teeth
  CHECK(std::abs(*ratio.value - xi_ratio) < 4 * ratio.standard_error + 0.01);
  CHECK(std::abs(*m2.value - xi_m2) < 4 * m2.standard_error + 0.01);
  // A positive, monotone C: the oscillation fit declines.
  CHECK_FALSE(xi_damped_oscillation(c, o).applicable());
}
