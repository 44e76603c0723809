#pragma once
// Block errors over frames. Consecutive frames of a sheared run are correlated, so the standard
// error of a time average is taken from blocks of consecutive frames that are longer than the
// correlation time:
//  - BlockSeries keeps, for a vector quantity per frame, sums over blocks of consecutive frames.
//    Memory is bounded: when the number of blocks would exceed max_blocks, neighbouring blocks
//    are merged pairwise (the block length doubles), as in Flyvbjerg–Petersen blocking.
//  - integrated_autocorrelation_time() estimates τ_int of a per-frame scalar series with Sokal's
//    automatic window (W ≥ c·τ_int(W), c = 5).
//  - group_blocks() joins consecutive stored blocks into groups of at least the chosen length.
//  - jackknife() gives the value and standard error of any function of the grand totals by
//    leaving out one group at a time; for a plain mean it equals the block standard error.
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace grancorr::analyze {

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
  [[nodiscard]] std::span<const double> block_sum(std::size_t b) const {
    return {sums_.data() + b * width_, width_};
  }
  [[nodiscard]] double block_frames(std::size_t b) const { return counts_.at(b); }

 private:
  void coarsen();
  std::size_t width_ = 0;
  std::size_t max_blocks_ = 2;
  double base_ = 1.0;  // target frames per block
  std::vector<double> sums_;    // blocks × width
  std::vector<double> counts_;  // frames per block
};

// τ_int = 1/2 + Σ_{t=1}^{W} ρ(t), ρ the normalised autocorrelation, W the smallest window with
// W ≥ c τ_int(W). Returns 0.5 for an uncorrelated series, and 0.5 for a series too short (< 4)
// or constant.
double integrated_autocorrelation_time(std::span<const double> series, double c = 5.0);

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
  double tau_int = 0.5;         // frames, the largest over the monitored per-frame scalars
  double target_length = 1.0;   // frames: max(1, ceil(2·τ_int)) — blocks of ≥ 2τ_int are ~independent
  double block_length = 1.0;    // mean frames per block actually used
  std::size_t n_blocks = 0;
  double stored_base_length = 1.0;  // length of the stored blocks (memory bound)
};

}  // namespace grancorr::analyze
