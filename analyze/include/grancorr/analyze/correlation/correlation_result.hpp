#pragma once
// The force–force correlation C(ℓ), C(ℓ,θ) of the seed paper (Eq. 2), its binning, the per-frame
// histogram that both methods (direct pair sums, FFT) produce, the accumulator over frames
// (add / merge / finish) and the finished result with block errors.
//
// Binning. |ℓ| ∈ [0, ℓ_max) in n_l bins of width dℓ (ℓ_max = n_l·dℓ exactly), θ ∈ [0, π) in nθ
// bins. C(ℓ) = C(−ℓ), so a separation and its negative fall in the same (ℓ,θ) bin: θ is the angle
// of ±ℓ folded into the upper half plane, measured from the flow direction x̂ (θ = 3π/4 is the
// compressional axis for γ̇ > 0). Every unordered pair {i, j}, i ≠ j, of grains with at least one
// contact is counted once, at its Lees–Edwards minimum-image separation.
//
// Normalisation 1 — Eq. 2 of the paper, δ two-dimensional ("C", "C_theta"):
//     C_t(bin) = [Σ_{i<j in bin} F^i·F^j] / A_bin / [Σ_i F^i·F^i]          (one frame t)
//     C(bin)   = (1/T) Σ_t C_t(bin)                                          (mean over frames)
// with A_bin the area that the bin covers in the ℓ plane, counting both ±ℓ: Δθ(ℓ₁² − ℓ₀²) for an
// (ℓ,θ) bin, π(ℓ₁² − ℓ₀²) for an annulus. The isotropic C(ℓ) is therefore exactly the angular
// mean of C(ℓ,θ), and ∫ C(ℓ) d²ℓ over the plane = Σ_{i<j} F^i·F^j / Σ F^i·F^i (a number, e.g.
// −1/2 for isolated equal-and-opposite pairs). Units: 1/length².
//
// Normalisation 2 — per pair, as freud and TreeCorr ("C_pair", "C_pair_theta"):
//     C_pair(bin) = ⟨F^i·F^j⟩_bin / ⟨F·F⟩
//                 = [Σ_t Σ_{pairs in bin} F^i·F^j / Σ_t n_pairs,t(bin)] / [Σ_t Σ_i F^i·F^i / Σ_t n_t]
// (pooled over frames; n_t the number of contacting grains). Dimensionless, 1 for perfectly
// aligned forces, and independent of the local pair density: C_pair ≈ C · 2/(ρ g(ℓ)) where ρ is
// the number density of contacting grains and g their pair correlation.
//
// Time average (`corr --time-average`, docs/analyses/corr.md). Both normalisations divide a pair
// sum by a force scale; per-frame divides each frame by its own scale and then averages over
// frames, pooled sums numerator and denominator over frames first:
//   C     per-frame: (1/T) Σ_t [S_t / (A Σ_i F·F|_t)]      pooled: Σ_t S_t / (A Σ_t Σ_i F·F|_t)
//   C_pair per-frame: Σ_t [S_t / ⟨F·F⟩_t] / Σ_t n_t       pooled: (Σ_t S_t / Σ_t n_t) / ⟨F·F⟩
// (S_t the bin's pair sum, n_t its pairs, ⟨F·F⟩_t = Σ_i F·F / contacting grains of frame t).
// Per-frame weighs every frame equally, pooled every unit of F²: in a dilute run, where a frame
// holds about one collision, per-frame weighs collisions equally and pooled by their J².
//
// Errors: blocks of consecutive frames (BlockSeries), block length from the integrated
// autocorrelation time of per-frame scalars, jackknife over blocks (see support/block_statistics.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "grancorr/support/block_statistics.hpp"
#include "grancorr/formats/lees_edwards.hpp"

namespace grancorr::analyze {

enum class TimeAverage { per_frame, pooled };
[[nodiscard]] const char* time_average_name(TimeAverage t) noexcept;  // "per-frame", "pooled"
// Throws std::invalid_argument unless `name` is "per-frame" or "pooled".
[[nodiscard]] TimeAverage parse_time_average(const std::string& name);

struct CorrelationBinning {
  double dl = 0.05;
  int n_l = 0;
  int n_theta = 1;

  // n_l = floor(l_max/dl) (a last partial bin is dropped, so l_max() may be slightly below the
  // request). Throws std::invalid_argument for non-positive or non-finite values.
  static CorrelationBinning make(double l_max, double dl, int n_theta);

  [[nodiscard]] double l_max() const noexcept { return dl * n_l; }
  [[nodiscard]] std::size_t bins() const noexcept {
    return static_cast<std::size_t>(n_l) * static_cast<std::size_t>(n_theta);
  }
  [[nodiscard]] std::size_t index(int il, int it) const noexcept {
    return static_cast<std::size_t>(il) * static_cast<std::size_t>(n_theta) + static_cast<std::size_t>(it);
  }
  // Area of one (ℓ,θ) bin in the ℓ plane, both ±ℓ: (π/nθ)(ℓ₁² − ℓ₀²).
  [[nodiscard]] double bin_area(int il) const noexcept;
  [[nodiscard]] double annulus_area(int il) const noexcept;  // π(ℓ₁² − ℓ₀²)
  [[nodiscard]] double l_center(int il) const noexcept { return dl * (il + 0.5); }
  [[nodiscard]] double theta_center(int it) const noexcept;
  friend bool operator==(const CorrelationBinning&, const CorrelationBinning&) = default;
};

// One frame's contacting grains, structure of arrays (only grains with ≥ 1 contact).
struct ForceFrame {
  formats::LeesEdwardsBox box;
  std::vector<double> x, y, fx, fy;
  [[nodiscard]] std::size_t size() const noexcept { return x.size(); }
};

// Builds a ForceFrame from interleaved per-grain arrays (2N) and the contact pairs (2K) of a
// frame: only grains appearing in at least one contact are kept. Throws std::invalid_argument on
// inconsistent sizes or contact indices out of range.
ForceFrame make_force_frame(const formats::LeesEdwardsBox& box, const std::vector<double>& position,
                            const std::vector<double>& force, const std::vector<std::int32_t>& pairs);

// Total contact forces recomputed from a frame's contacts (2N values): contact k between i and j
// with unit normal n from i to j, normal force f_n ≥ 0 (repulsive) and tangential force f_t along
// t = (−n_y, n_x) (frictional runs) acts on j with f_n n + f_t t and on i with the opposite.
std::vector<double> forces_from_contacts(std::size_t grains, const std::vector<std::int32_t>& pairs,
                                         const std::vector<double>& normal, const std::vector<double>& force_normal,
                                         const std::vector<double>& force_tangential);
// max_i |F_a^i − F_b^i| over the rms |F_a| of the grains (0 when both are zero); for the check
// of stored forces against the contacts.
double max_relative_force_deviation(const std::vector<double>& a, const std::vector<double>& b);

// What one method produces for one frame: per (ℓ,θ) bin the pair sum of F^i·F^j and the pair
// count (unordered pairs, self pairs excluded), plus Σ F^i·F^i and the number of grains.
struct FrameHistogram {
  std::vector<double> pair_sum;
  std::vector<double> pair_count;
  double norm = 0.0;    // Σ_i F^i·F^i
  double grains = 0.0;  // contacting grains
  void reset(std::size_t bins) {
    pair_sum.assign(bins, 0.0);
    pair_count.assign(bins, 0.0);
    norm = 0.0;
    grains = 0.0;
  }
};

// Per-bin estimate with its standard error.
struct Estimate {
  std::vector<double> value;
  std::vector<double> error;
};

struct CorrelationResult {
  CorrelationBinning binning;
  TimeAverage time_average = TimeAverage::per_frame;
  std::int64_t frames = 0;          // frames accumulated (frames without contacts are skipped)
  std::int64_t skipped_frames = 0;  // frames with no contacting grain
  double mean_grains = 0.0;         // contacting grains per frame
  double mean_norm = 0.0;           // Σ F·F per frame
  double mean_FF = 0.0;             // ⟨F·F⟩ per contacting grain
  // Isotropic [n_l] and anisotropic [n_l × nθ, ℓ-major] estimates.
  Estimate C, C_theta;                    // Eq. 2 (area-normalised, mean over frames)
  Estimate C_pair, C_pair_theta;          // per-pair ⟨F^i·F^j⟩_bin/⟨F·F⟩
  Estimate pair_count, pair_count_theta;  // unordered pairs per frame
  Estimate pair_sum, pair_sum_theta;      // Σ F^i·F^j per frame
  // Block errors: what was used.
  support::BlockErrorInfo blocks;
  // Block means of the isotropic estimates, one row per block (n_blocks × n_l), for jackknife
  // errors of derived quantities (ξ) by later analyses.
  std::vector<double> block_C, block_C_pair;
  // The same for the (ℓ,θ) estimates, n_blocks × n_l × nθ (ℓ-major within a block): the angular
  // analysis bootstraps ξ(θ) over these blocks, keeping the correlations between bins.
  std::vector<double> block_C_theta, block_C_pair_theta;
  std::vector<double> block_frames;  // frames in each block
  // The weight of each block's C and C_theta rows: the weighted mean of the rows is C exactly
  // (per-frame: the block's frames; pooled: its Σ_t Σ_i F·F, the denominator of its ratio). The
  // C_pair rows are ratios of per-bin sums: re-averaged with block_frames they give C_pair to
  // within the blocks' scatter only (a ratio estimator), which the bootstrap tolerates.
  std::vector<double> block_weight;
  // Per-frame scalars (in accumulation order): Σ F·F, contacting grains, and the Eq. 3 integrals
  // I0 = Σ C_t(ℓ) dℓ, I1 = Σ ℓ C_t(ℓ) dℓ over [0, ℓ_max).
  std::vector<double> frame_norm, frame_grains, frame_I0, frame_I1;
};

// ξ by Eq. 3 from a binned C(ℓ) over the bins [0, n) (n ≤ n_l): Σ ℓ C dℓ / Σ C dℓ (bin centres).
double integral_ratio(const CorrelationBinning& b, const std::vector<double>& C, int n);

// Accumulates FrameHistograms over frames. add() for one frame, merge() appends the frames of
// another accumulator (frames after ours, e.g. the next batch), finish() normalises and computes
// the block errors.
class CorrelationAccumulator {
 public:
  explicit CorrelationAccumulator(const CorrelationBinning& binning, std::size_t max_blocks = 0);
  void add(const FrameHistogram& h);
  void merge(const CorrelationAccumulator& later);
  // Both time averages come from the same accumulated frames.
  [[nodiscard]] CorrelationResult finish(TimeAverage time_average = TimeAverage::per_frame) const;
  [[nodiscard]] std::int64_t frames() const noexcept { return frames_; }
  [[nodiscard]] const CorrelationBinning& binning() const noexcept { return binning_; }

 private:
  CorrelationBinning binning_;
  // per frame: C_t[bins] | pair_sum[bins] | pair_count[bins] | pair_sum/⟨F·F⟩_t[bins] | norm | grains | 1
  support::BlockSeries blocks_;
  std::int64_t frames_ = 0;
  std::int64_t skipped_ = 0;
  std::vector<double> frame_norm_, frame_grains_, frame_I0_, frame_I1_;
  std::vector<double> scratch_;
};

}  // namespace grancorr::analyze
