#pragma once
// Which method computes C(ℓ) for a run: direct pair sums (pair_correlation.hpp), the FFT
// (fft_correlation.hpp) or both split at ℓ_s (hybrid_correlation.hpp), as requested or, for `auto`,
// by a cost model of each method's seconds per frame, calibrated by tests/bench (bench_corr,
// bench_corr_fft). The method's own headers do not know of each other's costs: the model lives here.
#include <string>

#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/formats/lees_edwards.hpp"

namespace grancorr::analyze {

enum class CorrelationMethod { direct, fft, hybrid };
[[nodiscard]] const char* method_name(CorrelationMethod m) noexcept;  // "direct", "fft", "hybrid"

// Method choice for `auto`: estimated seconds per frame of each method, and the reason for the choice.
struct MethodChoice {
  bool fft = false;
  bool hybrid = false;
  int grid = 0;         // the grid the FFT would use
  int hybrid_grid = 0;  // the grid the hybrid's FFT part would use
  double split = 0.0;   // the hybrid's split ℓ_s (0: hybrid not considered)
  double direct_seconds = 0.0;
  double fft_seconds = 0.0;
  double hybrid_seconds = 0.0;
  std::string reason;
  [[nodiscard]] const char* method() const noexcept { return hybrid ? "hybrid" : fft ? "fft" : "direct"; }
};
// grains: contacting grains per frame; requested_grid ≤ 0: default_grid() for dℓ. The FFT is not
// eligible when its grid spacing exceeds dℓ (bins without any lag). With l_split > 0 the hybrid
// is also costed, at hybrid_grid(); it is chosen only when it is at least kHybridMinSpeedup times
// faster than direct (and faster than fft): beyond ℓ_s it is an FFT estimate (bench_corr_fft: its
// deviation from direct on simulated frames is about one block error per bin at the default
// grid), a price worth paying only for a large gain.
inline constexpr double kHybridMinSpeedup = 10.0;
MethodChoice choose_method(double grains, const CorrelationBinning& b, const formats::LeesEdwardsBox& box,
                           const FftOptions& fft, int requested_grid, int threads, double l_split = 0.0);

// The method of a run and its FFT grid: `requested` is direct, fft, hybrid or auto (throws
// std::invalid_argument otherwise); the cost model is consulted for every request (the grid of an
// fft run is its choice). The grid: the requested one (> 0), else hybrid_grid() for the hybrid,
// else the cost model's (default_grid()); recorded for the direct method too.
struct MethodPlan {
  CorrelationMethod method = CorrelationMethod::direct;
  std::string reason;  // "requested", or "auto: " and the cost model's reason
  int grid = 0;
};
MethodPlan plan_method(const std::string& requested, double grains, const CorrelationBinning& b,
                       const formats::LeesEdwardsBox& box, const FftOptions& fft, int requested_grid, int threads,
                       double l_split);

}  // namespace grancorr::analyze
