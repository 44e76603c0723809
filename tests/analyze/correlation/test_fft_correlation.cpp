// FFT method: exact self-pair removal, exact lag sums on grid nodes, agreement with the direct
// method per assignment scheme, and the structure factor.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "grancorr/analyze/correlation/correlation_method.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr::analyze;

namespace {
double rel_l2(const std::vector<double>& a, const std::vector<double>& ref) {
  double e = 0.0, n = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    e += (a[k] - ref[k]) * (a[k] - ref[k]);
    n += ref[k] * ref[k];
  }
  return std::sqrt(e / n);
}
CorrelationResult one(const CorrelationBinning& b, const FrameHistogram& h) {
  CorrelationAccumulator a(b);
  a.add(h);
  return a.finish();
}
}  // namespace

TEST_CASE("fft: self pairs are removed exactly for every scheme, interlaced or not", "[corr][fft]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  const auto b = CorrelationBinning::make(9.0, 0.3, 4);
  for (int p = 1; p <= 4; ++p)
    for (bool il : {false, true})
      for (bool comp : {false, true}) {
        FftOptions o;
        o.grid = 64;
        o.assignment = static_cast<Assignment>(p);
        o.interlace = il;
        o.compensate = comp;
        FftCorrelator fc(b, o);
        ForceFrame f;
        f.box = {20.0, 20.0, 7.3};
        f.x = {u(rng)};
        f.y = {u(rng)};
        f.fx = {1.7};
        f.fy = {-0.4};
        FrameHistogram h;
        fc.compute(f, h);
        // A lone grain has no pair: what is left is FFT rounding (~1e-16 × M² terms) amplified by
        // the compensation (≤ 1/sinc^{2p}(π/2)² ≈ 6·10³ for PCS at the corner): 1e-9 of |F|².
        double worst = 0.0;
        for (std::size_t k = 0; k < b.bins(); ++k)
          worst = std::max({worst, std::fabs(h.pair_sum[k]), std::fabs(h.pair_count[k])});
        INFO(assignment_name(o.assignment) << " interlace " << il << " compensate " << comp);
        CHECK(worst < 1e-9 * 3.05);
      }
}

TEST_CASE("fft: grains on grid nodes, NGP/CIC without compensation, equal the direct lag sums", "[corr][fft]") {
  // On a node the NGP and CIC windows are a single node, so the grid autocorrelation is exactly
  // the ordered-pair sum per lag. Then (FFT bin value) × (lags × cell area)/(bin area) must be the
  // direct pair sum to FFT rounding. dℓ = 0.1234 keeps bin edges off the lattice of separations.
  const int M = 64;
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> g(0, M - 1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double off : {0.0, 6.0, 11.9}) {
    ForceFrame f;
    f.box = {24.0, 20.0, off};
    const double D = off >= 12.0 ? off - 24.0 : off;
    for (int i = 0; i < 300; ++i) {
      const double s1 = g(rng) / double(M), s2 = g(rng) / double(M);
      double x = 24.0 * s1 + D * s2, y = 20.0 * s2;
      f.box.wrap(x, y);
      f.x.push_back(x);
      f.y.push_back(y);
      f.fx.push_back(n(rng));
      f.fy.push_back(n(rng));
    }
    const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.1234, 3);
    FrameHistogram hd;
    brute_force_histogram(f, b, hd);
    for (auto a : {Assignment::ngp, Assignment::cic}) {
      FftOptions o;
      o.grid = M;
      o.assignment = a;
      o.compensate = false;
      FftCorrelator fc(b, o);
      FrameHistogram hf;
      fc.compute(f, hf);
      const double cell = f.box.area() / (M * M);
      std::size_t bad = 0, compared = 0;
      for (int il = 0; il < b.n_l; ++il)
        for (int it = 0; it < b.n_theta; ++it) {
          const std::size_t k = b.index(il, it);
          const double lags = fc.lag_counts()[k];
          if (lags == 0) {
            CHECK(hd.pair_count[k] == 0.0);  // no lag in the bin: no pair can be there either
            continue;
          }
          const double back = lags * cell / b.bin_area(il);
          ++compared;
          if (std::fabs(hf.pair_sum[k] * back - hd.pair_sum[k]) > 1e-9 * (1 + hd.pair_count[k])) ++bad;
          if (std::fabs(hf.pair_count[k] * back - hd.pair_count[k]) > 1e-9 * (1 + hd.pair_count[k])) ++bad;
        }
      INFO("offset " << off << " " << assignment_name(a));
      CHECK(compared > 100);
      CHECK(bad == 0);
    }
  }
}

TEST_CASE("fft agrees with direct within the documented tolerance per scheme", "[corr][fft]") {
  // A smooth correlated force field (Gaussian-smoothed noise, width 1.5) on 4000 uniform grains in
  // a 60 × 60 box at Δ = 0.37 Lx, ℓ up to the box limit in bins of 0.5. Measured relative L2
  // errors of the isotropic C against direct (this seed): M = 256 compensated 0.7–1.4 %,
  // M = 64 5.2–7.5 %. Tolerance: 2 % at M = 256 for every scheme, with and without interlacing,
  // and the error at M = 256 below 0.5 × the error at M = 64 (the method converges).
  // (M = 128: 1.7–7.8 %, see below.)
  const auto f = grancorr::test::smooth_field_frame(4000, 60.0, 0.37 * 60.0, 1.5, 5);
  const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.5, 1);
  DirectCorrelator d(b, 2);
  FrameHistogram hd;
  d.compute(f, hd);
  const auto rd = one(b, hd);
  double err[5][2][3];
  for (int p = 1; p <= 4; ++p)
    for (int il = 0; il < 2; ++il) {
      int k = 0;
      for (int M : {64, 128, 256}) {
        FftOptions o;
        o.grid = M;
        o.assignment = static_cast<Assignment>(p);
        o.interlace = il;
        FftCorrelator fc(b, o);
        FrameHistogram hf;
        fc.compute(f, hf);
        const auto rf = one(b, hf);
        err[p][il][k++] = rel_l2(rf.C.value, rd.C.value);
        if (M == 256) CHECK(rel_l2(rf.C_pair.value, rd.C_pair.value) < 0.02);
      }
      INFO(assignment_name(static_cast<Assignment>(p)) << " interlace " << il << " err64 " << err[p][il][0]
                                                       << " err128 " << err[p][il][1] << " err256 " << err[p][il][2]);
      CHECK(err[p][il][2] < 0.02);
      CHECK(err[p][il][2] < 0.5 * err[p][il][0]);
    }
  // Interlacing cancels the odd aliasing images: at M = 128 (measured: NGP 7.8 → 1.9 %, CIC
  // 2.9 → 1.7 %, TSC 2.4 → 1.7 %, PCS 2.2 → 1.7 %) it must beat the single grid by 10 %. With
  // the phase of the shifted grid reversed it makes things worse (4.4 %), and this fails.
  for (int p = 1; p <= 4; ++p) {
    INFO(assignment_name(static_cast<Assignment>(p))
         << " M=128 single " << err[p][0][1] << " interlaced " << err[p][1][1]);
    CHECK(err[p][1][1] < 0.9 * err[p][0][1]);
  }
}

TEST_CASE("fft structure factor: 1 - J0(kd) for isolated opposite pairs, S(0) = 0", "[corr][fft]") {
  // S(k) = |Σ_i F^i e^{−ik·r_i}|²/Σ|F|². Each isolated pair gives 2|F|²(1 − cos k·d); averaged
  // over random orientations 1 − J0(kd); cross terms between the 400 pairs average out (each
  // |k| bin of the 20 × 20 pair lattice has ≥ 6 modes; scatter ≲ 1/sqrt(400·6/...)): ±0.2.
  const double d = 1.1;
  const auto f = grancorr::test::isolated_pairs(20, 4.0, d, 13.0, -1.0, 0.8, 12);
  const auto b = CorrelationBinning::make(1.5, 0.1, 1);
  FftOptions o;
  o.grid = 256;
  o.assignment = Assignment::pcs;
  o.interlace = true;
  FftCorrelator fc(b, o);
  const auto skb = fc.sk_binning(f.box);
  fc.set_sk_binning(skb);
  FrameHistogram h;
  FrameStructureFactor sk;
  fc.compute(f, h, &sk);
  StructureFactorAccumulator acc(skb);
  acc.add(sk);
  const auto r = acc.finish(1.0);
  CHECK(r.S[0] == Approx(0.0).margin(1e-9));  // Σ_i F^i = 0
  int checked = 0;
  double mean_dev = 0.0;
  for (int j = 1; j < skb.n_k; ++j) {
    const double k = j * skb.dk;
    if (k > 6.0 || r.modes[static_cast<std::size_t>(j)] < 6) continue;
    const double expect = 1.0 - std::cyl_bessel_j(0.0, k * d);
    mean_dev += r.S[static_cast<std::size_t>(j)] - expect;
    CHECK(r.S[static_cast<std::size_t>(j)] == Approx(expect).margin(0.35));
    ++checked;
  }
  CHECK(checked > 50);
  CHECK(std::fabs(mean_dev / checked) < 0.05);  // no bias: mean deviation over ~70 bins
}

TEST_CASE("fft is invariant under re-wrapping, the offset representation and relabelling", "[corr][fft]") {
  const auto f = grancorr::test::random_frame(800, 30.0, 25.0, 19.0, 6);
  const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.4, 3);
  FftOptions o;
  o.grid = 128;
  o.assignment = Assignment::tsc;
  o.interlace = true;
  FftCorrelator fc(b, o);
  FrameHistogram ref, got;
  fc.compute(f, ref);
  auto g = f;
  g.box.offset = f.box.offset - f.box.Lx;  // the same lattice
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> k(-2, 2);
  for (std::size_t i = 0; i < g.size(); ++i) {  // random lattice vectors, then a relabelling
    const int a = k(rng), c = k(rng);
    g.x[i] += a * g.box.Lx + c * g.box.offset;
    g.y[i] += c * g.box.Ly;
  }
  std::vector<std::size_t> perm(g.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = (i * 7919) % perm.size();  // 7919 prime, 800 coprime
  auto h = g;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    h.x[i] = g.x[perm[i]];
    h.y[i] = g.y[perm[i]];
    h.fx[i] = g.fx[perm[i]];
    h.fy[i] = g.fy[perm[i]];
  }
  fc.compute(h, got);
  // Fractional coordinates agree to ~1e-15 after the lattice shifts, so deposits agree to rounding:
  // bins agree to 1e-9 of the total |F·F| scale (sum over ~3·10⁵ pairs of O(1) terms).
  double scale = 0.0;
  for (double c : ref.pair_count) scale += c;
  for (std::size_t q = 0; q < b.bins(); ++q) {
    REQUIRE(got.pair_sum[q] == Approx(ref.pair_sum[q]).margin(1e-9 * scale));
    REQUIRE(got.pair_count[q] == Approx(ref.pair_count[q]).margin(1e-9 * scale));
  }
}

TEST_CASE("auto: the cost model picks direct for paper-sized states, fft for huge coarse ones, and says why",
          "[corr][fft]") {
  FftOptions o;
  const grancorr::formats::LeesEdwardsBox small{139.0, 139.0, 40.0}, huge{1400.0, 1400.0, 400.0};
  // 10⁴ grains, full range, dℓ = σ/20: the default grid (2048) costs more than ~0.05 s of pairs.
  auto c = choose_method(1e4, CorrelationBinning::make(small.max_unique_separation(), 0.07, 16), small, o, 0, 2);
  CHECK_FALSE(c.fft);
  CHECK(c.reason.find("direct is faster") != std::string::npos);
  // 10⁶ grains over the full range of a 1400² box with dℓ = 2: ~10¹² pairs against a 2048² grid.
  c = choose_method(1e6, CorrelationBinning::make(huge.max_unique_separation(), 2.0, 1), huge, o, 0, 2);
  CHECK(c.fft);
  CHECK(c.grid == 2048);
  CHECK(c.reason.find("fft is faster") != std::string::npos);
  // A requested grid coarser than dℓ is never chosen (its bins would hold no lag).
  c = choose_method(1e6, CorrelationBinning::make(huge.max_unique_separation(), 0.5, 1), huge, o, 256, 2);
  CHECK_FALSE(c.fft);
  CHECK(c.reason.find("exceeds dl") != std::string::npos);
}

TEST_CASE("fft: block means of S(k) over the correlation's blocks average back to S", "[corr][fft]") {
  // 60 frames of random grains in a sheared box whose offset advances (the mode map changes), with
  // four angle bins. The S(k) blocks must be the C blocks (same frames per block) and their
  // frame-weighted mean must be the stored S (S is linear in the frames: mean over frames of each
  // frame's mean over modes), to rounding.
  const auto b = CorrelationBinning::make(8.0, 0.4, 4);
  FftOptions o;
  o.grid = 64;
  o.threads = 1;
  FftCorrelator fc(b, o);
  const grancorr::formats::LeesEdwardsBox box0{24.0, 20.0, 3.0};
  const auto skb = fc.sk_binning(box0);
  fc.set_sk_binning(skb);
  CorrelationAccumulator acc(b);
  StructureFactorAccumulator sacc(skb);
  for (int t = 0; t < 60; ++t) {
    auto f = grancorr::test::random_frame(300, 24.0, 20.0, std::fmod(3.0 + 0.37 * t, 24.0),
                                          100 + static_cast<std::uint64_t>(t));
    FrameHistogram h;
    FrameStructureFactor sk;
    fc.compute(f, h, &sk);
    acc.add(h);
    sacc.add(sk);
  }
  const auto r = acc.finish();
  const auto s = sacc.finish(r.blocks.target_length);
  REQUIRE(s.block_frames == r.block_frames);
  const std::size_t G = s.block_frames.size(), nk = static_cast<std::size_t>(skb.n_k);
  REQUIRE(G >= 2);
  REQUIRE(s.block_S.size() == G * nk);
  double F = 0;
  for (double f : s.block_frames) F += f;
  CHECK(F == 60.0);
  int checked = 0;
  for (std::size_t ik = 0; ik < nk; ++ik) {
    if (std::isnan(s.S[ik])) continue;
    double m = 0;
    for (std::size_t g = 0; g < G; ++g) m += s.block_frames[g] * s.block_S[g * nk + ik];
    CHECK(m / F == Approx(s.S[ik]).epsilon(1e-12));
    ++checked;
  }
  CHECK(checked > 10);
  // And S_err is the block standard error of these block means (jackknife of a mean over groups).
  for (std::size_t ik = 1; ik < nk; ik += 7) {
    if (std::isnan(s.S[ik])) continue;
    std::vector<double> loo(G);  // leave-one-block-out means, weighted by frames
    double mean = 0, var = 0;
    for (std::size_t g = 0; g < G; ++g) {
      loo[g] = (s.S[ik] * F - s.block_frames[g] * s.block_S[g * nk + ik]) / (F - s.block_frames[g]);
      mean += loo[g] / static_cast<double>(G);
    }
    for (std::size_t g = 0; g < G; ++g) var += (loo[g] - mean) * (loo[g] - mean);
    var *= static_cast<double>(G - 1) / static_cast<double>(G);
    CHECK(s.S_err[ik] == Approx(std::sqrt(var)).epsilon(1e-9));
  }
}

TEST_CASE("fft: two threads give the one-thread histogram bit for bit, frame after frame", "[corr][fft][threads]") {
  // Every stage splits whole fields or whole rows of modes over the threads, and each mode's value
  // does not depend on which thread computed it: the histograms must agree exactly, also when
  // the kept threads are reused over several frames (with and without interlacing).
  const auto b = CorrelationBinning::make(8.0, 0.4, 4);
  for (bool interlace : {false, true}) {
    FftOptions o1;
    o1.grid = 64;
    o1.interlace = interlace;
    o1.threads = 1;
    FftOptions o2 = o1;
    o2.threads = 2;
    FftCorrelator one(b, o1), two(b, o2);
    for (int t = 0; t < 4; ++t) {
      const auto f = grancorr::test::random_frame(300, 24.0, 20.0, 3.0 + 2.1 * t, 7 + static_cast<std::uint64_t>(t));
      FrameHistogram h1, h2;
      one.compute(f, h1);
      two.compute(f, h2);
      REQUIRE(h1.pair_sum.size() == h2.pair_sum.size());
      CHECK(std::memcmp(h1.pair_sum.data(), h2.pair_sum.data(), h1.pair_sum.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(h1.pair_count.data(), h2.pair_count.data(), h1.pair_count.size() * sizeof(double)) == 0);
    }
  }
}

TEST_CASE("assignment and method names: the words of --assignment, --method and /corr", "[corr][fft]") {
  for (const char* name : {"ngp", "cic", "tsc", "pcs"})
    CHECK(std::string(assignment_name(parse_assignment(name))) == name);
  CHECK(parse_assignment("tsc") == Assignment::tsc);
  CHECK_THROWS_WITH(parse_assignment("TSC"), "--assignment 'TSC': expected ngp, cic, tsc or pcs");
  CHECK(std::string(method_name(CorrelationMethod::direct)) == "direct");
  CHECK(std::string(method_name(CorrelationMethod::fft)) == "fft");
  CHECK(std::string(method_name(CorrelationMethod::hybrid)) == "hybrid");
}
