#pragma once
// The three methods of C(ℓ) behind one interface: a Correlator turns one frame into its (ℓ,θ)
// histogram, and into its force structure factor S(k) when the method has a grid (fft, hybrid).
// Made once per run (make_correlator), it keeps its plans, threads and scratch between frames.
#include <memory>
#include <optional>

#include "grancorr/analyze/correlation/correlation_method.hpp"
#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/formats/lees_edwards.hpp"

namespace grancorr::analyze {

class Correlator {
 public:
  virtual ~Correlator() = default;
  Correlator() = default;
  Correlator(const Correlator&) = delete;
  Correlator& operator=(const Correlator&) = delete;

  // One frame's histogram (h is overwritten); sk too when structure_factor() has a binning.
  virtual void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor& sk) = 0;
  [[nodiscard]] virtual CorrelationMethod method() const noexcept = 0;
  // The S(k) binning (fixed by the box given to make_correlator); none for direct pair sums.
  [[nodiscard]] virtual std::optional<StructureFactorBinning> structure_factor() const { return std::nullopt; }
  // The grid part's options (fft, hybrid); null for direct pair sums.
  [[nodiscard]] virtual const FftOptions* grid() const noexcept { return nullptr; }
  // The hybrid's split: bins [0, split_bins) by direct pair sums, up to split_length; none otherwise.
  struct Split {
    int bins = 0;
    double length = 0.0;
  };
  [[nodiscard]] virtual std::optional<Split> split() const { return std::nullopt; }
};

// The correlator of `method`: fft.grid is its grid (fft, hybrid; see plan_method), l_split the
// hybrid's split, threads those of the direct pair sums (≤ 0: all cores); box, that of the first
// frame, fixes the S(k) binning.
std::unique_ptr<Correlator> make_correlator(CorrelationMethod method, const CorrelationBinning& binning,
                                            const FftOptions& fft, double l_split, int threads,
                                            const formats::LeesEdwardsBox& box);

}  // namespace grancorr::analyze
