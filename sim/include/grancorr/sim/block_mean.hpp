#pragma once
// The mean of a time series of a sheared run with its standard error from contiguous blocks.
// Successive steps are correlated (over a fraction of a unit of strain), so the naive σ/√n is far
// too small; the means of blocks much longer than the correlation time are nearly independent,
// and their scatter gives the error of the mean. The simulator's benchmarks use this (sim may not
// use analyze's BlockSeries); pooled_mean() joins independent runs, e.g. several seeds.
#include <cstddef>
#include <span>

namespace grancorr::sim {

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

}  // namespace grancorr::sim
