// Tests of the pooled contact-force statistics (analyze/force_statistics.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "grancorr/analyze/forces/force_statistics.hpp"

using namespace grancorr::analyze;
using grancorr::formats::FrameContacts;

namespace {

double brute_ks(const std::vector<double>& a, const std::vector<double>& b) {
  // sup over all sample points of |F_a(x) − F_b(x)|, CDFs right-continuous: the sup of the
  // difference of two step functions is attained at one of the jump points.
  auto cdf = [](const std::vector<double>& s, double x) {
    return static_cast<double>(std::count_if(s.begin(), s.end(), [&](double v) { return v <= x; })) /
           static_cast<double>(s.size());
  };
  double d = 0.0;
  for (const auto* s : {&a, &b})
    for (double x : *s) d = std::max(d, std::abs(cdf(a, x) - cdf(b, x)));
  return d;
}

// A frame of K contacts between grains 2c and 2c+1 (masses 1), with given F_n and pre-solve
// normal velocities.
FrameContacts make_frame(const std::vector<double>& fn, const std::vector<double>& un) {
  FrameContacts c;
  for (std::size_t k = 0; k < fn.size(); ++k) {
    c.pair.push_back(static_cast<std::int32_t>(2 * k));
    c.pair.push_back(static_cast<std::int32_t>(2 * k + 1));
    c.normal.push_back(1.0);
    c.normal.push_back(0.0);
  }
  c.force_normal = fn;
  c.velocity_normal_pre = un;
  return c;
}

const RunForceParameters run{{0.75, 0.01}, 0.0};

// Binary regime (dense = false): every contact is an approaching pair whose force is exactly its
// F_bc. Dense regime: F_n = F_bc W with W ~ Exp(1), a stand-in for the cluster contribution that
// moves the maximum of P(f) to 0 while P(f_bc) keeps its peak.
ForceStatistics binary_frames(std::size_t frames, std::size_t per_frame, bool dense, std::uint64_t seed,
                              const ForceOptions& o = {}) {
  std::mt19937_64 rng(seed);
  std::gamma_distribution<double> speed(2.0, 0.5);
  std::exponential_distribution<double> ex(1.0);
  ForceStatistics s(o);
  const double scale = (1.0 + run.collision.restitution) * 0.5 / run.collision.time_step;  // μ = 1/2
  for (std::size_t t = 0; t < frames; ++t) {
    std::vector<double> fn, un;
    for (std::size_t k = 0; k < per_frame; ++k) {
      const double u = -speed(rng);
      un.push_back(u);
      fn.push_back(scale * (-u) * (dense ? ex(rng) : 1.0));
    }
    s.add(make_frame(fn, un), std::vector<double>(2 * per_frame, 1.0), run);
  }
  return s;
}

}  // namespace

TEST_CASE("KS statistic: identical samples give 0, disjoint ones 1, and it matches brute force", "[force][ks]") {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> a(500);
  for (auto& x : a) x = g(rng);
  CHECK(ks_statistic(a, a) == 0.0);
  auto shuffled = a;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  CHECK(ks_statistic(a, shuffled) == 0.0);
  CHECK(ks_statistic({1, 2, 3}, {4, 5}) == 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> x(37 + trial), y(50);
    for (auto& v : x) v = std::round(4.0 * g(rng)) / 4.0;  // many ties
    for (auto& v : y) v = std::round(4.0 * (g(rng) + 0.3)) / 4.0;
    CHECK(ks_statistic(x, y) == Approx(brute_ks(x, y)).epsilon(1e-14));
  }
  CHECK_THROWS_AS(ks_statistic({}, {1.0}), std::invalid_argument);
}

TEST_CASE("Hellinger and L1 distances of binned densities", "[force][distance]") {
  const std::vector<double> p{1, 2, 3, 0}, q{2, 4, 6, 0}, r{0, 0, 0, 5};
  CHECK(hellinger_distance(p, q) == Approx(0.0).margin(1e-8));  // same distribution, other counts
  CHECK(l1_distance(p, q) == Approx(0.0).margin(1e-15));
  CHECK(hellinger_distance(p, r) == Approx(1.0));
  CHECK(l1_distance(p, r) == Approx(2.0));
  // Two-bin hand computation: p = (1/2, 1/2), q = (1/4, 3/4).
  CHECK(hellinger_distance(std::vector<double>{1, 1}, std::vector<double>{1, 3}) ==
        Approx(std::sqrt(1.0 - (std::sqrt(0.125) + std::sqrt(0.375)))));
  CHECK(l1_distance(std::vector<double>{1, 1}, std::vector<double>{1, 3}) == Approx(0.5));
}

TEST_CASE("binary regime: P(f) equals P(f_bc), every contact equals its binary force", "[force][statistics]") {
  const auto s = binary_frames(100, 200, false, 42);
  const auto r = s.finish();
  CHECK(r.frames == 100);
  CHECK(r.contacts == 20000);
  CHECK(r.approaching == 20000);
  CHECK(r.approaching_fraction == 1.0);
  // F_n is stored as float32 (relative rounding 6e-8), far inside the 1e-4 tolerance.
  CHECK(r.match_fraction == 1.0);
  CHECK(r.match_fraction_approaching == 1.0);
  // Same sample up to a common factor (F_n = F_bc): f and f_bc coincide to float rounding, so
  // KS is 0 unless rounding reorders ties, which it cannot (monotone scaling).
  CHECK(r.ks <= 1.0 / 20000.0);
  CHECK(r.hellinger <= 1e-3);
  CHECK(r.fmax.mode == Approx(r.fmax_bc.mode).margin(1e-6));
  CHECK(r.mean_force == Approx(r.mean_force_bc).epsilon(1e-6));
  // Speeds Gamma(2, 1/2): f = u/<u> is Gamma(2) of mean 1, mode 0.5 (tolerance of test_kde:
  // 1.2 n^{-1/5} = 0.16 at n = 2e4).
  CHECK(std::abs(r.fmax.mode - 0.5) <= 1.2 * std::pow(20000.0, -0.2));
  CHECK_FALSE(r.fmax.at_zero);
}

TEST_CASE("dense regime: a cluster term separates P(f) from P(f_bc)", "[force][statistics]") {
  // F_n = F_bc W, W ~ Exp(1): f = G W/<G W> (G ~ Gamma(2)) against f_bc = G. The exact KS
  // distance of these two laws is ≈ 0.24 (Monte Carlo, 4e5 each); with 2e4 contacts each, the sampling scatter of KS is
  // ~ 1.36 sqrt(2/2e4) ≈ 0.014, so KS > 0.1 cannot fail by chance. No contact matches its
  // binary force (P(|W − 1| ≤ 1e-4) ≈ 7e-5). P(f) has its maximum at 0, P(f_bc) a peak.
  const auto r = binary_frames(100, 200, true, 43).finish();
  CHECK(r.ks > 0.1);
  CHECK(r.hellinger > 0.05);
  CHECK(r.l1 > 0.1);
  CHECK(r.match_fraction < 0.001);
  CHECK(r.fmax.at_zero);
  CHECK_FALSE(r.fmax_bc.at_zero);
  // Normalisation: f has mean 1 and the density integrates to 1 with the overflow.
  double integral = r.pdf.above;
  for (std::size_t b = 0; b < r.pdf.density.size(); ++b)
    integral += r.pdf.density[b] * (r.pdf.edges[b + 1] - r.pdf.edges[b]);
  CHECK(integral == Approx(1.0).epsilon(1e-12));
  double log_integral = r.log_pdf.below + r.log_pdf.above;
  for (std::size_t b = 0; b < r.log_pdf.density.size(); ++b)
    log_integral += r.log_pdf.density[b] * (r.log_pdf.edges[b + 1] - r.log_pdf.edges[b]);
  CHECK(log_integral == Approx(1.0).epsilon(1e-12));
  CHECK(r.log_pdf.above == 0.0);  // the log bins end above the largest f
}

TEST_CASE("block errors of P(f) match the binomial error for independent frames", "[force][statistics]") {
  // Independent frames: blocks are single frames (τ_int ≈ 1/2), and the jackknife error of a bin
  // density must be close to sqrt(p (1 − p) / N) / width. With ~200 groups the jackknife error
  // itself scatters by ~ 1/sqrt(2·200) = 5 %; we allow ±30 % on bins holding ≥ 1 % of the data.
  ForceOptions o;
  o.bins = 20;
  o.range = 4.0;
  const auto r = binary_frames(200, 100, false, 44, o).finish();
  CHECK(r.blocks.n_blocks >= 100);
  const double n = static_cast<double>(r.contacts);
  int checked = 0;
  for (std::size_t b = 0; b < r.pdf.density.size(); ++b) {
    const double w = r.pdf.edges[b + 1] - r.pdf.edges[b];
    const double p = r.pdf.count[b] / n;
    if (p < 0.01) continue;
    const double expect = std::sqrt(p * (1 - p) / n) / w;
    INFO("bin " << b << " p = " << p);
    CHECK(r.pdf.error[b] == Approx(expect).epsilon(0.3));
    ++checked;
  }
  CHECK(checked >= 8);
  CHECK(r.mean_force_error > 0.0);
}

TEST_CASE("merge of two accumulators equals one accumulator over all frames", "[force][statistics]") {
  ForceOptions o;
  o.kde.bootstrap = 20;
  auto a = binary_frames(30, 50, true, 7, o);
  const auto b = binary_frames(20, 60, true, 8, o);
  // The same frames added to one accumulator in order.
  const auto all = binary_frames(30, 50, true, 7, o);
  a.merge(b);
  // The same frames in the same order through an empty accumulator.
  ForceStatistics empty(o);
  empty.merge(all);
  empty.merge(b);
  const auto ra = a.finish(), rb = empty.finish();
  CHECK(ra.frames == 50);
  CHECK(ra.contacts == 30 * 50 + 20 * 60);
  CHECK(ra.mean_force == rb.mean_force);
  CHECK(ra.ks == rb.ks);
  CHECK(ra.pdf.density == rb.pdf.density);
  CHECK(ra.pdf.error == rb.pdf.error);
  CHECK(ra.fmax.mode == rb.fmax.mode);
  CHECK(ra.fmax.ci_low == rb.fmax.ci_low);
}

TEST_CASE("friction: mobilisation distribution and sliding fraction", "[force][statistics][friction]") {
  // Half the contacts slide (|F_t| = μ F_n, either sign), the others have a mobilisation uniform
  // on [0, 0.9): sliding fraction exactly 1/2, no Coulomb violation, flat density below 0.9.
  ForceOptions o;
  o.friction = true;
  o.friction_bins = 10;
  ForceStatistics s(o);
  const RunForceParameters fr{{0.5, 0.01}, 0.4};
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 0.9), f(0.5, 2.0);
  for (int t = 0; t < 40; ++t) {
    std::vector<double> fn, un;
    for (int k = 0; k < 100; ++k) {
      fn.push_back(f(rng));
      un.push_back(-f(rng));
    }
    auto c = make_frame(fn, un);
    for (int k = 0; k < 100; ++k) {
      const double m = k % 2 ? 1.0 : u(rng);
      c.force_tangential.push_back((k % 4 == 1 ? -1.0 : 1.0) * m * fr.friction * fn[static_cast<std::size_t>(k)]);
    }
    s.add(c, std::vector<double>(200, 1.0), fr);
  }
  const auto r = s.finish();
  REQUIRE(r.has_friction);
  CHECK(r.frictional_contacts == 4000);
  CHECK(r.sliding_fraction == Approx(0.5).margin(1e-12));
  CHECK(r.mobilisation.above == 0.0);
  // Last bin [0.9, 1]: the sliding half, density 0.5 / 0.1 = 5.
  CHECK(r.mobilisation.density.back() == Approx(5.0).epsilon(1e-9));
  // Bins below 0.9: 0.5/0.9 per unit mobilisation on average; each bin within 5 sigma of it.
  for (std::size_t b = 0; b + 1 < r.mobilisation.density.size(); ++b) {
    CHECK(r.mobilisation.density[b] == Approx(0.5 / 0.9).margin(5.0 * r.mobilisation.error[b] + 1e-12));
  }
}

TEST_CASE("friction: the Coulomb limit within tolerance slides, beyond it is a violation",
          "[force][statistics][friction]") {
  // Mobilisations 0.2, 1, 1 + 5e-5 (inside the 1e-4 tolerance), 1.5: two slide, one violates.
  ForceOptions o;
  o.friction = true;
  o.kde.bootstrap = 0;
  ForceStatistics s(o);
  const RunForceParameters fr{{0.5, 0.01}, 0.5};
  auto c = make_frame({1.0, 2.0, 4.0, 1.0}, {-1.0, -2.0, -3.0, -0.5});
  c.force_tangential = {0.2 * 0.5 * 1.0, -1.0 * 0.5 * 2.0, (1.0 + 5e-5) * 0.5 * 4.0, 1.5 * 0.5 * 1.0};
  s.add(c, std::vector<double>(8, 1.0), fr);
  const auto r = s.finish();
  CHECK(r.sliding_fraction == Approx(0.5));
  CHECK(r.mobilisation.above == Approx(0.25));
  CHECK(r.mobilisation.count.back() == 2.0);
}

TEST_CASE("bad input: no contacts, no pre-solve velocities, friction asked of a frictionless run",
          "[force][statistics]") {
  ForceStatistics empty;
  empty.add(FrameContacts{}, {}, run);                     // a frame without contacts is fine…
  CHECK_THROWS_AS(empty.finish(), std::invalid_argument);  // …but nothing to analyse
  ForceStatistics s;
  auto c = make_frame({1.0}, {-1.0});
  c.velocity_normal_pre.clear();
  CHECK_THROWS_AS(s.add(c, {1, 1}, run), std::invalid_argument);
  ForceOptions o;
  o.friction = true;
  ForceStatistics sf(o);
  CHECK_THROWS_AS(sf.add(make_frame({1.0}, {-1.0}), {1, 1}, run), std::invalid_argument);  // μ = 0
  auto ct = make_frame({1.0}, {-1.0});
  CHECK_THROWS_AS(sf.add(ct, {1, 1}, {{0.5, 0.01}, 0.3}), std::invalid_argument);  // no F_t
  ForceStatistics separating;
  separating.add(make_frame({1.0, 2.0}, {0.5, 0.1}), {1, 1, 1, 1}, run);
  CHECK_THROWS_AS(separating.finish(), std::invalid_argument);  // no approaching contact
  CHECK_THROWS_AS(s.add(make_frame({-1.0}, {-1.0}), {1, 1}, run), std::invalid_argument);
}
