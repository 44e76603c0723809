#pragma once
// Kernel density estimate of a density on [0, ∞) and the position of its maximum.
//
// Estimator: Gaussian kernel with reflection at 0 (Schuster 1985): f̂(x) = (1/nh) Σ_i [φ((x−X_i)/h)
// + φ((x+X_i)/h)], which integrates to 1 on [0, ∞) and has no boundary deficit at 0 (its slope at
// 0 is zero, so a density whose maximum is at 0 keeps it there).
// Bandwidth: Silverman's rule of thumb, h = 0.9 min(s, IQR/1.349) n^(−1/5) (Silverman 1986, eq.
// 3.31), from the data; the options can override it.
// Evaluation: the data are linearly binned on a grid of spacing δ ≤ h/20 (Wand 1994; the binning
// error is O(δ²/h²) ≈ 0.3 % of the curvature term), the density on the grid is a discrete
// convolution, and the maximum found on the grid is refined with GSL's Brent minimiser on the
// binned estimate evaluated between grid points.
// Uncertainty: a block bootstrap — blocks (e.g. groups of frames) are resampled with replacement,
// each replicate is renormalised by its own mean (f = F/⟨F⟩ changes with the sample) and its
// maximum located with the same bandwidth; percentile interval.
// Verdict: "maximum at 0 within resolution" when the estimated maximum lies within one bandwidth
// of 0 (the estimator cannot resolve a peak closer to the boundary than h); p_zero is the fraction
// of bootstrap replicates for which that holds.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grancorr::analyze {

struct KdeOptions {
  double bandwidth = 0.0;            // > 0: use this h; 0: Silverman's rule
  double grid_per_bandwidth = 20.0;  // grid points per bandwidth (δ = h / this)
  std::size_t max_grid = 1u << 17;   // cap on grid points (δ grows beyond it; reported)
  int bootstrap = 200;               // replicates (0: no interval)
  double confidence = 0.95;          // of the percentile interval
  std::uint64_t seed = 20260401;     // gsl_rng mt19937 seed
  std::size_t min_blocks = 10;  // with fewer blocks, the sample is cut into this many chunks (treated as exchangeable)
};

struct ModeEstimate {
  std::size_t n = 0;
  double bandwidth = 0.0;
  double grid_step = 0.0;
  double mode = 0.0;  // position of the maximum of f̂
  double density_at_mode = 0.0;
  double density_at_zero = 0.0;
  bool at_zero = false;  // mode ≤ bandwidth: maximum at 0 within resolution
  // Bootstrap
  int replicates = 0;
  std::size_t blocks = 0;              // blocks resampled
  bool blocks_were_chunks = false;     // the caller gave fewer than min_blocks blocks
  double ci_low = 0.0, ci_high = 0.0;  // NaN when replicates == 0
  double bootstrap_sd = 0.0;
  double p_zero = 0.0;  // fraction of replicates with mode ≤ bandwidth
};

// Silverman's rule of thumb for `sorted` (ascending). Throws std::invalid_argument when n < 2 or
// the spread is zero.
[[nodiscard]] double silverman_bandwidth(const std::vector<double>& sorted);

// Reflected Gaussian KDE of non-negative data, evaluated from linearly binned counts.
class ReflectedKde {
 public:
  // `values` ≥ 0 (throws std::invalid_argument otherwise, or if empty); h > 0; grid step δ.
  ReflectedKde(const std::vector<double>& values, double bandwidth, double grid_step);
  // From counts already binned on the grid {0, δ, 2δ, ...} (total weight n = Σ counts).
  [[nodiscard]] static ReflectedKde from_counts(std::vector<double> counts, double bandwidth, double grid_step);

  [[nodiscard]] double operator()(double x) const;    // f̂(x), x ≥ 0 (reflection for x < 0)
  [[nodiscard]] std::vector<double> on_grid() const;  // f̂ at the grid points
  [[nodiscard]] double mode() const;                  // argmax f̂ (grid argmax refined by Brent)
  [[nodiscard]] double bandwidth() const noexcept { return h_; }
  [[nodiscard]] double grid_step() const noexcept { return delta_; }
  [[nodiscard]] double total_weight() const noexcept { return n_; }
  [[nodiscard]] const std::vector<double>& counts() const noexcept { return counts_; }

  // Linear binning of `values` onto grid step δ with `size` points (values beyond the grid go to
  // the last point; callers size the grid to cover the data).
  static void bin(const std::vector<double>& values, std::size_t begin, std::size_t end, double grid_step,
                  std::vector<double>& counts);

 private:
  struct Binned {};
  ReflectedKde(Binned, std::vector<double> counts, double bandwidth, double grid_step);
  std::vector<double> counts_;
  double h_ = 0.0;
  double delta_ = 0.0;
  double n_ = 0.0;
  std::vector<double> table_;  // φ(mδ/h)/(n h) for m = 0..reach
  std::size_t reach_ = 0;      // kernel truncated at 7h
};

// The maximum of the reflected KDE of `values` (≥ 0), with a block-bootstrap interval.
// `block_ends` are the exclusive ends of consecutive blocks of `values` (e.g. frames or groups
// of frames); empty means one block. Values are used as given (callers normalise them, e.g. by
// their mean); replicates are renormalised by the replicate mean relative to the full mean.
[[nodiscard]] ModeEstimate estimate_mode(const std::vector<double>& values, const std::vector<std::size_t>& block_ends,
                                         const KdeOptions& options = {});

// The KDE curve of `values` on `points` with the bandwidth of `estimate` (for results and plots).
[[nodiscard]] std::vector<double> kde_curve(const std::vector<double>& values, double bandwidth, double grid_step,
                                            const std::vector<double>& points);

}  // namespace grancorr::analyze
