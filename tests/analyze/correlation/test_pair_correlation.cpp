// Direct method: cell lists against the O(N²) reference, invariances, known answers.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr::analyze;
using grancorr::test::isolated_pairs;
using grancorr::test::random_frame;

namespace {

// Histograms equal "to rounding": counts exactly (each pair is found once, no more), sums to
// 1e-12 of the sum of |F^i·F^j| in the bin (summation order differs between the two methods;
// relative rounding of a double sum of n terms is ≲ n·1e-16, n ≤ 10⁵ here).
void require_same(const FrameHistogram& a, const FrameHistogram& b, const FrameHistogram& scale) {
  REQUIRE(a.pair_sum.size() == b.pair_sum.size());
  std::size_t count_diff = 0, sum_diff = 0;
  for (std::size_t k = 0; k < a.pair_sum.size(); ++k) {
    if (a.pair_count[k] != b.pair_count[k]) ++count_diff;
    const double tol = 1e-12 * std::max(1.0, scale.pair_count[k]) * 10.0;
    if (std::fabs(a.pair_sum[k] - b.pair_sum[k]) > tol) ++sum_diff;
  }
  CHECK(count_diff == 0);
  CHECK(sum_diff == 0);
  CHECK(a.norm == Approx(b.norm).epsilon(1e-14));
  CHECK(a.grains == b.grains);
}

double total(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

}  // namespace

TEST_CASE("folded_angle matches std::atan2 folded into 0..pi", "[corr][direct]") {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double dx = g(rng), dy = g(rng);
    double ref = std::atan2(dy, dx);
    if (ref < 0) ref += std::numbers::pi;
    if (ref >= std::numbers::pi) ref -= std::numbers::pi;
    worst = std::max(worst, std::fabs(folded_angle(dx, dy) - ref));
  }
  // Cephes' rational arctangent is accurate to a few ulp; 1e-14 rad leaves room for the reduction.
  CHECK(worst < 1e-14);
  // Axes and the fold: θ(−ℓ) = θ(ℓ), θ ∈ [0, π).
  CHECK(folded_angle(1, 0) == 0.0);
  CHECK(folded_angle(-1, 0) == 0.0);
  CHECK(folded_angle(0, 1) == Approx(std::numbers::pi / 2).epsilon(1e-15));
  CHECK(folded_angle(0, -1) == Approx(std::numbers::pi / 2).epsilon(1e-15));
  CHECK(folded_angle(-1, 1) == Approx(3 * std::numbers::pi / 4).epsilon(1e-15));
  CHECK(folded_angle(1, -1) == Approx(3 * std::numbers::pi / 4).epsilon(1e-15));
}

TEST_CASE("angle_bin (counted boundaries) equals floor(folded angle * ntheta / pi)", "[corr][direct]") {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int nt : {2, 3, 4, 7, 8, 12, 16, 24, 28, 31, 32, 33, 64}) {
    const PairBinning k(CorrelationBinning::make(10.0, 0.1, nt));
    CHECK(k.count_angle == (nt <= kMaxCountedAngles));
    CHECK(k.octant == (nt % 4 == 0 && nt <= kMaxCountedAngles));
    int mismatches = 0, near = 0;
    for (int s = 0; s < 100000; ++s) {
      const double dx = g(rng), dy = g(rng);
      const double q = folded_angle(dx, dy) * nt / std::numbers::pi;
      // Within 1e-12 of a boundary the two roundings may legitimately disagree: skip those.
      if (std::fabs(q - std::nearbyint(q)) < 1e-12) {
        ++near;
        continue;
      }
      const int ref = std::min(nt - 1, static_cast<int>(q));
      if (angle_bin(dx, dy, k) != ref) ++mismatches;
    }
    INFO("ntheta " << nt << " skipped near boundaries " << near);
    CHECK(mismatches == 0);
    // The axes and the fold: θ(−ℓ) = θ(ℓ); θ = 0 along ±x, the last bin just below π.
    CHECK(angle_bin(1.0, 0.0, k) == 0);
    CHECK(angle_bin(-1.0, 0.0, k) == 0);
    CHECK(angle_bin(-1.0, 1e-9, k) == nt - 1);
    CHECK(angle_bin(1.0, -1e-9, k) == nt - 1);
    CHECK(angle_bin(0.3, 0.7, k) == angle_bin(-0.3, -0.7, k));
    // Directions on the bin edges that a double can hold exactly: the axes and, for nθ a multiple
    // of 4, the diagonals (where the octant reflection must keep the left-closed convention).
    // Exact by construction without the arctangent only (nθ ≤ kMaxCountedAngles).
    if (!k.count_angle) continue;
    CHECK(angle_bin(0.0, 2.5, k) == nt / 2);
    CHECK(angle_bin(0.0, -2.5, k) == nt / 2);
    if (k.octant) {
      CHECK(angle_bin(1.5, 1.5, k) == nt / 4);
      CHECK(angle_bin(-1.5, -1.5, k) == nt / 4);
      CHECK(angle_bin(-1.5, 1.5, k) == 3 * nt / 4);
      CHECK(angle_bin(1.5, -1.5, k) == 3 * nt / 4);
      // Just off the diagonals and the y axis, on either side.
      const double e = 1e-9;
      CHECK(angle_bin(1.5, 1.5 - e, k) == nt / 4 - 1);
      CHECK(angle_bin(1.5 - e, 1.5, k) == nt / 4);
      CHECK(angle_bin(-1.5, 1.5 - e, k) == 3 * nt / 4);
      CHECK(angle_bin(-1.5 + e, 1.5, k) == 3 * nt / 4 - 1);
      CHECK(angle_bin(e, 1.0, k) == nt / 2 - 1);
      CHECK(angle_bin(-e, 1.0, k) == nt / 2);
    }
  }
}

TEST_CASE("cell-list direct equals the O(N^2) reference at offsets near 0, Lx/2 and Lx", "[corr][direct]") {
  const double Lx = 31.0, Ly = 24.0;
  const double offsets[] = {0.0,       1e-9,      0.5 * Lx - 1e-9, 0.5 * Lx, 0.5 * Lx + 1e-7,
                            0.37 * Lx, Lx - 1e-9, Lx * (1 - 1e-16)};
  for (double off : offsets) {
    const auto f = random_frame(700, Lx, Ly, off, 17 + static_cast<std::uint64_t>(off * 1000));
    const double lim = f.box.max_unique_separation();
    for (double lmax : {2.5, 0.5 * lim, lim}) {
      for (int nt : {1, 7, 16}) {  // no angle, counted boundaries, the octant rule
        const auto b = CorrelationBinning::make(lmax, 0.1, nt);
        FrameHistogram ref, got1, got2;
        brute_force_histogram(f, b, ref);
        DirectCorrelator d1(b, 1), d2(b, 2);
        d1.compute(f, got1);
        d2.compute(f, got2);
        INFO("offset " << off << " lmax " << b.l_max() << " ntheta " << nt << " cells " << d1.last_stats().cells_x
                       << "x" << d1.last_stats().cells_y << " stencil " << d1.last_stats().stencil_x << ","
                       << d1.last_stats().stencil_y);
        REQUIRE(total(ref.pair_count) > 1000);  // the comparison has content
        require_same(got1, ref, ref);
        require_same(got2, ref, ref);
        CHECK(d1.last_stats().in_range == static_cast<std::uint64_t>(total(ref.pair_count)));
      }
    }
  }
}

TEST_CASE("direct: tiny boxes whose stencil wraps around, and a wide box", "[corr][direct]") {
  for (auto [Lx, Ly, n] : {std::tuple{4.0, 4.0, 60}, std::tuple{3.0, 9.0, 80}, std::tuple{12.0, 2.5, 90}}) {
    for (double off : {0.0, 0.3 * Lx, 0.5 * Lx, 0.9 * Lx}) {
      const auto f = random_frame(static_cast<std::size_t>(n), Lx, Ly, off, 99);
      const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.05, 5);
      FrameHistogram ref, got;
      brute_force_histogram(f, b, ref);
      DirectCorrelator d(b, 2);
      d.compute(f, got);
      INFO("box " << Lx << "x" << Ly << " offset " << off);
      require_same(got, ref, ref);
    }
  }
}

TEST_CASE("direct rejects l_max beyond the box limit with one clear message", "[corr][direct]") {
  const auto f = random_frame(50, 10.0, 10.0, 5.0, 3);
  const double lim = f.box.max_unique_separation();
  const auto b = CorrelationBinning::make(lim * 1.01, lim / 100, 1);
  DirectCorrelator d(b, 1);
  FrameHistogram h;
  REQUIRE_THROWS_WITH(d.compute(f, h), Catch::Contains("exceeds the largest separation"));
}

TEST_CASE("direct is invariant under re-wrapping, offset representation, translation and relabelling",
          "[corr][direct]") {
  const double Lx = 20.0, Ly = 17.0, off = 13.0;
  const auto f = random_frame(500, Lx, Ly, off, 5);
  const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.1, 6);
  DirectCorrelator d(b, 2);
  FrameHistogram ref;
  d.compute(f, ref);
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<int> k(-3, 3);

  SECTION("grains moved by random lattice vectors of h (not wrapped)") {
    auto g = f;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const int a = k(rng), c = k(rng);
      g.x[i] += a * Lx + c * off;
      g.y[i] += c * Ly;
    }
    FrameHistogram got;
    d.compute(g, got);
    require_same(got, ref, ref);
  }
  SECTION("offset written as offset - Lx, positions re-wrapped by box.wrap") {
    auto g = f;
    g.box.offset = off - Lx;
    for (std::size_t i = 0; i < g.size(); ++i) {
      g.y[i] += 0.5 * Ly;  // push half the grains across the top, then wrap them back
      g.x[i] += 0.5 * off;
      g.box.wrap(g.x[i], g.y[i]);
    }
    // The same physical configuration shifted by (off/2, Ly/2): identical separations.
    FrameHistogram got;
    d.compute(g, got);
    require_same(got, ref, ref);
  }
  SECTION("a translation of every grain") {
    auto g = f;
    for (std::size_t i = 0; i < g.size(); ++i) {
      g.x[i] += 3.7;
      g.y[i] -= 11.2;
      g.box.wrap(g.x[i], g.y[i]);
    }
    FrameHistogram got;
    d.compute(g, got);
    require_same(got, ref, ref);
  }
  SECTION("relabelling the grains") {
    std::vector<std::size_t> perm(f.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    auto g = f;
    for (std::size_t i = 0; i < f.size(); ++i) {
      g.x[i] = f.x[perm[i]];
      g.y[i] = f.y[perm[i]];
      g.fx[i] = f.fx[perm[i]];
      g.fy[i] = f.fy[perm[i]];
    }
    FrameHistogram got;
    d.compute(g, got);
    require_same(got, ref, ref);
  }
}

TEST_CASE("equal and opposite pairs at distance d: C concentrated at d with weight -1/2, xi = d", "[corr][direct]") {
  // 12 × 12 pairs on a lattice of spacing 8 (jitter ±0.5): distinct pairs are ≥ 8 − 1 − d apart,
  // so with ℓ_max = 3 only the partners are within range and the answer is exact.
  const double d = 1.25;  // the centre of bin 12 for dℓ = 0.1
  for (double phi : {-1.0, 0.3, 2.5}) {
    const auto f = isolated_pairs(12, 8.0, d, 3.1, phi, 0.5, 21);
    const auto b = CorrelationBinning::make(3.0, 0.1, 8);
    DirectCorrelator dc(b, 2);
    CorrelationAccumulator acc(b);
    FrameHistogram h;
    dc.compute(f, h);
    acc.add(h);
    const auto r = acc.finish();
    const int il = static_cast<int>(d / b.dl);
    double integral = 0.0;  // ∫ C d²ℓ over the plane = Σ_bins C·A_bin
    for (int k = 0; k < b.n_l; ++k) {
      integral += r.C.value[static_cast<std::size_t>(k)] * b.annulus_area(k);
      if (k != il) CHECK(r.C.value[static_cast<std::size_t>(k)] == 0.0);
    }
    CHECK(integral == Approx(-0.5).epsilon(1e-12));
    CHECK(r.pair_count.value[static_cast<std::size_t>(il)] == 144.0);
    // Per pair: F^i·F^j = −|F|² and ⟨F·F⟩ = |F|² averaged: −⟨|F|²⟩/⟨|F|²⟩ = −1 exactly.
    CHECK(r.C_pair.value[static_cast<std::size_t>(il)] == Approx(-1.0).epsilon(1e-12));
    CHECK(integral_ratio(b, r.C.value, b.n_l) == Approx(d).epsilon(1e-12));
    if (phi >= 0) {  // all pairs along φ: only the θ bin of φ is populated
      const int it = static_cast<int>(phi / (std::numbers::pi / 8));
      for (int t = 0; t < 8; ++t) {
        const double c = r.C_theta.value[b.index(il, t)];
        if (t == it) {
          CHECK(c * b.bin_area(il) == Approx(-0.5).epsilon(1e-12));
        } else {
          CHECK(c == 0.0);
        }
      }
    }
  }
}

TEST_CASE("grains without a contact never contribute", "[corr][direct]") {
  const auto f = random_frame(400, 18.0, 18.0, 2.0, 31);
  std::vector<double> pos, force;
  for (std::size_t i = 0; i < f.size(); ++i) {
    pos.push_back(f.x[i]);
    pos.push_back(f.y[i]);
    // Grains with odd index get no contact and an enormous force: any leak would show.
    const double scale = i % 2 ? 1e6 : 1.0;
    force.push_back(scale * f.fx[i]);
    force.push_back(scale * f.fy[i]);
  }
  std::vector<std::int32_t> pairs;
  for (std::int32_t i = 0; i + 2 < static_cast<std::int32_t>(f.size()); i += 4) {
    pairs.push_back(i);
    pairs.push_back(i + 2);
  }
  const auto ff = make_force_frame(f.box, pos, force, pairs);
  REQUIRE(ff.size() == 200);
  auto even = f;
  even.x.clear(), even.y.clear(), even.fx.clear(), even.fy.clear();
  for (std::size_t i = 0; i < f.size(); i += 2) {
    even.x.push_back(f.x[i]);
    even.y.push_back(f.y[i]);
    even.fx.push_back(f.fx[i]);
    even.fy.push_back(f.fy[i]);
  }
  const auto b = CorrelationBinning::make(8.0, 0.2, 3);
  DirectCorrelator d(b, 2);
  FrameHistogram h1, h2;
  d.compute(ff, h1);
  d.compute(even, h2);
  require_same(h1, h2, h2);
  CHECK(h1.grains == 200.0);
  REQUIRE_THROWS_WITH(make_force_frame(f.box, pos, force, {0, 400}), Catch::Contains("outside"));
}

TEST_CASE("independent random forces give C = 0 within the reported errors, correlated ones do not", "[corr][direct]") {
  const auto b = CorrelationBinning::make(6.0, 0.25, 4);
  DirectCorrelator d(b, 2);
  auto run = [&](double common) {
    CorrelationAccumulator acc(b);
    FrameHistogram h;
    std::mt19937_64 rng(77);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int t = 0; t < 60; ++t) {
      auto f = random_frame(600, 25.0, 25.0, std::fmod(0.7 * t, 25.0), 1000 + static_cast<std::uint64_t>(t));
      // An optional component shared by all grains of the frame correlates every pair.
      const double cx = common * g(rng), cy = common * g(rng);
      for (std::size_t i = 0; i < f.size(); ++i) {
        f.fx[i] += cx;
        f.fy[i] += cy;
      }
      d.compute(f, h);
      acc.add(h);
    }
    return acc.finish();
  };
  auto chi2 = [](const Estimate& e) {
    double s = 0.0;
    for (std::size_t k = 0; k < e.value.size(); ++k) s += (e.value[k] / e.error[k]) * (e.value[k] / e.error[k]);
    return s / static_cast<double>(e.value.size());
  };
  const auto r = run(0.0);
  REQUIRE(r.blocks.n_blocks >= 20);
  // 24 isotropic and 96 anisotropic bins; with ~30-60 jackknife blocks the per-bin z = C/σ is
  // nearly standard normal: χ²/dof of 24 (96) values has sd ≈ 0.29 (0.14), so [0.4, 1.9]
  // ([0.55, 1.6]) is a > 3σ band. The same bound fails for correlated forces (next check).
  CHECK(chi2(r.C) > 0.4);
  CHECK(chi2(r.C) < 1.9);
  CHECK(chi2(r.C_theta) > 0.55);
  CHECK(chi2(r.C_theta) < 1.6);
  CHECK(chi2(r.C_pair) < 1.9);
  const auto rc = run(0.3);  // a shared component of 0.3: C_pair ≈ 0.09/1.09 ≈ 0.08 in every bin
  CHECK(chi2(rc.C) > 5.0);
  CHECK(rc.C_pair.value[10] == Approx(0.09 / 1.09).margin(0.05));
  // Block samples: frame-weighted means of the block means are the estimates (C is a mean over
  // frames), isotropic and per (ℓ,θ) bin; shapes n_blocks × n_l (× nθ).
  const std::size_t G = r.block_frames.size(), nl = 24, nt = 4;
  REQUIRE(r.block_C.size() == G * nl);
  REQUIRE(r.block_C_theta.size() == G * nl * nt);
  REQUIRE(r.block_C_pair_theta.size() == G * nl * nt);
  double F = 0.0;
  for (double w : r.block_frames) F += w;
  for (std::size_t k = 0; k < nl * nt; k += 7) {
    double m = 0.0;
    for (std::size_t g = 0; g < G; ++g) m += r.block_frames[g] * r.block_C_theta[g * nl * nt + k];
    CHECK(m / F == Approx(r.C_theta.value[k]).epsilon(1e-12).margin(1e-15));
  }
  for (std::size_t il = 0; il < nl; il += 5) {
    double m = 0.0;
    for (std::size_t g = 0; g < G; ++g) m += r.block_frames[g] * r.block_C[g * nl + il];
    CHECK(m / F == Approx(r.C.value[il]).epsilon(1e-12).margin(1e-15));
  }
}

TEST_CASE("forces_from_contacts: equal and opposite, normal and tangential parts", "[corr]") {
  // One contact 0→2 along n = (0.6, 0.8), f_n = 2, f_t = 1 along t = (−0.8, 0.6); one 1→2 along x.
  const auto F = forces_from_contacts(3, {0, 2, 1, 2}, {0.6, 0.8, 1.0, 0.0}, {2.0, 0.5}, {1.0, 0.0});
  CHECK(F[4] == Approx(2 * 0.6 - 0.8 + 0.5));
  CHECK(F[5] == Approx(2 * 0.8 + 0.6));
  CHECK(F[0] == Approx(-(2 * 0.6 - 0.8)));
  CHECK(F[1] == Approx(-(2 * 0.8 + 0.6)));
  CHECK(F[2] == Approx(-0.5));
  CHECK(F[3] == Approx(0.0).margin(1e-15));
  CHECK(max_relative_force_deviation(F, F) == 0.0);
  CHECK(max_relative_force_deviation({1, 0}, {0, 0}) == Approx(1.0));
}
