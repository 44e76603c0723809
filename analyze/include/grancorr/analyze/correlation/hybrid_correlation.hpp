#pragma once
// The hybrid method (as P3M/PPPM splits a sum): exact direct pair sums for the bins with
// ℓ < ℓ_s, the FFT for the bins with ℓ ≥ ℓ_s.
//
// Why. The FFT's error is concentrated at small ℓ: below a few grid spacings the assignment window
// smooths C and the compensation only partly undoes it, and that is where C has its structure
// (the contact peak at ℓ ≈ σ, the first shells). Beyond a few σ C varies slowly on the grid scale,
// so a coarse grid suffices there, while the direct sum up to ℓ_s costs O(N ρ π ℓ_s²/2) pairs only.
// So the result is exact (equal to direct to rounding) in [0, ℓ_s) and an FFT estimate beyond, where
// its grid is fine compared with the structure. S(k) comes from the FFT grid as in the fft method.
//
// The split is at a bin edge: n_s = min(n_l, ceil(ℓ_s/dℓ)) bins are direct. The default grid
// (hybrid_grid()) holds at least kLagsAtSplit grid lags per (ℓ,θ) bin at ℓ_s on average (so no
// FFT bin is empty in practice) and has a spacing ≤ ℓ_s/kSplitOverSpacing.
#include <memory>

#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"

namespace grancorr::analyze {

inline constexpr double kLagsAtSplit = 4.0;
inline constexpr double kSplitOverSpacing = 8.0;

// Bins [0, n_s) of b that the hybrid computes directly for a split at l_split (≥ 0).
int hybrid_split_bins(const CorrelationBinning& b, double l_split);

// The grid for the FFT part: the smallest power of two in [32, 2048] whose cell (area A/M²) fits
// kLagsAtSplit times into an (ℓ,θ) bin at the split radius and whose spacing (longer side / M) is
// at most ℓ_s/kSplitOverSpacing (bench_corr_fft: coarser grids lose the structure of simulated
// frames just beyond ℓ_s).
int hybrid_grid(const CorrelationBinning& b, const formats::LeesEdwardsBox& box, double l_split);

class HybridCorrelator {
 public:
  // fft.grid ≤ 0 is not allowed here: pass hybrid_grid() or a requested size.
  HybridCorrelator(const CorrelationBinning& binning, double l_split, const FftOptions& fft, int threads);
  // One frame's histogram; S(k) too when sk is given (binning from sk_binning()).
  void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor* sk = nullptr);
  [[nodiscard]] int split_bins() const noexcept { return n_split_; }
  [[nodiscard]] double split_length() const noexcept { return binning_.dl * n_split_; }
  [[nodiscard]] StructureFactorBinning sk_binning(const formats::LeesEdwardsBox& box) const {
    return fft_.sk_binning(box);
  }
  void set_sk_binning(const StructureFactorBinning& b) { fft_.set_sk_binning(b); }
  [[nodiscard]] const FftOptions& fft_options() const noexcept { return fft_.options(); }

 private:
  CorrelationBinning binning_;
  int n_split_ = 0;
  std::unique_ptr<DirectCorrelator> direct_;  // null when n_split_ == 0
  FftCorrelator fft_;
  FrameHistogram near_;
};

}  // namespace grancorr::analyze
