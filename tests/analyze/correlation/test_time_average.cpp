// The two time averages of C and C_pair (corr --time-average per-frame|pooled): brute force on
// frames of very different force magnitudes, their equality when every frame has the same force
// scale, the block weights that re-average the stored block rows to C exactly, and the same
// accumulator behind every correlator (direct, fft, hybrid).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "grancorr/analyze/correlation/correlator.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "test_corr_support.hpp"

using namespace grancorr;
using namespace grancorr::analyze;
using grancorr::test::random_frame;

namespace {

// Brute force over the unordered pairs of one frame: per (ℓ,θ) bin the pair sum and count, and
// Σ F·F, as Eq. 2 defines them (minimum image, θ folded into [0, π)).
struct Brute {
  std::vector<double> sum, count;
  double norm = 0.0, grains = 0.0;
};

Brute brute(const ForceFrame& f, const CorrelationBinning& b) {
  Brute r;
  r.sum.assign(b.bins(), 0.0);
  r.count.assign(b.bins(), 0.0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    r.norm += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
    for (std::size_t j = i + 1; j < f.size(); ++j) {
      const auto d = f.box.minimum_image(f.x[j] - f.x[i], f.y[j] - f.y[i]);
      const double l = std::hypot(d.x, d.y);
      if (l >= b.l_max()) continue;
      double th = std::atan2(d.y, d.x);
      if (th < 0) th += std::numbers::pi;
      if (th >= std::numbers::pi) th -= std::numbers::pi;
      const int il = static_cast<int>(l / b.dl);
      const int it = std::min(b.n_theta - 1, static_cast<int>(th / (std::numbers::pi / b.n_theta)));
      const std::size_t k = b.index(il, it);
      r.sum[k] += f.fx[i] * f.fx[j] + f.fy[i] * f.fy[j];
      r.count[k] += 1.0;
    }
  }
  r.grains = static_cast<double>(f.size());
  return r;
}

ForceFrame scaled(ForceFrame f, double s) {
  for (auto& v : f.fx) v *= s;
  for (auto& v : f.fy) v *= s;
  return f;
}

// The isotropic C and C_pair of both time averages from brute-force frames, as
// docs/analyses/corr.md defines them.
struct Expected {
  std::vector<double> C_frame, C_pool, Cp_frame, Cp_pool;
};

Expected expected(const std::vector<Brute>& frames, const CorrelationBinning& b) {
  Expected e;
  const std::size_t nl = static_cast<std::size_t>(b.n_l), nt = static_cast<std::size_t>(b.n_theta);
  double N = 0, g = 0;
  for (const auto& f : frames) {
    N += f.norm;
    g += f.grains;
  }
  for (std::size_t il = 0; il < nl; ++il) {
    double cf = 0, S = 0, n = 0, q = 0;
    for (const auto& f : frames) {
      double s = 0, c = 0;
      for (std::size_t it = 0; it < nt; ++it) {
        s += f.sum[il * nt + it];
        c += f.count[il * nt + it];
      }
      cf += s / (b.annulus_area(static_cast<int>(il)) * f.norm);
      S += s;
      n += c;
      q += s / (f.norm / f.grains);
    }
    e.C_frame.push_back(cf / static_cast<double>(frames.size()));
    e.C_pool.push_back(S / (b.annulus_area(static_cast<int>(il)) * N));
    e.Cp_frame.push_back(n > 0 ? q / n : std::numeric_limits<double>::quiet_NaN());
    e.Cp_pool.push_back(n > 0 ? (S / n) / (N / g) : std::numeric_limits<double>::quiet_NaN());
  }
  return e;
}

// Relative agreement of two curves over the bins where the expected one is finite and nonzero.
void check_close(const std::vector<double>& got, const std::vector<double>& want, double tol) {
  REQUIRE(got.size() == want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    if (!std::isfinite(want[k])) {
      CHECK(std::isnan(got[k]));
      continue;
    }
    INFO("bin " << k);
    CHECK(got[k] == Approx(want[k]).epsilon(tol).margin(1e-300));
  }
}

}  // namespace

TEST_CASE("time average: three frames of very different force scales, both definitions by brute force",
          "[corr][time-average]") {
  // Three configurations with forces scaled by 1, 30 and 0.05: per-frame weighs them equally,
  // pooled by their Σ F·F (the 30× frame dominates). Direct pair sums are exact sums in another
  // order: 1e-12 relative allows the rounding of ~10^3 terms.
  const auto b = CorrelationBinning::make(4.0, 0.25, 4);
  const std::vector<ForceFrame> frames{scaled(random_frame(60, 12, 12, 0.0, 1), 1.0),
                                       scaled(random_frame(40, 12, 12, 3.0, 2), 30.0),
                                       scaled(random_frame(80, 12, 12, 7.5, 3), 0.05)};
  std::vector<Brute> bf;
  for (const auto& f : frames) bf.push_back(brute(f, b));
  const Expected e = expected(bf, b);
  DirectCorrelator dc(b, 2);
  CorrelationAccumulator acc(b);
  FrameHistogram h;
  for (const auto& f : frames) {
    dc.compute(f, h);
    acc.add(h);
  }
  const auto rf = acc.finish(TimeAverage::per_frame), rp = acc.finish(TimeAverage::pooled);
  CHECK(rf.time_average == TimeAverage::per_frame);
  CHECK(rp.time_average == TimeAverage::pooled);
  check_close(rf.C.value, e.C_frame, 1e-12);
  check_close(rp.C.value, e.C_pool, 1e-12);
  check_close(rf.C_pair.value, e.Cp_frame, 1e-12);
  check_close(rp.C_pair.value, e.Cp_pool, 1e-12);
  // The two really differ here (else the test could not tell them apart): by far more than rounding.
  double diff = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < e.C_frame.size(); ++k) {
    diff = std::max(diff, std::abs(e.C_frame[k] - e.C_pool[k]));
    scale = std::max(scale, std::abs(e.C_frame[k]));
  }
  CHECK(diff > 0.1 * scale);
  // The (ℓ,θ) estimates follow the same definitions: pooled C_theta = Σ S / (A_bin Σ N).
  double N = 0;
  for (const auto& f : bf) N += f.norm;
  for (int il = 0; il < b.n_l; ++il)
    for (int it = 0; it < b.n_theta; ++it) {
      const std::size_t k = b.index(il, it);
      double S = 0, cf = 0;
      for (const auto& f : bf) {
        S += f.sum[k];
        cf += f.sum[k] / (b.bin_area(il) * f.norm);
      }
      CHECK(rp.C_theta.value[k] == Approx(S / (b.bin_area(il) * N)).epsilon(1e-12).margin(1e-300));
      CHECK(rf.C_theta.value[k] == Approx(cf / 3.0).epsilon(1e-12).margin(1e-300));
    }
  // Per-frame C is blind to a frame's force scale, pooled is not: rescaling frame 2 by 1/30
  // leaves per-frame C unchanged (to rounding) and changes pooled C.
  CorrelationAccumulator acc2(b);
  for (std::size_t t = 0; t < frames.size(); ++t) {
    dc.compute(t == 1 ? scaled(frames[t], 1.0 / 30.0) : frames[t], h);
    acc2.add(h);
  }
  check_close(acc2.finish(TimeAverage::per_frame).C.value, e.C_frame, 1e-12);
  CHECK_FALSE(acc2.finish(TimeAverage::pooled).C.value[3] == Approx(e.C_pool[3]).epsilon(1e-3));
}

TEST_CASE("time average: pooled equals per-frame when every frame has the same force scale", "[corr][time-average]") {
  // Every frame rescaled to Σ F·F = 50 with 50 grains: then ⟨F·F⟩_t = 1 too, and the two
  // definitions of C and of C_pair coincide identically (1e-12: rounding only).
  const auto b = CorrelationBinning::make(5.0, 0.2, 2);
  DirectCorrelator dc(b, 1);
  CorrelationAccumulator acc(b);
  FrameHistogram h;
  for (std::uint64_t t = 0; t < 12; ++t) {
    auto f = random_frame(50, 14, 14, 0.7 * static_cast<double>(t), 100 + t);
    double n = 0;
    for (std::size_t i = 0; i < f.size(); ++i) n += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
    dc.compute(scaled(f, std::sqrt(50.0 / n)), h);
    acc.add(h);
  }
  const auto rf = acc.finish(TimeAverage::per_frame), rp = acc.finish(TimeAverage::pooled);
  check_close(rp.C.value, rf.C.value, 1e-12);
  check_close(rp.C_theta.value, rf.C_theta.value, 1e-12);
  check_close(rp.C_pair.value, rf.C_pair.value, 1e-12);
  check_close(rp.C_pair_theta.value, rf.C_pair_theta.value, 1e-12);
}

TEST_CASE("time average: the block rows re-averaged with block_weight give C exactly", "[corr][time-average]") {
  // 64 frames with force scales spread over two decades; 8 blocks at most, so several blocks.
  // The weighted mean of the block rows is what the bootstrap of xi and aniso re-averages: for
  // both definitions it must be C itself (1e-12: rounding of the sums).
  const auto b = CorrelationBinning::make(4.0, 0.25, 3);
  DirectCorrelator dc(b, 1);
  CorrelationAccumulator acc(b, 8);
  FrameHistogram h;
  for (std::uint64_t t = 0; t < 64; ++t) {
    const double s = std::pow(10.0, std::sin(0.37 * static_cast<double>(t)));
    dc.compute(scaled(random_frame(40, 12, 12, 0.3 * static_cast<double>(t), 500 + t), s), h);
    acc.add(h);
  }
  for (TimeAverage ta : {TimeAverage::per_frame, TimeAverage::pooled}) {
    const auto r = acc.finish(ta);
    const std::size_t G = r.block_weight.size(), nl = static_cast<std::size_t>(b.n_l), nb = b.bins();
    REQUIRE(G >= 4);
    REQUIRE(r.block_frames.size() == G);
    double W = 0;
    for (double w : r.block_weight) W += w;
    for (std::size_t il = 0; il < nl; ++il) {
      double m = 0;
      for (std::size_t g = 0; g < G; ++g) m += r.block_weight[g] * r.block_C[g * nl + il];
      CHECK(m / W == Approx(r.C.value[il]).epsilon(1e-12).margin(1e-300));
    }
    for (std::size_t k = 0; k < nb; ++k) {
      double m = 0;
      for (std::size_t g = 0; g < G; ++g) m += r.block_weight[g] * r.block_C_theta[g * nb + k];
      CHECK(m / W == Approx(r.C_theta.value[k]).epsilon(1e-12).margin(1e-300));
    }
    if (ta == TimeAverage::per_frame) CHECK(r.block_weight == r.block_frames);
  }
}

TEST_CASE("time average: every correlator feeds the same accumulator (direct, fft, hybrid)", "[corr][time-average]") {
  // Whatever the method, C pooled = Σ_t pair sums / (A Σ_t Σ F·F) of that method's own
  // histograms, and per-frame the mean of their ratios: checked against the histograms for
  // each method (1e-12, rounding). Between methods they differ only by the FFT's gridding.
  const auto b = CorrelationBinning::make(4.0, 0.25, 1);
  const formats::LeesEdwardsBox box{16, 16, 0};
  FftOptions fft;
  fft.grid = 128;
  for (CorrelationMethod m : {CorrelationMethod::direct, CorrelationMethod::fft, CorrelationMethod::hybrid}) {
    INFO(method_name(m));
    auto c = make_correlator(m, b, fft, 2.0, 1, box);
    CorrelationAccumulator acc(b);
    FrameHistogram h;
    FrameStructureFactor sk;
    std::vector<double> S(b.bins(), 0.0), cf(b.bins(), 0.0);
    double N = 0;
    const int T = 3;
    for (int t = 0; t < T; ++t) {
      const double s = t == 1 ? 20.0 : 1.0;
      c->compute(scaled(random_frame(70, 16, 16, 0.0, 900 + static_cast<std::uint64_t>(t)), s), h, sk);
      acc.add(h);
      N += h.norm;
      for (int il = 0; il < b.n_l; ++il) {
        S[static_cast<std::size_t>(il)] += h.pair_sum[static_cast<std::size_t>(il)];
        cf[static_cast<std::size_t>(il)] +=
            h.pair_sum[static_cast<std::size_t>(il)] / (b.annulus_area(il) * h.norm) / T;
      }
    }
    const auto rp = acc.finish(TimeAverage::pooled), rf = acc.finish(TimeAverage::per_frame);
    for (int il = 0; il < b.n_l; ++il) {
      const auto k = static_cast<std::size_t>(il);
      if (!std::isfinite(rp.C.value[k])) continue;  // a bin no grid lag reaches (FORMAT.md)
      CHECK(rp.C.value[k] == Approx(S[k] / (b.annulus_area(il) * N)).epsilon(1e-12).margin(1e-300));
      CHECK(rf.C.value[k] == Approx(cf[k]).epsilon(1e-12).margin(1e-300));
    }
  }
}

TEST_CASE("time average: names", "[corr][time-average]") {
  CHECK(parse_time_average("per-frame") == TimeAverage::per_frame);
  CHECK(parse_time_average("pooled") == TimeAverage::pooled);
  CHECK(std::string(time_average_name(TimeAverage::pooled)) == "pooled");
  CHECK(std::string(time_average_name(TimeAverage::per_frame)) == "per-frame");
  CHECK_THROWS_AS(parse_time_average("pooled "), std::invalid_argument);
}
