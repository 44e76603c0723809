// Hybrid method: exact direct sums below the split, the FFT beyond; against direct on synthetic
// and simulated frames.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "grancorr/analyze/correlation/correlation_method.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/correlation/hybrid_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr::analyze;

namespace {
CorrelationResult accumulate(const CorrelationBinning& b, const std::vector<FrameHistogram>& hs) {
  CorrelationAccumulator a(b);
  for (const auto& h : hs) a.add(h);
  return a.finish();
}
}  // namespace

TEST_CASE("hybrid: direct bins below the split, the FFT's beyond, exactly", "[corr][hybrid]") {
  const auto f = grancorr::test::random_frame(1500, 40.0, 32.0, 11.0, 21);
  const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.2, 6);
  const double split = 4.1;  // not on a bin edge: rounded up to 4.2 = 21 bins
  REQUIRE(hybrid_split_bins(b, split) == 21);
  REQUIRE(hybrid_split_bins(b, 21 * 0.2) == 21);  // an edge computed in floating point stays that edge
  REQUIRE(hybrid_split_bins(b, 1e6) == b.n_l);
  FftOptions o;
  o.grid = hybrid_grid(b, f.box, split);
  o.threads = 2;
  HybridCorrelator hc(b, split, o, 2);
  REQUIRE(hc.split_bins() == 21);
  FrameHistogram hh, hf, hd;
  hc.compute(f, hh);
  FftCorrelator fc(b, o);
  fc.compute(f, hf);
  CorrelationBinning near = b;
  near.n_l = 21;
  DirectCorrelator d(near, 2);  // as the hybrid's: the same thread split, the same summation order
  d.compute(f, hd);
  const std::size_t ns = near.bins();
  std::size_t bad = 0;
  for (std::size_t k = 0; k < b.bins(); ++k) {
    if (k < ns) {
      // Exactly the direct histogram (same code, same summation order).
      if (hh.pair_count[k] != hd.pair_count[k] || hh.pair_sum[k] != hd.pair_sum[k]) ++bad;
    } else {
      if (hh.pair_count[k] != hf.pair_count[k] || hh.pair_sum[k] != hf.pair_sum[k]) ++bad;
      if (std::isnan(hh.pair_sum[k])) ++bad;  // hybrid_grid leaves no FFT bin without a lag
    }
  }
  CHECK(bad == 0);
  CHECK(hh.norm == hd.norm);
  CHECK(hh.grains == 1500.0);
  // The grid holds ≥ kLagsAtSplit lags per (ℓ,θ) bin at the split, on average.
  CHECK(f.box.area() / (double(o.grid) * o.grid) <= b.bin_area(21) / kLagsAtSplit);
}

TEST_CASE("hybrid agrees with direct on a smooth synthetic field within the documented tolerance", "[corr][hybrid]") {
  // The field of the fft tolerance test (Gaussian-smoothed noise of width a = 1.5 on 4000 grains,
  // 60 × 60, Δ = 0.37 Lx, full range, dℓ = 0.5). Split at 3a: the whole correlated range (C ~ e^{−ℓ²/4a²})
  // is direct; beyond it C is pair noise, which a coarse grid samples differently from the exact
  // sum. Measured (this seed), default grid (128): relative L2 error of C 0.51–0.54 % for CIC, TSC,
  // PCS and 1.2 % for NGP, against 2.2–7.8 % for the plain FFT on the same grid. Tolerance 1 %
  // (NGP 2 %); and the hybrid must beat the plain FFT on the same grid by at least 3× (the
  // small-ℓ error is gone).
  const auto f = grancorr::test::smooth_field_frame(4000, 60.0, 0.37 * 60.0, 1.5, 5);
  const auto b = CorrelationBinning::make(f.box.max_unique_separation(), 0.5, 1);
  DirectCorrelator d(b, 2);
  std::vector<FrameHistogram> hd(1);
  d.compute(f, hd[0]);
  const auto rd = accumulate(b, hd);
  const double split = 4.5;
  for (int p = 1; p <= 4; ++p) {
    FftOptions o;
    o.assignment = static_cast<Assignment>(p);
    o.grid = hybrid_grid(b, f.box, split);
    o.threads = 2;
    HybridCorrelator hc(b, split, o, 2);
    FftCorrelator fc(b, o);
    std::vector<FrameHistogram> hh(1), hf(1);
    hc.compute(f, hh[0]);
    fc.compute(f, hf[0]);
    const auto rh = accumulate(b, hh), rf = accumulate(b, hf);
    double e = 0, ef = 0, n = 0;
    for (std::size_t k = 0; k < rd.C.value.size(); ++k) {
      e += std::pow(rh.C.value[k] - rd.C.value[k], 2);
      ef += std::pow(rf.C.value[k] - rd.C.value[k], 2);
      n += rd.C.value[k] * rd.C.value[k];
    }
    INFO(assignment_name(o.assignment) << " grid " << o.grid << " hybrid " << std::sqrt(e / n) << " fft "
                                       << std::sqrt(ef / n));
    CHECK(std::sqrt(e / n) < (p == 1 ? 0.02 : 0.01));
    CHECK(std::sqrt(e / n) < std::sqrt(ef / n) / 3.0);
  }
}

TEST_CASE("hybrid agrees with direct on simulated frames (data-samples, dense) within the block errors",
          "[corr][hybrid]") {
  // 200 frames of the dense sample (300 grains, ν = 0.80): C averaged over frames, dℓ = σ/4.
  // Split at 3σ, default grid (64). Below the split the two are identical; beyond it the FFT's
  // deviation from direct, in units of direct's block error per bin (z), has an rms of 0.85–1.05
  // for CIC, TSC, PCS and 1.8 for NGP (measured): the hybrid's tail is as uncertain again as the
  // statistics of 200 frames of 300 grains, not better. Tolerance: rms z < 1.3 (NGP 2.5), and ξ by
  // Eq. 3 over the full range within 2 % (measured 0.5–1 %).
  const std::string path = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dense_nu0.80_e0.5_mu0.h5";
  FrameNeeds needs;
  needs.force = true;
  needs.contacts = true;
  FrameSource src({path}, FrameSelection::parse(":"), needs);
  std::vector<ForceFrame> frames;
  double limit = 1e300;
  for (std::size_t k = 0; k < src.size(); ++k) {
    const Frame fr = src.load(k);
    frames.push_back(make_force_frame(fr.box, fr.position, fr.force, fr.contacts.pair));
    limit = std::min(limit, fr.box.max_unique_separation());
  }
  const double sigma = 1.4;
  const auto b = CorrelationBinning::make(limit, 0.25 * sigma, 1);
  DirectCorrelator d(b, 2);
  std::vector<FrameHistogram> hd(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) d.compute(frames[k], hd[k]);
  const auto rd = accumulate(b, hd);
  REQUIRE(rd.blocks.n_blocks >= 8);
  const double split = 3 * sigma;
  const int ns = hybrid_split_bins(b, split);
  for (int p = 1; p <= 4; ++p) {
    FftOptions o;
    o.assignment = static_cast<Assignment>(p);
    o.grid = hybrid_grid(b, frames[0].box, split);
    o.threads = 2;
    HybridCorrelator hc(b, split, o, 2);
    std::vector<FrameHistogram> hh(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) hc.compute(frames[k], hh[k]);
    const auto rh = accumulate(b, hh);
    double z2 = 0;
    int nz = 0, nan = 0;
    for (int il = 0; il < b.n_l; ++il) {
      const auto k = static_cast<std::size_t>(il);
      if (il < ns) {
        CHECK(rh.C.value[k] == Approx(rd.C.value[k]).epsilon(1e-12).margin(1e-15));
        continue;
      }
      if (std::isnan(rh.C.value[k])) ++nan;
      if (!(rd.C.error[k] > 0)) continue;
      z2 += std::pow((rh.C.value[k] - rd.C.value[k]) / rd.C.error[k], 2);
      ++nz;
    }
    const double z = std::sqrt(z2 / nz);
    const double xid = integral_ratio(b, rd.C.value, b.n_l), xih = integral_ratio(b, rh.C.value, b.n_l);
    INFO(assignment_name(o.assignment) << " grid " << o.grid << " z " << z << " xi " << xih << " vs " << xid);
    CHECK(nan == 0);
    CHECK(nz >= 15);
    CHECK(z < (p == 1 ? 2.5 : 1.3));
    CHECK(std::fabs(xih - xid) < 0.02 * std::fabs(xid));
  }
}

TEST_CASE("auto: the hybrid is chosen when it is >= 10x faster than direct, and says so", "[corr][hybrid]") {
  FftOptions o;
  // 10⁵ grains at ν = 0.8 (σ = 1.4), full range, dℓ = σ/4, one angle bin: ~3.6·10⁹ pairs per frame.
  const grancorr::formats::LeesEdwardsBox big{439.0, 439.0, 130.0};
  auto c = choose_method(1e5, CorrelationBinning::make(big.max_unique_separation(), 0.35, 1), big, o, 0, 2, 7.0);
  CHECK(c.hybrid);
  CHECK(std::string(c.method()) == "hybrid");
  CHECK(c.hybrid_seconds * kHybridMinSpeedup <= c.direct_seconds);
  CHECK(c.reason.find("hybrid is faster") != std::string::npos);
  // 10⁴ grains at the default binning (dℓ = σ/20, 16 angle bins): the hybrid's grid must be fine
  // (thin bins at the split) and it is not 10× faster: direct.
  const grancorr::formats::LeesEdwardsBox small{139.0, 139.0, 40.0};
  c = choose_method(1e4, CorrelationBinning::make(small.max_unique_separation(), 0.07, 16), small, o, 0, 2, 7.0);
  CHECK_FALSE(c.hybrid);
  CHECK(std::string(c.method()) == "direct");
  CHECK(c.reason.find("hybrid") != std::string::npos);  // it was considered, and the reason says so
}
