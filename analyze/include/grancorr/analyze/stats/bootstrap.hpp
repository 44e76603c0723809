#pragma once
// Block bootstrap over frames for statistics of binned, time-averaged curves such as C(ℓ).
//
// The correlation analysis averages a binned curve over frames. Consecutive frames are correlated,
// so the frames are grouped into K contiguous blocks (long enough to be nearly independent) and the
// curve is also kept per block: blocks[k][b] is the mean of bin b over the frames of block k. A
// bootstrap replicate draws K blocks with replacement (gsl_rng, MT19937), averages them, and
// re-applies the statistic to the resampled curve(s). Several curves that come from the same frames
// (e.g. the angular bins of C(ℓ,θ)) are resampled with the same block indices, so the replicates
// keep the correlations between them.
//
// The standard error is the standard deviation of the replicate values times sqrt(K/(K−1)): for a
// linear statistic (the mean) the plain bootstrap variance is (K−1)/K times the unbiased one.
//
// Without per-block samples, a parametric bootstrap draws each bin independently from a Gaussian of
// its standard error. That ignores the correlation between bins (bins of a pair-sum C(ℓ) share the
// same frames) and is reported as such; it is a fallback, not the method of choice.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace grancorr::analyze {

// Per-block samples of one binned curve: blocks[k][b], all K rows of the same length.
using BlockSamples = std::vector<std::vector<double>>;

// A random-number stream (GSL MT19937) owned by one bootstrap.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  ~Rng();
  Rng(const Rng&) = delete;
  Rng& operator=(const Rng&) = delete;
  Rng(Rng&&) noexcept;
  Rng& operator=(Rng&&) noexcept;
  [[nodiscard]] std::size_t uniform_index(std::size_t n);  // in [0, n)
  [[nodiscard]] double gaussian(double sigma);             // N(0, σ²)
  [[nodiscard]] double uniform();                          // in [0, 1)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One curve as the bootstrap sees it: its mean, the standard error per bin, and (optionally) its
// per-block samples.
struct ResampleInput {
  const std::vector<double>* mean = nullptr;
  const std::vector<double>* se = nullptr;  // for the parametric fallback
  const BlockSamples* blocks = nullptr;     // null or empty: no block samples
  // Optional weight of each block (e.g. its frame count, when blocks differ in length): a replicate
  // is then the weighted mean of the drawn blocks. Null: equal weights.
  const std::vector<double>* block_weights = nullptr;
};

struct BootstrapOptions {
  std::size_t replicates = 400;
  std::uint64_t seed = 20261214;
  std::size_t min_blocks = 4;  // fewer blocks than this: the block bootstrap is not attempted
};

enum class BootstrapMethod { block, parametric, none };

// Replicate values of a statistic returning several numbers (or nothing when it does not apply to
// a replicate).
struct BootstrapResult {
  BootstrapMethod method = BootstrapMethod::none;
  std::size_t blocks = 0;                    // K, for the block method
  std::size_t requested = 0;                 // replicates drawn
  std::size_t succeeded = 0;                 // replicates where the statistic applied
  std::vector<std::vector<double>> samples;  // samples[s][r]: statistic s of successful replicate r
  // Standard error of statistic s (NaN with fewer than 2 successful replicates).
  [[nodiscard]] double standard_error(std::size_t s) const;
  // e.g. "block bootstrap, 20 blocks, 400 replicates (3 not applicable)"
  [[nodiscard]] std::string describe() const;
};

// The statistic sees the resampled curves, one per input, in the inputs' order.
using Statistic = std::function<std::optional<std::vector<double>>(const std::vector<std::vector<double>>&)>;

// Block bootstrap when every input has the same number K ≥ min_blocks of block samples of the right
// length; else the parametric bootstrap when every input has standard errors; else method none.
// Throws std::invalid_argument if block samples are given with inconsistent shapes.
BootstrapResult bootstrap(std::span<const ResampleInput> inputs, const Statistic& statistic,
                          const BootstrapOptions& options);

// Mean of the block rows chosen by `indices` (weighted by `weights[k]` when given).
std::vector<double> resampled_mean(const BlockSamples& blocks, std::span<const std::size_t> indices,
                                   const std::vector<double>* weights = nullptr);

// Standard error per bin from block samples: sd over blocks / sqrt(K).
std::vector<double> block_standard_errors(const BlockSamples& blocks);

std::string_view method_name(BootstrapMethod m) noexcept;

}  // namespace grancorr::analyze
