#include "grancorr/analyze/correlation/hybrid_correlation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace grancorr::analyze {

int hybrid_split_bins(const CorrelationBinning& b, double l_split) {
  if (!(l_split >= 0.0) || !std::isfinite(l_split)) throw std::invalid_argument("--split must be a finite length >= 0");
  // A split within rounding of a bin edge is that edge (l_split = k·dℓ computed in floating point).
  const double q = l_split / b.dl;
  const double k = std::fabs(q - std::nearbyint(q)) < 1e-9 ? std::nearbyint(q) : std::ceil(q);
  return static_cast<int>(std::min<double>(b.n_l, k));
}

int hybrid_grid(const CorrelationBinning& b, const formats::LeesEdwardsBox& box, double l_split) {
  const int ns = hybrid_split_bins(b, l_split);
  if (ns >= b.n_l) return 32;       // all direct: the grid only serves S(k)
  const double a = b.bin_area(ns);  // the smallest (ℓ,θ) bin the FFT fills
  const double ls = b.dl * ns;
  int M = 32;
  // Lags: ≥ kLagsAtSplit per bin at the split. Resolution: spacing ≤ ℓ_s/kSplitOverSpacing along
  // the longer side, so that the grid is fine compared with the structure left beyond ℓ_s.
  while (M < 2048 && (box.area() / (static_cast<double>(M) * M) > a / kLagsAtSplit ||
                      std::max(box.Lx, box.Ly) / M > ls / kSplitOverSpacing))
    M *= 2;
  return M;
}

HybridCorrelator::HybridCorrelator(const CorrelationBinning& binning, double l_split, const FftOptions& fft,
                                   int threads)
    : binning_(binning), n_split_(hybrid_split_bins(binning, l_split)), fft_(binning, fft) {
  if (n_split_ > 0) {
    CorrelationBinning near = binning;
    near.n_l = n_split_;
    direct_ = std::make_unique<DirectCorrelator>(near, threads);
  }
}

void HybridCorrelator::compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor* sk) {
  fft_.compute(frame, h, sk);  // every bin (and S(k)); the near bins are then replaced
  if (!direct_) return;
  direct_->compute(frame, near_);
  const std::size_t n = near_.pair_sum.size();  // n_split × nθ, the ℓ-major prefix of h
  std::copy(near_.pair_sum.begin(), near_.pair_sum.end(), h.pair_sum.begin());
  std::copy(near_.pair_count.begin(), near_.pair_count.begin() + static_cast<std::ptrdiff_t>(n), h.pair_count.begin());
  h.norm = near_.norm;
  h.grains = near_.grains;
}

}  // namespace grancorr::analyze
