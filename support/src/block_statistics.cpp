#include "grancorr/support/block_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace grancorr::support {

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

double min_block_length(double tau_int) noexcept { return std::max(1.0, std::ceil(2.0 * tau_int)); }

BlockSeries::BlockSeries(std::size_t width, std::size_t max_blocks)
    : width_(width), max_blocks_(std::max<std::size_t>(max_blocks, 2)) {
  if (width == 0) throw std::invalid_argument("BlockSeries: width must be > 0");
}

double BlockSeries::frames() const noexcept { return std::accumulate(counts_.begin(), counts_.end(), 0.0); }

void BlockSeries::add(std::span<const double> v) {
  if (v.size() != width_) throw std::invalid_argument("BlockSeries::add: wrong width");
  if (counts_.empty() || counts_.back() >= base_) {
    if (counts_.size() >= max_blocks_) coarsen();
    if (counts_.empty() || counts_.back() >= base_) {
      counts_.push_back(0.0);
      sums_.resize(sums_.size() + width_, 0.0);
    }
  }
  double* s = sums_.data() + (counts_.size() - 1) * width_;
  for (std::size_t k = 0; k < width_; ++k) s[k] += v[k];
  counts_.back() += 1.0;
}

void BlockSeries::coarsen() {
  const std::size_t n = counts_.size();
  const std::size_t m = (n + 1) / 2;
  for (std::size_t b = 0; b < m; ++b) {
    const std::size_t a0 = 2 * b;
    const std::size_t a1 = 2 * b + 1;
    double* dst = sums_.data() + b * width_;
    const double* s0 = sums_.data() + a0 * width_;
    if (dst != s0) std::copy(s0, s0 + width_, dst);
    double c = counts_[a0];
    if (a1 < n) {
      const double* s1 = sums_.data() + a1 * width_;
      for (std::size_t k = 0; k < width_; ++k) dst[k] += s1[k];
      c += counts_[a1];
    }
    counts_[b] = c;
  }
  counts_.resize(m);
  sums_.resize(m * width_);
  base_ *= 2.0;
}

void BlockSeries::merge(const BlockSeries& later) {
  if (later.counts_.empty()) return;
  if (width_ == 0) {
    *this = later;
    return;
  }
  if (later.width_ != width_) throw std::invalid_argument("BlockSeries::merge: different widths");
  sums_.insert(sums_.end(), later.sums_.begin(), later.sums_.end());
  counts_.insert(counts_.end(), later.counts_.begin(), later.counts_.end());
  base_ = std::max(base_, later.base_);
  while (counts_.size() > max_blocks_) coarsen();
}

double integrated_autocorrelation_time(std::span<const double> x, double c) {
  const std::size_t n = x.size();
  if (n < 4) return 0.5;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  double c0 = 0.0;
  for (double v : x) c0 += (v - mean) * (v - mean);
  c0 /= static_cast<double>(n);
  if (!(c0 > 0.0) || !std::isfinite(c0)) return 0.5;
  double tau = 0.5;
  for (std::size_t t = 1; t < n / 2; ++t) {
    double ct = 0.0;
    for (std::size_t i = 0; i + t < n; ++i) ct += (x[i] - mean) * (x[i + t] - mean);
    ct /= static_cast<double>(n);
    tau += ct / c0;
    if (static_cast<double>(t) >= c * tau) break;
  }
  return std::max(tau, 0.5);
}

BlockGroups group_blocks(const BlockSeries& series, double target_length) {
  BlockGroups g;
  const std::size_t w = series.width();
  std::vector<double> cur(w, 0.0);
  double cur_frames = 0.0;
  for (std::size_t b = 0; b < series.blocks(); ++b) {
    const auto s = series.block_sum(b);
    for (std::size_t k = 0; k < w; ++k) cur[k] += s[k];
    cur_frames += series.block_frames(b);
    if (cur_frames >= target_length) {
      g.sums.push_back(cur);
      g.frames.push_back(cur_frames);
      std::fill(cur.begin(), cur.end(), 0.0);
      cur_frames = 0.0;
    }
  }
  if (cur_frames > 0.0) {
    if (!g.frames.empty() && cur_frames < 0.5 * target_length) {
      for (std::size_t k = 0; k < w; ++k) g.sums.back()[k] += cur[k];
      g.frames.back() += cur_frames;
    } else {
      g.sums.push_back(cur);
      g.frames.push_back(cur_frames);
    }
  }
  return g;
}

JackknifeResult jackknife(const BlockGroups& groups,
                          const std::function<void(std::span<const double>, std::vector<double>&)>& f) {
  JackknifeResult r;
  if (groups.size() == 0) return r;
  const std::size_t w = groups.sums.front().size();
  std::vector<double> total(w, 0.0);
  for (const auto& s : groups.sums)
    for (std::size_t k = 0; k < w; ++k) total[k] += s[k];
  f(total, r.value);
  const std::size_t G = groups.size();
  r.error.assign(r.value.size(), std::numeric_limits<double>::quiet_NaN());
  if (G < 2) return r;
  std::vector<std::vector<double>> loo(G);
  std::vector<double> t(w);
  for (std::size_t g = 0; g < G; ++g) {
    for (std::size_t k = 0; k < w; ++k) t[k] = total[k] - groups.sums[g][k];
    f(t, loo[g]);
  }
  const double Gd = static_cast<double>(G);
  for (std::size_t k = 0; k < r.value.size(); ++k) {
    double m = 0.0;
    for (std::size_t g = 0; g < G; ++g) m += loo[g][k];
    m /= Gd;
    double v = 0.0;
    for (std::size_t g = 0; g < G; ++g) v += (loo[g][k] - m) * (loo[g][k] - m);
    r.error[k] = std::sqrt((Gd - 1.0) / Gd * v);
  }
  return r;
}

BlockGroups block_groups_for(const BlockSeries& series, double tau_int, std::size_t frames, BlockErrorInfo& info) {
  info.tau_int = tau_int;
  info.target_length = min_block_length(tau_int);
  info.stored_base_length = series.base_length();
  BlockGroups groups = group_blocks(series, std::max(info.target_length, series.base_length()));
  info.n_blocks = groups.size();
  info.block_length = static_cast<double>(frames) / static_cast<double>(std::max<std::size_t>(1, groups.size()));
  return groups;
}

}  // namespace grancorr::support
