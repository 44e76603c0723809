#pragma once
// Means of correlated time series with their standard errors from blocks. Successive steps or
// frames of a sheared run are correlated (over a fraction of a unit of strain), so the naive
// σ/√n is far too small; the means of contiguous blocks much longer than the correlation time
// are nearly independent, and their scatter gives the error of the mean. Two ways in, one rule:
//  - a whole series in memory (the simulator's benchmarks): block_mean() with a chosen number of
//    blocks; pooled_mean() and scatter_error() join independent runs (e.g. seeds).
//  - frames streamed once (the analyses, under MPI in frame blocks): BlockSeries keeps bounded
//    sums over blocks of consecutive frames (Flyvbjerg–Petersen blocking when they would exceed
//    max_blocks), group_blocks() joins them into groups of the block length, jackknife() gives
//    the value and error of any function of the totals (for a plain mean, the block error).
//  - the block length: min_block_length(τ_int) = max(1, ⌈2 τ_int⌉), with τ_int from
//    integrated_autocorrelation_time() (Sokal's automatic window): blocks of ≥ 2 τ_int are
//    nearly independent. Every analysis takes its block length from this one rule.
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace grancorr::support {

// --- A whole series -------------------------------------------------------------------------

struct MeanWithError {
  double mean = 0.0;
  double error = 0.0;  // standard error of the mean
  std::size_t blocks = 0;
};

// Splits the series into `blocks` contiguous blocks whose lengths differ by at most one and
// returns the plain mean of all values with Var(mean) ≈ Σ_b L_b (m_b − m)² / ((B − 1) n) (for
// equal lengths the usual s²/B of the block means). Throws std::invalid_argument if blocks < 2
// or the series has fewer than `blocks` values, or a value is not finite.
MeanWithError block_mean(std::span<const double> series, std::size_t blocks);

// Equal-weight mean of independent estimates (windows of equal length): error = √(Σ e²)/k.
// Throws std::invalid_argument for an empty list.
MeanWithError pooled_mean(std::span<const MeanWithError> parts);

// The standard error of that pooled mean from the scatter of the parts' means alone,
// √(Σ (m_k − m̄)² / (k (k − 1))): independent of the block errors, so a check on them (blocks
// shorter than the correlation time make the block errors too small, not this one). NaN for k < 2.
double scatter_error(std::span<const MeanWithError> parts);

// --- The block length -----------------------------------------------------------------------

// τ_int = 1/2 + Σ_{t=1}^{W} ρ(t), ρ the normalised autocorrelation, W the smallest window with
// W ≥ c τ_int(W). Returns 0.5 for an uncorrelated series, and 0.5 for a series too short (< 4)
// or constant.
double integrated_autocorrelation_time(std::span<const double> series, double c = 5.0);

// The block length (frames or steps) for a series of integrated autocorrelation time tau_int:
// max(1, ⌈2 τ_int⌉).
[[nodiscard]] double min_block_length(double tau_int) noexcept;

// --- Frames streamed once -------------------------------------------------------------------

class BlockSeries {
 public:
  BlockSeries() = default;
  BlockSeries(std::size_t width, std::size_t max_blocks);

  void add(std::span<const double> frame_values);
  // Appends the blocks of `later` (frames that come after ours), then coarsens if needed.
  void merge(const BlockSeries& later);

  [[nodiscard]] std::size_t width() const noexcept { return width_; }
  [[nodiscard]] std::size_t blocks() const noexcept { return counts_.size(); }
  [[nodiscard]] double frames() const noexcept;
  [[nodiscard]] double base_length() const noexcept { return base_; }
  [[nodiscard]] std::span<const double> block_sum(std::size_t b) const { return {sums_.data() + b * width_, width_}; }
  [[nodiscard]] double block_frames(std::size_t b) const { return counts_.at(b); }

 private:
  void coarsen();
  std::size_t width_ = 0;
  std::size_t max_blocks_ = 2;
  double base_ = 1.0;           // target frames per block
  std::vector<double> sums_;    // blocks × width
  std::vector<double> counts_;  // frames per block
};

// Consecutive stored blocks joined until each group holds ≥ target_length frames (the last group
// joins the previous one if it is shorter than half the target).
struct BlockGroups {
  std::vector<std::vector<double>> sums;  // per group, width values
  std::vector<double> frames;             // per group
  [[nodiscard]] std::size_t size() const noexcept { return frames.size(); }
};
BlockGroups group_blocks(const BlockSeries& series, double target_length);

// Jackknife over groups of an estimator f(totals) -> values. error is NaN with fewer than 2 groups.
struct JackknifeResult {
  std::vector<double> value;
  std::vector<double> error;
};
JackknifeResult jackknife(const BlockGroups& groups,
                          const std::function<void(std::span<const double> totals, std::vector<double>& out)>& f);

// What block errors used, for reporting.
struct BlockErrorInfo {
  double tau_int = 0.5;        // frames, the largest over the monitored per-frame scalars
  double target_length = 1.0;  // frames: min_block_length(tau_int)
  double block_length = 1.0;   // mean frames per block actually used
  std::size_t n_blocks = 0;
  double stored_base_length = 1.0;  // length of the stored blocks (memory bound)
};

// The groups of the `frames` frames stored in `series` for series whose slowest monitored
// per-frame scalar has integrated autocorrelation time tau_int: at least min_block_length(tau_int)
// frames each, and never shorter than the stored blocks. `info` records what was used.
BlockGroups block_groups_for(const BlockSeries& series, double tau_int, std::size_t frames, BlockErrorInfo& info);

}  // namespace grancorr::support
