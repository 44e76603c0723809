#include "grancorr/analyze/stats/kde.hpp"
#include "grancorr/analyze/stats/gsl_errors_off.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace grancorr::analyze {

namespace {

constexpr double kernel_reach = 7.0;  // φ(7) ≈ 9e-12: truncation error far below binning error

double phi(double z) noexcept {
  return std::exp(-0.5 * z * z) * (0.5 * std::numbers::inv_sqrtpi * std::numbers::sqrt2);
}

void check_values(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("kernel density estimate: no data");
  for (double v : values) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument("kernel density estimate: values must be finite and >= 0 (got " + std::to_string(v) +
                                  ")");
    }
  }
}

std::size_t grid_size_for(double max_value, double grid_step) {
  return static_cast<std::size_t>(std::floor(max_value / grid_step)) + 2;
}

}  // namespace

double silverman_bandwidth(const std::vector<double>& sorted) {
  const std::size_t n = sorted.size();
  if (n < 2) throw std::invalid_argument("kernel density estimate: Silverman's rule needs at least 2 values");
  const double sd = gsl_stats_sd(sorted.data(), 1, n);
  const double iqr = gsl_stats_quantile_from_sorted_data(sorted.data(), 1, n, 0.75) -
                     gsl_stats_quantile_from_sorted_data(sorted.data(), 1, n, 0.25);
  double spread = std::min(sd, iqr / 1.349);
  if (!(spread > 0.0)) spread = sd;  // IQR 0 (many ties): fall back on s
  if (!(spread > 0.0)) throw std::invalid_argument("kernel density estimate: all values are equal, no bandwidth");
  return 0.9 * spread * std::pow(static_cast<double>(n), -0.2);
}

void ReflectedKde::bin(const std::vector<double>& values, std::size_t begin, std::size_t end, double grid_step,
                       std::vector<double>& counts) {
  const std::size_t last = counts.size() - 1;
  for (std::size_t k = begin; k < end; ++k) {
    const double u = values[k] / grid_step;
    const double g = std::floor(u);
    if (g >= static_cast<double>(last)) {
      counts[last] += 1.0;
      continue;
    }
    const auto gi = static_cast<std::size_t>(g);
    const double w = u - g;
    counts[gi] += 1.0 - w;
    counts[gi + 1] += w;
  }
}

ReflectedKde::ReflectedKde(const std::vector<double>& values, double bandwidth, double grid_step)
    : ReflectedKde(
          Binned{},
          [&] {
            check_values(values);
            if (!(grid_step > 0.0)) throw std::invalid_argument("kernel density estimate: grid step must be > 0");
            std::vector<double> c(grid_size_for(*std::max_element(values.begin(), values.end()), grid_step), 0.0);
            bin(values, 0, values.size(), grid_step, c);
            return c;
          }(),
          bandwidth, grid_step) {}

ReflectedKde ReflectedKde::from_counts(std::vector<double> counts, double bandwidth, double grid_step) {
  return ReflectedKde(Binned{}, std::move(counts), bandwidth, grid_step);
}

ReflectedKde::ReflectedKde(Binned, std::vector<double> counts, double bandwidth, double grid_step)
    : counts_(std::move(counts)), h_(bandwidth), delta_(grid_step) {
  if (!(h_ > 0.0) || !(delta_ > 0.0))
    throw std::invalid_argument("kernel density estimate: bandwidth and grid step must be > 0");
  if (counts_.size() < 2) throw std::invalid_argument("kernel density estimate: grid needs at least 2 points");
  n_ = 0.0;
  for (double c : counts_) n_ += c;
  if (!(n_ > 0.0)) throw std::invalid_argument("kernel density estimate: no data");
  reach_ = static_cast<std::size_t>(std::ceil(kernel_reach * h_ / delta_));
  table_.resize(reach_ + 1);
  for (std::size_t m = 0; m <= reach_; ++m) table_[m] = phi(static_cast<double>(m) * delta_ / h_) / (n_ * h_);
}

double ReflectedKde::operator()(double x) const {
  x = std::abs(x);
  const double inv = 1.0 / (n_ * h_);
  const auto last = static_cast<std::ptrdiff_t>(counts_.size()) - 1;
  const auto lo =
      std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(std::floor((x - kernel_reach * h_) / delta_)));
  const auto hi =
      std::min<std::ptrdiff_t>(last, static_cast<std::ptrdiff_t>(std::ceil((x + kernel_reach * h_) / delta_)));
  double s = 0.0;
  for (std::ptrdiff_t g = lo; g <= hi; ++g) {
    const double xg = static_cast<double>(g) * delta_;
    const double c = counts_[static_cast<std::size_t>(g)];
    if (c == 0.0) continue;
    s += c * (phi((x - xg) / h_) + phi((x + xg) / h_));
  }
  return s * inv;
}

std::vector<double> ReflectedKde::on_grid() const {
  const std::size_t size = counts_.size();
  std::vector<double> out(size, 0.0);
  for (std::size_t g = 0; g < size; ++g) {
    const double c = counts_[g];
    if (c == 0.0) continue;
    const std::size_t lo = g > reach_ ? g - reach_ : 0;
    const std::size_t hi = std::min(size - 1, g + reach_);
    for (std::size_t j = lo; j <= hi; ++j) out[j] += c * table_[j > g ? j - g : g - j];
    // Reflected image at −gδ reaches grid points j with j + g ≤ reach.
    for (std::size_t j = 0; j + g <= reach_ && j < size; ++j) out[j] += c * table_[j + g];
  }
  return out;
}

double ReflectedKde::mode() const {
  const std::vector<double> grid = on_grid();
  const auto j = static_cast<std::size_t>(std::max_element(grid.begin(), grid.end()) - grid.begin());
  if (j == 0 || j + 1 == grid.size()) return static_cast<double>(j) * delta_;
  const double a = static_cast<double>(j - 1) * delta_;
  const double m = static_cast<double>(j) * delta_;
  const double b = static_cast<double>(j + 1) * delta_;
  struct Ctx {
    const ReflectedKde* kde;
  } ctx{this};
  gsl_function fn;
  fn.function = [](double x, void* p) { return -(*static_cast<Ctx*>(p)->kde)(x); };
  fn.params = &ctx;
  const double fa = fn.function(a, &ctx), fm = fn.function(m, &ctx), fb = fn.function(b, &ctx);
  if (!(fm < fa && fm < fb)) return m;  // flat top at grid resolution: the grid point is the answer
  GslErrorsOff guard;
  std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> s(
      gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), &gsl_min_fminimizer_free);
  if (!s || gsl_min_fminimizer_set_with_values(s.get(), &fn, m, fm, a, fa, b, fb) != GSL_SUCCESS) return m;
  for (int it = 0; it < 100; ++it) {
    if (gsl_min_fminimizer_iterate(s.get()) != GSL_SUCCESS) break;
    const double lo = gsl_min_fminimizer_x_lower(s.get()), hi = gsl_min_fminimizer_x_upper(s.get());
    if (gsl_min_test_interval(lo, hi, 1e-6 * delta_, 0.0) == GSL_SUCCESS) break;
  }
  return gsl_min_fminimizer_x_minimum(s.get());
}

ModeEstimate estimate_mode(const std::vector<double>& values, const std::vector<std::size_t>& block_ends,
                           const KdeOptions& options) {
  check_values(values);
  const std::size_t n = values.size();
  if (n < 2) throw std::invalid_argument("kernel density estimate: needs at least 2 values");
  ModeEstimate r;
  r.n = n;
  std::vector<double> sorted(values);
  std::sort(sorted.begin(), sorted.end());
  r.bandwidth = options.bandwidth > 0.0 ? options.bandwidth : silverman_bandwidth(sorted);
  double delta = r.bandwidth / options.grid_per_bandwidth;
  const double vmax = sorted.back();
  std::size_t size = grid_size_for(vmax, delta);
  if (size > options.max_grid) {
    delta = vmax / static_cast<double>(options.max_grid - 2);
    size = grid_size_for(vmax, delta);
  }
  r.grid_step = delta;

  // Blocks: as given, or contiguous chunks when too few were given; at most 100 groups.
  std::vector<std::size_t> ends = block_ends;
  if (ends.empty()) ends.push_back(n);
  if (ends.back() != n)
    throw std::invalid_argument("kernel density estimate: block ends must finish at the sample size");
  for (std::size_t b = 1; b < ends.size(); ++b) {
    if (ends[b] < ends[b - 1]) throw std::invalid_argument("kernel density estimate: block ends must be ascending");
  }
  if (ends.size() < options.min_blocks) {
    const std::size_t chunks = std::min(options.min_blocks, n);
    ends.clear();
    for (std::size_t c = 1; c <= chunks; ++c) ends.push_back(c * n / chunks);
    r.blocks_were_chunks = true;
  }
  constexpr std::size_t max_groups = 100;
  if (ends.size() > max_groups) {
    std::vector<std::size_t> grouped;
    for (std::size_t g = 1; g <= max_groups; ++g) grouped.push_back(ends[g * ends.size() / max_groups - 1]);
    ends = grouped;
  }
  const std::size_t nb = ends.size();
  std::vector<std::vector<double>> block_counts(nb, std::vector<double>(size, 0.0));
  std::vector<double> block_sum(nb, 0.0), block_n(nb, 0.0);
  std::vector<double> counts(size, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t begin = b ? ends[b - 1] : 0;
    ReflectedKde::bin(values, begin, ends[b], delta, block_counts[b]);
    for (std::size_t k = begin; k < ends[b]; ++k) block_sum[b] += values[k];
    block_n[b] = static_cast<double>(ends[b] - begin);
    for (std::size_t g = 0; g < size; ++g) counts[g] += block_counts[b][g];
  }
  double total_sum = 0.0;
  for (double s : block_sum) total_sum += s;
  const double full_mean = total_sum / static_cast<double>(n);

  const auto kde = ReflectedKde::from_counts(counts, r.bandwidth, delta);
  r.mode = kde.mode();
  r.density_at_mode = kde(r.mode);
  r.density_at_zero = kde(0.0);
  r.at_zero = r.mode <= r.bandwidth;
  r.blocks = nb;

  r.ci_low = r.ci_high = r.bootstrap_sd = std::numeric_limits<double>::quiet_NaN();
  if (options.bootstrap > 0 && nb >= 2) {
    std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng(gsl_rng_alloc(gsl_rng_mt19937), &gsl_rng_free);
    gsl_rng_set(rng.get(), static_cast<unsigned long>(options.seed));
    std::vector<double> modes;
    modes.reserve(static_cast<std::size_t>(options.bootstrap));
    int zero = 0;
    std::vector<double> rep(size);
    for (int it = 0; it < options.bootstrap; ++it) {
      std::fill(rep.begin(), rep.end(), 0.0);
      double rs = 0.0, rn = 0.0;
      for (std::size_t k = 0; k < nb; ++k) {
        const std::size_t b = gsl_rng_uniform_int(rng.get(), static_cast<unsigned long>(nb));
        const auto& c = block_counts[b];
        for (std::size_t g = 0; g < size; ++g) rep[g] += c[g];
        rs += block_sum[b];
        rn += block_n[b];
      }
      if (!(rn > 0.0) || !(rs > 0.0)) continue;  // drew only empty blocks
      const double mode = ReflectedKde::from_counts(rep, r.bandwidth, delta).mode() * full_mean / (rs / rn);
      modes.push_back(mode);
      if (mode <= r.bandwidth) ++zero;
    }
    r.replicates = static_cast<int>(modes.size());
    if (modes.size() >= 2) {
      std::sort(modes.begin(), modes.end());
      const double alpha = 1.0 - options.confidence;
      r.ci_low = gsl_stats_quantile_from_sorted_data(modes.data(), 1, modes.size(), 0.5 * alpha);
      r.ci_high = gsl_stats_quantile_from_sorted_data(modes.data(), 1, modes.size(), 1.0 - 0.5 * alpha);
      r.bootstrap_sd = gsl_stats_sd(modes.data(), 1, modes.size());
      r.p_zero = static_cast<double>(zero) / static_cast<double>(modes.size());
    }
  }
  return r;
}

std::vector<double> kde_curve(const std::vector<double>& values, double bandwidth, double grid_step,
                              const std::vector<double>& points) {
  const ReflectedKde kde(values, bandwidth, grid_step);
  std::vector<double> out;
  out.reserve(points.size());
  for (double x : points) out.push_back(kde(x));
  return out;
}

}  // namespace grancorr::analyze
