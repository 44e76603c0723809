// ξ estimators on noise-free synthetic curves (exact or quadrature-limited answers), the cases
// where an estimator must decline, and input validation. Noise and error coverage: test_xi_coverage.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "analyze/xi/test_xi_synthetic.hpp"

using namespace grancorr::analyze;
using xi_test::make_curve;
using xi_test::Spec;

namespace {
XiOptions no_boot() {
  XiOptions o;
  o.bootstrap = false;
  return o;
}
// ∫0^∞ ℓ^m e^(−ℓ/ξ) cos(qℓ + φ) dℓ = Re(e^{iφ} m!/z^{m+1}), z = 1/ξ − iq.
double osc_moment(int m, double xi, double lambda, double phi) {
  const std::complex<double> z(1 / xi, -2 * std::numbers::pi / lambda);
  std::complex<double> v = std::polar(1.0, phi) / z;
  for (int i = 0; i < m; ++i) v *= static_cast<double>(i + 1) / z;
  return v.real();
}
}  // namespace

TEST_CASE("integral ratio and second moment of a pure exponential", "[xi]") {
  // Midpoint rule on bins of width Δ: Σ(b+½)Δ q^b / Σ q^b = ξ(1 + (Δ/ξ)²/12 + …) (q = e^(−Δ/ξ)),
  // i.e. 2·10⁻⁴ relative for Δ = 0.05, ξ = 1; truncation at 12ξ adds −12 e^(−12) ≈ −7·10⁻⁵.
  Spec s;
  const Curve c = make_curve(s, xi_test::exponential(1.0, 2.5));
  XiEstimate r = xi_integral_ratio(c, no_boot());
  REQUIRE(r.applicable());
  CHECK(*r.value == Approx(1.0).epsilon(5e-4));
  CHECK(r.range_min == 0.0);
  CHECK(r.range_max == Approx(12.0));
  CHECK(r.points == 240);
  // Sensitivity to the cutoff: the truncated exponential at L = 6 and 9 is still ≈ ξ.
  CHECK(r.detail("xi_at_half_lmax") == Approx(1 - 6 * std::exp(-6.0) / (1 - std::exp(-6.0))).epsilon(5e-4));
  // From L = 9 to 12 the truncation term 9e^(−9)/(1 − e^(−9)) = 1.1·10⁻³ disappears.
  CHECK(r.detail("relative_change_three_quarter_to_full") == Approx(9 * std::exp(-9.0)).margin(2e-4));
  XiEstimate m = xi_second_moment(c, no_boot());
  REQUIRE(m.applicable());
  CHECK(*m.value == Approx(1.0).epsilon(1e-3));
}

TEST_CASE("the cutoff scan follows the truncated exponential", "[xi]") {
  // ξ(L) = ξ − L e^(−L/ξ)/(1 − e^(−L/ξ)) for an exponential truncated at L.
  Spec s;
  const Curve c = make_curve(s, xi_test::exponential(1.0));
  CutoffScan scan = integral_ratio_cutoff_scan(c, no_boot());
  REQUIRE(scan.lmax.size() == c.x.size());
  for (std::size_t i = 19; i < scan.lmax.size(); i += 20) {
    const double L = scan.lmax[i];
    CHECK(scan.xi[i] == Approx(1 - L * std::exp(-L) / (1 - std::exp(-L))).epsilon(2e-3));
  }
}

TEST_CASE("integral ratio declines when it has not converged in the cutoff", "[xi]") {
  // Truncated exponential, ξ(L) = ξ − L e^(−L/ξ)/(1 − e^(−L/ξ)): a change from L = 9 to 12 of at most
  // 25 % (L ≪ ξ), so even ξ = 6 (L = 2ξ, change 17.1 %) is kept, with its truncated value.
  Spec s;
  const auto f = [](double x) { return 1 - x * std::exp(-x) / (1 - std::exp(-x)); };
  XiEstimate ok = xi_integral_ratio(make_curve(s, xi_test::exponential(6.0)), no_boot());
  REQUIRE(ok.applicable());
  // Midpoint-rule error ~(Δ/ξ)²/12 is negligible here; 2e-3 covers it.
  CHECK(*ok.value == Approx(6.0 * f(2.0)).epsilon(2e-3));
  CHECK(ok.detail("relative_change_three_quarter_to_full") == Approx((f(2.0) - f(1.5)) / f(2.0)).margin(2e-3));
  // A C that changes sign beyond 3ℓ_max/4 (weak anticorrelated tail −0.05): ∫C, ∫ℓC over [0, 9] are
  // 1.98, 3.76 (ratio 1.90); the tail adds −0.15, −1.58, so ξ(12) = 1.19: a 60 % change, declined.
  const Curve tail = make_curve(s, [](double x) { return x < 9 ? std::exp(-x / 2) : -0.05; });
  XiEstimate no = xi_integral_ratio(tail, no_boot());
  CHECK_FALSE(no.applicable());
  CHECK(no.not_applicable.find("not converged in the cutoff") != std::string::npos);
  // The limit is an option: the 17 % change of the truncated exponential is refused at 0.15.
  XiOptions strict = no_boot();
  strict.max_cutoff_change = 0.15;
  CHECK_FALSE(xi_integral_ratio(make_curve(s, xi_test::exponential(6.0)), strict).applicable());
}

TEST_CASE("integral ratio of a damped oscillation is the analytic moment ratio, not ξ", "[xi]") {
  // Eq. 3 on e^(−ℓ/ξ)cos(2πℓ/λ + φ) gives Re(e^{iφ}/z²)/Re(e^{iφ}/z): 3.41 for ξ = 1.5, λ = 2, φ = 0.3.
  // Δ = 0.01: midpoint error ≈ (qΔ)²/24 ≈ 4·10⁻⁵ of each integral; the tolerance allows ×5.
  Spec s;
  s.dx = 0.01;
  s.x_max = 40;
  const Curve c = make_curve(s, xi_test::damped(1.5, 2.0, 0.3));
  XiEstimate r = xi_integral_ratio(c, no_boot());
  REQUIRE(r.applicable());
  const double expect = osc_moment(1, 1.5, 2.0, 0.3) / osc_moment(0, 1.5, 2.0, 0.3);
  CHECK(expect == Approx(3.41).margin(0.01));
  CHECK(*r.value == Approx(expect).epsilon(1e-3));
  // With φ = 0 the ratio is negative: no length, and the estimator says so.
  const Curve c0 = make_curve(s, xi_test::damped(1.5, 2.0, 0.0));
  XiEstimate r0 = xi_integral_ratio(c0, no_boot());
  CHECK_FALSE(r0.applicable());
  CHECK_THAT(r0.not_applicable, Catch::Contains("not a positive length"));
}

TEST_CASE("envelope of a pure exponential (no sign change) is exact", "[xi]") {
  Spec s;
  const Curve c = make_curve(s, xi_test::exponential(0.8, 3.0));
  XiEstimate e = xi_envelope(c, no_boot());
  REQUIRE(e.applicable());
  CHECK(*e.value == Approx(0.8).epsilon(1e-9));
  CHECK(e.detail("extrema_mode") == 0.0);
  CHECK(e.points == 240);
}

TEST_CASE("envelope through the extrema of a damped oscillation", "[xi]") {
  // The extrema of e^(−ℓ/ξ)|cos| all sit at the same fraction cos δ of the envelope, so their
  // logarithms lie on a line of slope −1/ξ. The 5-bin parabola locates each to O(Δ⁴): 10⁻³ is ample.
  Spec s;
  const Curve c = make_curve(s, xi_test::damped(1.5, 2.0, 0.3));
  XiEstimate e = xi_envelope(c, no_boot());
  REQUIRE(e.applicable());
  CHECK(*e.value == Approx(1.5).epsilon(1e-3));
  CHECK(e.detail("extrema_mode") == 1.0);
  CHECK(e.points >= 10);
}

TEST_CASE("damped oscillation fit recovers ξ, λ, φ exactly without noise", "[xi]") {
  Spec s;
  const Curve c = make_curve(s, xi_test::damped(1.5, 2.0, 0.3, 0.7));
  XiOptions o = no_boot();
  o.x_min = 0.0;
  XiEstimate d = xi_damped_oscillation(c, o);
  REQUIRE(d.applicable());
  CHECK(*d.value == Approx(1.5).epsilon(1e-6));
  CHECK(d.detail("wavelength") == Approx(2.0).epsilon(1e-6));
  CHECK(d.detail("phase") == Approx(0.3).margin(1e-6));
  CHECK(d.detail("amplitude") == Approx(0.7).epsilon(1e-6));
  CHECK(d.chi2 < 1e-6);
  // Default range: from the largest |C| (here the first bin) — same answer.
  XiEstimate d2 = xi_damped_oscillation(c, no_boot());
  REQUIRE(d2.applicable());
  CHECK(*d2.value == Approx(1.5).epsilon(1e-6));
}

TEST_CASE("Ornstein-Zernike fit recovers ξ and the background", "[xi]") {
  // S(k) on the wavevectors of a 50-wide box, k = 2πn/50.
  Spec s;
  s.dx = 2 * std::numbers::pi / 50;
  s.x_first = 0.5 * s.dx;  // centres at k = n·dk
  s.x_max = s.x_first + 60 * s.dx;
  const Curve S = make_curve(s, xi_test::lorentzian(2.0, 5.0, 1.0));
  XiEstimate z = xi_ornstein_zernike(S, no_boot());
  REQUIRE(z.applicable());
  CHECK(*z.value == Approx(2.0).epsilon(1e-6));
  CHECK(z.detail("background") == Approx(1.0).epsilon(1e-6));
  CHECK(z.detail("S0") == Approx(5.0).epsilon(1e-6));
  // Self-consistent range k ≤ 3/ξ = 1.5.
  CHECK(z.range_max <= 1.5);
  CHECK(z.range_max > 1.5 - s.dx);
}

TEST_CASE("estimators that do not apply say so and return no number", "[xi][na]") {
  Spec s;
  SECTION("damped oscillation needs a sign change") {
    const Curve c = make_curve(s, xi_test::exponential(1.0));
    XiEstimate d = xi_damped_oscillation(c, no_boot());
    CHECK_FALSE(d.applicable());
    CHECK_FALSE(d.value.has_value());
    CHECK_THAT(d.not_applicable, Catch::Contains("no sign change"));
  }
  SECTION("a curve with nothing above its noise floor") {
    Curve c = make_curve(s, xi_test::exponential(1.0));
    for (auto& v : c.y) v = 0.0;
    c.se.assign(c.y.size(), 0.01);
    for (Estimator e :
         {Estimator::integral_ratio, Estimator::envelope, Estimator::damped_oscillation, Estimator::second_moment}) {
      XiEstimate r = estimate_xi(e, c, no_boot());
      INFO(estimator_name(e));
      CHECK_FALSE(r.applicable());
      CHECK_FALSE(r.not_applicable.empty());
    }
    CHECK_THAT(xi_integral_ratio(c, no_boot()).not_applicable, Catch::Contains("consistent with zero"));
  }
  SECTION("envelope with too few points above the noise floor") {
    Curve c;
    for (int b = 0; b < 40; ++b) {
      c.x.push_back(0.05 * (b + 0.5));
      c.y.push_back(std::exp(-c.x.back() / 0.05));  // 0.61, 0.22, 0.08, …
      c.se.push_back(0.05);                         // floor 3·se = 0.15: two bins above it
    }
    XiEstimate e = xi_envelope(c, no_boot());
    CHECK_FALSE(e.applicable());
    CHECK_THAT(e.not_applicable, Catch::Contains("only 2 envelope point"));
  }
  SECTION("envelope with a single sign change") {
    const Curve c = make_curve(s, [](double l) { return std::exp(-l) * (1 - l / 3); });
    XiEstimate e = xi_envelope(c, no_boot());
    CHECK_FALSE(e.applicable());
    CHECK_THAT(e.not_applicable, Catch::Contains("changes sign once"));
  }
  SECTION("Ornstein-Zernike on a dip at small k (anticorrelated forces)") {
    Spec k;
    k.dx = 0.1;
    k.x_first = 0.05;
    k.x_max = 6.05;
    const Curve S = make_curve(k, xi_test::lorentzian(1.0, -2.0, 5.0));
    XiEstimate z = xi_ornstein_zernike(S, no_boot());
    CHECK_FALSE(z.applicable());
    CHECK_THAT(z.not_applicable, Catch::Contains("S0"));
  }
  SECTION("Ornstein-Zernike with ξ beyond what the smallest k resolves") {
    Spec k;
    k.dx = 2 * std::numbers::pi / 50;
    k.x_first = 0.5 * k.dx;
    k.x_max = k.x_first + 40 * k.dx;
    const Curve S = make_curve(k, xi_test::lorentzian(100.0, 5.0, 1.0));
    XiEstimate z = xi_ornstein_zernike(S, no_boot());
    CHECK_FALSE(z.applicable());
    CHECK_THAT(z.not_applicable, Catch::Contains("not resolved"));
  }
  SECTION("a requested range with no bins") {
    const Curve c = make_curve(s, xi_test::exponential(1.0));
    XiOptions o = no_boot();
    o.x_min = 50;
    XiEstimate r = xi_integral_ratio(c, o);
    CHECK_FALSE(r.applicable());
    CHECK_THAT(r.not_applicable, Catch::Contains("no bin centre"));
  }
}

TEST_CASE("the noise rule for the cutoff stops where C sinks into its errors", "[xi]") {
  Spec s;
  s.noise = 0.002;
  s.seed = 7;
  const Curve c = make_curve(s, xi_test::exponential(1.0));
  XiOptions o = no_boot();
  o.lmax_rule = LmaxRule::noise;
  XiEstimate r = xi_integral_ratio(c, o);
  REQUIRE(r.applicable());
  // |C| = e^(−ℓ) crosses 3·0.002 at ℓ = 5.1; single noise excursions beyond may extend it a little,
  // never to the 12 of the full range (10 quiet bins in a row end the search).
  CHECK(r.range_max > 4.0);
  CHECK(r.range_max < 8.0);
}

TEST_CASE("curve validation rejects inconsistent input with one line", "[xi]") {
  Curve c;
  c.x = {0.5, 1.5, 2.5};
  c.y = {1, 2};
  c.se = {1, 1, 1};
  CHECK_THROWS_WITH(xi_integral_ratio(c, no_boot()), Catch::Contains("3 bin centres but 2 values"));
  c.y = {1, 2, 3};
  c.x = {0.5, 0.4, 2.5};
  CHECK_THROWS_WITH(xi_envelope(c, no_boot()), Catch::Contains("not increasing"));
  c.x = {0.5, 1.5, 2.5};
  c.blocks = {{1, 2}, {1, 2, 3}};
  CHECK_THROWS_WITH(xi_integral_ratio(c, no_boot()), Catch::Contains("block sample 0 has 2 bins"));
}

TEST_CASE("estimator names and lists", "[xi]") {
  CHECK(parse_estimator_list("all").size() == 5);
  auto l = parse_estimator_list("ratio,osc,ratio");
  REQUIRE(l.size() == 2);
  CHECK(l[0] == Estimator::integral_ratio);
  CHECK(l[1] == Estimator::damped_oscillation);
  for (Estimator e : all_estimators) CHECK(parse_estimator(estimator_name(e)) == e);
  // The names are those of the files (/xi/NAME) and the short names only parse.
  CHECK(estimator_name(Estimator::second_moment) == "second_moment");
  CHECK(estimator_name(Estimator::envelope) == "envelope");
  CHECK(parse_estimator("env") == Estimator::envelope);
  CHECK(parse_estimator("oz") == Estimator::ornstein_zernike);
  CHECK(parse_estimator("m2") == Estimator::second_moment);
  CHECK_THROWS_WITH(parse_estimator_list("ratio,bogus"), Catch::Contains("unknown estimator 'bogus'"));
  CHECK_THROWS(parse_estimator_list("ratio,"));
}

TEST_CASE("ξ/ξ_el and the regime", "[xi]") {
  XiRatio r = xi_ratio(0.9, 0.01, 0.785, 0.0);
  CHECK(r.ratio == Approx(0.9 / 0.785));
  CHECK(r.regime == "binary-collision");
  CHECK_FALSE(r.near_threshold);
  XiRatio n = xi_ratio(2.0, 0.1, 1.0, 0.05);
  CHECK(n.regime == "network");
  CHECK(n.standard_error == Approx(2.0 * std::hypot(0.05, 0.05)));
  XiRatio b = xi_ratio(1.27, 0.02, 1.0, 0.0);
  CHECK(b.regime == "network");
  CHECK(b.near_threshold);
  CHECK(std::isnan(xi_ratio(1.0, 0.1, 0.0, 0.0).ratio));
}

TEST_CASE("empty bins (count 0, value NaN) are dropped; their span goes to the neighbours", "[xi][empty]") {
  // Bins [0,1) ... [4,5): bins 0 and 2 are empty (an FFT lag reaches neither), bin 3 has a NaN
  // with pairs counted (corrupt: must stay, for validate() to refuse it).
  Curve c;
  c.x = {0.5, 1.5, 2.5, 3.5, 4.5};
  c.edges = {0, 1, 2, 3, 4, 5};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.y = {nan, 1.0, nan, 2.0, 3.0};
  c.se = {nan, 0.1, nan, 0.2, 0.3};
  c.blocks = {{nan, 1.1, nan, 2.1, 3.1}, {nan, 0.9, nan, 1.9, 2.9}};
  c.block_weights = {10, 12};
  const Curve d = without_empty_bins(c, {0, 5, 0, 4, 3});
  CHECK(d.x == std::vector<double>{1.5, 3.5, 4.5});
  CHECK(d.y == std::vector<double>{1.0, 2.0, 3.0});
  CHECK(d.se == std::vector<double>{0.1, 0.2, 0.3});
  // Leading gap: the range starts at the first kept bin; inner gap [2,3) split at its middle.
  CHECK(d.edges == std::vector<double>{1.0, 2.5, 4.0, 5.0});
  REQUIRE(d.blocks.size() == 2);
  CHECK(d.blocks[0] == std::vector<double>{1.1, 2.1, 3.1});
  CHECK(d.block_weights == c.block_weights);
  CHECK_NOTHROW(d.validate("d"));
  // The integral ratio over the kept bins: Σ x y w / Σ y w with widths 1.5, 1.5, 1.
  XiOptions o = no_boot();
  o.max_cutoff_change = 1e9;  // three bins: the convergence rule is not what is tested here
  const XiEstimate r = xi_integral_ratio(d, o);
  REQUIRE(r.applicable());
  CHECK(*r.value == Approx((1.5 * 1 * 1.5 + 3.5 * 2 * 1.5 + 4.5 * 3 * 1) / (1 * 1.5 + 2 * 1.5 + 3 * 1)).epsilon(1e-12));
  // A NaN where pairs were counted is not "empty": kept, and refused by validate().
  const Curve bad = without_empty_bins(c, {0, 5, 1, 4, 3});
  CHECK(bad.x.size() == 4);
  CHECK_THROWS_WITH(bad.validate("C"), Catch::Contains("non-finite"));
}
