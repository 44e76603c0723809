// Quantities derived across a batch (state_diagram.hpp) on synthetic data with known answers.
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "grancorr/analyze/batch/state_diagram.hpp"

using namespace grancorr::analyze;

namespace {

struct RngDeleter {
  void operator()(gsl_rng* r) const { gsl_rng_free(r); }
};
using Rng = std::unique_ptr<gsl_rng, RngDeleter>;

Rng make_rng(unsigned long seed) {
  Rng r(gsl_rng_alloc(gsl_rng_mt19937));
  gsl_rng_set(r.get(), seed);
  return r;
}

// ξ/ξ_el = 1 + 2 (ν − 0.6): crosses 1.25 at ν = 0.725 exactly.
std::vector<StatePoint> linear_ratio_group(double e, double se) {
  std::vector<StatePoint> g;
  for (double nu : {0.8, 0.5, 0.7, 0.6, 0.75}) {  // unsorted on purpose
    StatePoint p;
    p.e = e;
    p.nu = nu;
    p.xi_ratio = 1 + 2 * (nu - 0.6);
    p.xi_ratio_err = se;
    g.push_back(p);
  }
  return g;
}

}  // namespace

TEST_CASE("nu_bc: the crossing of a linear xi/xi_el(nu) is found exactly, with the propagated error",
          "[batch][state]") {
  const auto g = linear_ratio_group(0.5, 0.01);
  const TransitionEstimate t = transition_crossing(g);
  // Brent on a linear interpolant: exact to the root test's 1e-14 absolute.
  CHECK(t.nu_bc == Approx(0.725).margin(1e-12));
  CHECK(t.points == 5);
  CHECK(t.crossings == 1);
  CHECK(t.e == 0.5);
  // Bracket [0.7, 0.75]: a = 1.2, b = 1.3, c = 1.25: var = 0.05² (0.05² + 0.05²) 0.01² / 0.1⁴.
  const double expect = 0.05 * std::sqrt(0.05 * 0.05 * 1e-4 * 2) / 1e-2;
  CHECK(t.nu_bc_err == Approx(expect).epsilon(1e-12));
}

TEST_CASE("nu_bc error: first-order propagation agrees with Monte Carlo over the ratio errors", "[batch][state]") {
  const double se = 0.004;  // small against b − a = 0.1, so first order holds
  const auto g = linear_ratio_group(0.5, se);
  const TransitionEstimate t = transition_crossing(g);
  auto rng = make_rng(7);
  const int n = 20000;
  double s = 0, s2 = 0;
  int used = 0;
  for (int k = 0; k < n; ++k) {
    auto h = g;
    for (auto& p : h) p.xi_ratio += gsl_ran_gaussian(rng.get(), se);
    const auto r = transition_crossing(h);
    if (!std::isfinite(r.nu_bc) || r.crossings != 1) continue;
    s += r.nu_bc;
    s2 += r.nu_bc * r.nu_bc;
    ++used;
  }
  REQUIRE(used > n * 0.99);
  const double mean = s / used, sd = std::sqrt(s2 / used - mean * mean);
  // The sd of a 20000-sample sd is 0.5 %; the second-order terms of the ratio are ~(se/(b−a))² ≈ 0.2 %.
  CHECK(sd == Approx(t.nu_bc_err).epsilon(0.03));
  CHECK(mean == Approx(0.725).margin(4 * t.nu_bc_err / std::sqrt(used) + 1e-5));
}

TEST_CASE("nu_bc: groups by (e, mu), no crossing gives NaN, the lowest of several crossings is reported",
          "[batch][state]") {
  auto a = linear_ratio_group(0.5, 0.01);
  std::vector<StatePoint> all = a;
  for (double nu : {0.5, 0.6, 0.7}) {  // e = 0.9: stays below 1.25
    StatePoint p;
    p.e = 0.9;
    p.nu = nu;
    p.xi_ratio = 1.0 + 0.1 * nu;
    p.xi_ratio_err = 0.01;
    all.push_back(p);
  }
  const auto groups = group_by_e_mu(all);
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].size() == 5);
  CHECK(std::isnan(transition_crossing(groups[1]).nu_bc));
  CHECK(transition_crossing(groups[1]).e == 0.9);

  // Up through 1.25 between 0.6 and 0.7, down, and up again between 0.8 and 0.9.
  std::vector<StatePoint> wiggle;
  const double nus[] = {0.5, 0.6, 0.7, 0.8, 0.9}, rs[] = {1.0, 1.2, 1.3, 1.2, 1.4};
  for (int k = 0; k < 5; ++k) {
    StatePoint p;
    p.nu = nus[k];
    p.xi_ratio = rs[k];
    p.xi_ratio_err = 0.01;
    wiggle.push_back(p);
  }
  const auto w = transition_crossing(wiggle);
  CHECK(w.crossings == 2);
  CHECK(w.nu_bc == Approx(0.65).margin(1e-12));
  // A point without an error (NaN) is ignored, not used.
  wiggle[2].xi_ratio_err = std::nan("");
  // Without (0.7, 1.3) the first crossing is between (0.8, 1.2) and (0.9, 1.4): 0.8 + 0.1 · 0.05/0.2.
  const auto w2 = transition_crossing(wiggle);
  CHECK(w2.points == 4);
  CHECK(w2.nu_bc == Approx(0.825).margin(1e-12));
}

namespace {

// Two regimes, as in the paper: ξ = ξ_el = 1 below ν_bc (binary collisions, no divergence) and
// ξ = A (ν_c − ν)^(−α) from ν_bc on, at ν = 0.50, 0.52, ..., 0.82; relative errors rel_se (and
// Gaussian noise of that size when `noise` is given). xi_ratio = ξ/ξ_el with the same relative error.
std::vector<StatePoint> two_regime_group(double A, double nu_c, double alpha, double nu_bc, double rel_se,
                                         gsl_rng* noise) {
  std::vector<StatePoint> g;
  for (int k = 0; k <= 16; ++k) {
    StatePoint p;
    p.e = 0.5;
    p.nu = 0.5 + 0.02 * k;
    const double xi = p.nu < nu_bc - 1e-12 ? 1.0 : A * std::pow(nu_c - p.nu, -alpha);
    p.xi_err = rel_se * xi;
    p.xi = xi + (noise ? gsl_ran_gaussian(noise, p.xi_err) : 0.0);
    p.xi_ratio = p.xi;  // ξ_el = 1
    p.xi_ratio_err = p.xi_err;
    g.push_back(p);
  }
  return g;
}

// ξ(ν) with no divergence, every point in the network regime (ξ/ξ_el ≥ 1.25, ξ_el = 1).
template <class F>
std::vector<StatePoint> no_divergence_group(F xi_of_nu, double rel_se, gsl_rng* noise) {
  std::vector<StatePoint> g;
  for (int k = 0; k <= 16; ++k) {
    StatePoint p;
    p.nu = 0.5 + 0.02 * k;
    const double xi = xi_of_nu(p.nu);
    p.xi_err = rel_se * xi;
    p.xi = xi + (noise ? gsl_ran_gaussian(noise, p.xi_err) : 0.0);
    p.xi_ratio = p.xi;
    p.xi_ratio_err = p.xi_err;
    g.push_back(p);
  }
  return g;
}

double linear_xi(double nu) { return 1.3 + 2 * (nu - 0.5); }
double saturating_xi(double nu) { return 3.0 - 1.5 * std::exp(-(nu - 0.5) / 0.08); }

}  // namespace

TEST_CASE("nu_c fit: exact two-regime data give back nu_c, alpha and A from the network points only",
          "[batch][state]") {
  // ν_bc = 0.70: network points ν = 0.70..0.82 (ξ/ξ_el ≥ 1.98), the 10 dilute ones (ξ = ξ_el) left out.
  const auto d = divergence_fit(two_regime_group(0.5, 0.84, 0.7, 0.70, 0.01, nullptr));
  REQUIRE(d.note.empty());
  // Noise-free data: the minimum is at the truth; the 1e-12 driver tolerances leave ~1e-7.
  CHECK(d.nu_c == Approx(0.84).epsilon(1e-6));
  CHECK(d.alpha == Approx(0.7).epsilon(1e-5));
  CHECK(d.amplitude == Approx(0.5).epsilon(1e-5));
  CHECK(d.chi2 < 1e-8);
  CHECK(d.chi2_dof == Approx(d.chi2 / 4));
  CHECK(d.points == 7);
  CHECK(d.nu_c_err > 0);
  CHECK(d.alpha_err > 0);
}

TEST_CASE("nu_c fit: on noisy two-regime data the estimates are unbiased and the errors cover the truth",
          "[batch][state]") {
  auto rng = make_rng(11);
  const int n = 200;
  int in_nu = 0, in_alpha = 0, ok = 0;
  double sum_nu = 0, sum_alpha = 0, sum_chi2_dof = 0;
  for (int k = 0; k < n; ++k) {
    const auto d = divergence_fit(two_regime_group(0.5, 0.84, 0.7, 0.70, 0.02, rng.get()));
    if (!d.note.empty()) continue;
    ++ok;
    in_nu += std::abs(d.nu_c - 0.84) < d.nu_c_err;
    in_alpha += std::abs(d.alpha - 0.7) < d.alpha_err;
    sum_nu += d.nu_c;
    sum_alpha += d.alpha;
    sum_chi2_dof += d.chi2_dof;
  }
  // A divergence this well sampled is (almost) never declined.
  REQUIRE(ok >= n - 2);
  // 1-sigma coverage is 0.683 for a linear model; the binomial sd over 200 fits is 0.033, so
  // ±0.12 (3.6 sd) admits the mild nonlinearity of the model at 2 % errors but not a wrong scale.
  CHECK(static_cast<double>(in_nu) / ok == Approx(0.683).margin(0.12));
  CHECK(static_cast<double>(in_alpha) / ok == Approx(0.683).margin(0.12));
  // Mean over ~200 fits: its sd is σ/√200 ≈ 0.07 σ; 0.003 in ν_c and 0.05 in α are several of those
  // (σ_νc ≈ 0.005, σ_α ≈ 0.1 at 2 %, printed by a failing check) yet well below a pinned fit's bias.
  CHECK(sum_nu / ok == Approx(0.84).margin(0.003));
  CHECK(sum_alpha / ok == Approx(0.7).margin(0.05));
  // Errors taken as given and the model true: ⟨χ²/dof⟩ = 1 (sd of the mean ≈ √(2/4)/√200 = 0.05).
  CHECK(sum_chi2_dof / ok == Approx(1.0).margin(0.2));
}

TEST_CASE("nu_c fit: data without a divergence are declined with a note, not pinned at max nu", "[batch][state]") {
  for (auto xi_of_nu : {&linear_xi, &saturating_xi}) {
    const auto exact = divergence_fit(no_divergence_group(xi_of_nu, 0.02, nullptr));
    CHECK(std::isnan(exact.nu_c));
    CHECK(std::isnan(exact.alpha));
    CHECK_FALSE(exact.note.empty());
    auto rng = make_rng(5);
    int declined = 0;
    const int n = 100;
    for (int k = 0; k < n; ++k) {
      const auto d = divergence_fit(no_divergence_group(xi_of_nu, 0.02, rng.get()));
      if (std::isnan(d.nu_c) && !d.note.empty()) ++declined;
    }
    CHECK(declined >= 95);
  }
}

TEST_CASE("nu_c fit: a divergence far beyond the data does not constrain nu_c and is declined", "[batch][state]") {
  // ξ = 0.5 (0.84 − ν)^(−0.7) sampled at ν = 0.50..0.62 only, 5 % errors: ξ grows by 1.3x over the
  // range, a gentle curvature that a ν_c anywhere from just above 0.62 to far away fits as well.
  auto rng = make_rng(3);
  int declined = 0, by_gap = 0;
  for (int k = 0; k < 100; ++k) {
    std::vector<StatePoint> g;
    for (int j = 0; j <= 6; ++j) {
      StatePoint p;
      p.nu = 0.5 + 0.02 * j;
      const double xi = 0.5 * std::pow(0.84 - p.nu, -0.7);
      p.xi_err = 0.05 * xi;
      p.xi = xi + gsl_ran_gaussian(rng.get(), p.xi_err);
      p.xi_ratio = 2.0;  // network regime throughout
      p.xi_ratio_err = 0.1;
      g.push_back(p);
    }
    const auto d = divergence_fit(g);
    declined += std::isnan(d.nu_c) && !d.note.empty();
    by_gap += d.note.find("do not bound nu_c") != std::string::npos;
  }
  CHECK(declined == 100);
  CHECK(by_gap > 0);  // the gap test itself declines some (others do not converge)
}

TEST_CASE("nu_c fit: fewer than 4 network points give no estimate, with the reason", "[batch][state]") {
  // ν_bc = 0.77: 17 points, of which only ν = 0.78, 0.80, 0.82 are in the network regime.
  const auto g = two_regime_group(0.5, 0.84, 0.7, 0.77, 0.01, nullptr);
  const auto d = divergence_fit(g);
  CHECK(d.points == 3);
  CHECK(std::isnan(d.nu_c));
  CHECK(d.note.find("3 network-regime points") != std::string::npos);
  // A point whose regime is unknown (no ratio) is not used either.
  auto h = two_regime_group(0.5, 0.84, 0.7, 0.76, 0.01, nullptr);  // 4 network points
  REQUIRE(divergence_fit(h).note.empty());
  h.back().xi_ratio = std::nan("");
  CHECK(std::isnan(divergence_fit(h).nu_c));
}
