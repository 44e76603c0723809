#pragma once
// The FFT method (docs/references.md#fft-correlation-on-a-grid): F_x, F_y and the contact indicator are deposited on an
// M × M grid in the fractional coordinates s = h⁻¹r of the lattice h = [[Lx, Δ'],[0, Ly]] (Δ' the offset in [−Lx/2,
// Lx/2)), with an assignment window of order p (NGP 1, CIC 2, TSC 3, PCS 4; separable B-splines). Real-to-complex FFTs
// (FFTW plans made once, reused for every field and frame) give ρ̂(k); |F̂_x|² + |F̂_y|² and |Î|² are the spectra of the
// ordered-pair sums.
//  - Self pairs (i = j) are removed exactly: grain i's own contribution to the grid
//    autocorrelation is the autocorrelation of its window, a (2p−1)² stencil around lag 0 that
//    depends only on its sub-cell position; their sum over grains is Fourier transformed and
//    subtracted from the spectrum (also for the interlaced spectrum, whose cross term needs the
//    window cross-correlation of the two grids).
//  - Window compensation: the pair spectrum is divided by W(k)², W = Π_axes sinc(πk_a/M)^p.
//  - Interlacing (optional): a second grid shifted by half a cell, combined as
//    ρ̂ = ½(ρ̂₁ + e^{iπ(k₁+k₂)/M} ρ̂₂), cancels the odd aliasing images.
//  - The inverse FFT gives the pair sum per grid lag u (fractional); lags are mapped to ℓ = h u at
//    their shortest image and binned in |ℓ| and θ like the direct method. A bin's pair sum and
//    count are the mean per lag times the bin's exact area (lags are cells of area A/M²), so a
//    bin with no lag at all (dℓ below the grid spacing) is NaN.
//  - The force structure factor S(k) = |Σ_i F^i e^{−ik·r_i}|² / Σ_i F^i·F^i (self term exact) on the
//    physical wavevectors k = 2π h^{−T} n, binned in |k| (and the folded angle of k).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grancorr/analyze/correlation/correlation_result.hpp"

namespace grancorr::analyze {

enum class Assignment : int { ngp = 1, cic = 2, tsc = 3, pcs = 4 };
Assignment parse_assignment(const std::string& name);  // throws std::invalid_argument
const char* assignment_name(Assignment a) noexcept;

struct FftOptions {
  int grid = 256;  // M (even, ≥ 8)
  Assignment assignment = Assignment::tsc;
  bool interlace = false;
  bool compensate = true;
  int threads = 0;  // ≤ 0: hardware concurrency
};

// |k| bins: bin 0 = [0, dk/2) (k = 0 only), bin j = [(j − ½)dk, (j + ½)dk), centre j·dk,
// dk = 2π/max(Lx, Ly), up to the largest |k| inside the Nyquist region for any offset.
struct StructureFactorBinning {
  double dk = 0.0;
  int n_k = 0;
  int n_theta = 1;
  static StructureFactorBinning make(double Lx, double Ly, int grid, int n_theta);
  [[nodiscard]] std::size_t bins() const noexcept {
    return static_cast<std::size_t>(n_k) * static_cast<std::size_t>(n_theta);
  }
  [[nodiscard]] double edge(int j) const noexcept { return j == 0 ? 0.0 : (j - 0.5) * dk; }
  friend bool operator==(const StructureFactorBinning&, const StructureFactorBinning&) = default;
};

// One frame's S(k): per (|k|, θ_k) bin the sum of S over modes and the number of modes.
struct FrameStructureFactor {
  std::vector<double> sum, modes;
};

struct StructureFactorResult {
  StructureFactorBinning binning;
  std::vector<double> S, S_err;  // [n_k] mean over modes and frames; error by blocks
  std::vector<double> S_theta;   // [n_k × nθ]
  std::vector<double> modes;     // [n_k] modes per frame
  // Block means of S, n_blocks × n_k, over the same block groups as the correlation's
  // (group_blocks with the same target length over frames with contacts), and their frames.
  std::vector<double> block_S, block_frames;
  std::int64_t frames = 0;
};

class StructureFactorAccumulator {
 public:
  explicit StructureFactorAccumulator(const StructureFactorBinning& b);
  void add(const FrameStructureFactor& f);
  void merge(const StructureFactorAccumulator& later);
  [[nodiscard]] StructureFactorResult finish(double block_length) const;
  [[nodiscard]] const StructureFactorBinning& binning() const noexcept { return binning_; }

 private:
  StructureFactorBinning binning_;
  support::BlockSeries blocks_;  // per frame: S_theta mean per bin [bins] | modes [bins] | isotropic S [n_k] | 1
  std::int64_t frames_ = 0;
};

class FftCorrelator {
 public:
  FftCorrelator(const CorrelationBinning& binning, const FftOptions& options);
  ~FftCorrelator();
  FftCorrelator(const FftCorrelator&) = delete;
  FftCorrelator& operator=(const FftCorrelator&) = delete;

  // One frame's histogram; S(k) too when sk is given (its binning from sk_binning()).
  void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor* sk = nullptr);
  // The S(k) binning for this grid and a box (fixed by the first frame of a run).
  [[nodiscard]] StructureFactorBinning sk_binning(const formats::LeesEdwardsBox& box) const;
  void set_sk_binning(const StructureFactorBinning& b);
  [[nodiscard]] const FftOptions& options() const noexcept { return options_; }
  // Grid lags that fell in each (ℓ,θ) bin in the last frame (each a cell of area A/M²).
  [[nodiscard]] const std::vector<double>& lag_counts() const noexcept;

  struct Impl;

 private:
  CorrelationBinning binning_;
  FftOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The default grid for dℓ: spacing ≤ dℓ/2 along the longer side, a power of two within [64, 2048].
int default_grid(const CorrelationBinning& b, const formats::LeesEdwardsBox& box);

}  // namespace grancorr::analyze
