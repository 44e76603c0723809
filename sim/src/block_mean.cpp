#include "grancorr/sim/block_mean.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grancorr::sim {

MeanWithError block_mean(std::span<const double> series, std::size_t blocks) {
  const std::size_t n = series.size();
  if (blocks < 2) throw std::invalid_argument("block_mean: blocks = " + std::to_string(blocks) + ": must be >= 2");
  if (n < blocks)
    throw std::invalid_argument("block_mean: " + std::to_string(n) + " values for " + std::to_string(blocks) +
                                " blocks: need at least one value per block");
  double total = 0.0;
  for (const double v : series) {
    if (!std::isfinite(v)) throw std::invalid_argument("block_mean: the series holds a non-finite value");
    total += v;
  }
  const double mean = total / static_cast<double>(n);
  // Block b covers [b n / B, (b+1) n / B): lengths differ by at most one.
  double weighted = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t lo = b * n / blocks, hi = (b + 1) * n / blocks;
    double s = 0.0;
    for (std::size_t i = lo; i < hi; ++i) s += series[i] - mean;  // centred: no cancellation
    const auto len = static_cast<double>(hi - lo);
    weighted += s * s / len;  // L_b (m_b − m)²
  }
  const double var = weighted / (static_cast<double>(blocks - 1) * static_cast<double>(n));
  return {mean, std::sqrt(var), blocks};
}

MeanWithError pooled_mean(std::span<const MeanWithError> parts) {
  if (parts.empty()) throw std::invalid_argument("pooled_mean: no estimates to pool");
  double m = 0.0, e2 = 0.0;
  std::size_t blocks = 0;
  for (const auto& p : parts) {
    m += p.mean;
    e2 += p.error * p.error;
    blocks += p.blocks;
  }
  const auto k = static_cast<double>(parts.size());
  return {m / k, std::sqrt(e2) / k, blocks};
}

double scatter_error(std::span<const MeanWithError> parts) {
  const std::size_t k = parts.size();
  if (k < 2) return std::numeric_limits<double>::quiet_NaN();
  double m = 0.0;
  for (const auto& p : parts) m += p.mean;
  m /= static_cast<double>(k);
  double s2 = 0.0;
  for (const auto& p : parts) s2 += (p.mean - m) * (p.mean - m);
  return std::sqrt(s2 / static_cast<double>(k * (k - 1)));
}

}  // namespace grancorr::sim
