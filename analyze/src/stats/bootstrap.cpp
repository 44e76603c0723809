#include "grancorr/analyze/stats/bootstrap.hpp"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "grancorr/formats/names.hpp"

namespace grancorr::analyze {

struct Rng::Impl {
  gsl_rng* r = nullptr;
};

Rng::Rng(std::uint64_t seed) : impl_(std::make_unique<Impl>()) {
  impl_->r = gsl_rng_alloc(gsl_rng_mt19937);
  if (!impl_->r) throw std::bad_alloc();
  // MT19937 takes an unsigned long seed; 0 would select GSL's default seed, so map it away.
  gsl_rng_set(impl_->r, static_cast<unsigned long>(seed == 0 ? 4357 : seed));
}
Rng::~Rng() {
  if (impl_ && impl_->r) gsl_rng_free(impl_->r);
}
Rng::Rng(Rng&&) noexcept = default;
Rng& Rng::operator=(Rng&& other) noexcept {
  if (this != &other) {
    if (impl_ && impl_->r) gsl_rng_free(impl_->r);
    impl_ = std::move(other.impl_);
  }
  return *this;
}
std::size_t Rng::uniform_index(std::size_t n) {
  return static_cast<std::size_t>(gsl_rng_uniform_int(impl_->r, static_cast<unsigned long>(n)));
}
double Rng::gaussian(double sigma) { return gsl_ran_gaussian(impl_->r, sigma); }
double Rng::uniform() { return gsl_rng_uniform(impl_->r); }

std::vector<double> resampled_mean(const BlockSamples& blocks, std::span<const std::size_t> indices,
                                   const std::vector<double>* weights) {
  if (blocks.empty() || indices.empty()) return {};
  std::vector<double> m(blocks.front().size(), 0.0);
  double wsum = 0;
  for (std::size_t k : indices) {
    const auto& row = blocks.at(k);
    const double wk = weights ? weights->at(k) : 1.0;
    wsum += wk;
    for (std::size_t b = 0; b < m.size(); ++b) m[b] += wk * row[b];
  }
  if (!(wsum > 0)) throw std::invalid_argument("resampled_mean: block weights sum to zero");
  const double inv = 1.0 / wsum;
  for (double& v : m) v *= inv;
  return m;
}

std::vector<double> block_standard_errors(const BlockSamples& blocks) {
  if (blocks.size() < 2) return {};
  const std::size_t n = blocks.front().size();
  const std::size_t K = blocks.size();
  std::vector<double> se(n, 0.0);
  std::vector<double> col(K);
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t k = 0; k < K; ++k) col[k] = blocks[k][b];
    se[b] = gsl_stats_sd(col.data(), 1, K) / std::sqrt(static_cast<double>(K));
  }
  return se;
}

double BootstrapResult::standard_error(std::size_t s) const {
  if (s >= samples.size() || samples[s].size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const auto& v = samples[s];
  // Dispersion of the replicates around their own mean (GSL's sd uses n−1).
  double sd = gsl_stats_sd(v.data(), 1, v.size());
  if (method == BootstrapMethod::block && blocks > 1) {
    sd *= std::sqrt(static_cast<double>(blocks) / static_cast<double>(blocks - 1));
  }
  return sd;
}

namespace {
constexpr formats::Named<BootstrapMethod> method_names[] = {
    {"block bootstrap", BootstrapMethod::block},
    {"parametric bootstrap (independent Gaussian bins)", BootstrapMethod::parametric},
    {"none", BootstrapMethod::none}};
}  // namespace

std::string_view method_name(BootstrapMethod m) noexcept { return formats::name_of(method_names, m); }

std::string BootstrapResult::describe() const {
  std::string s(method_name(method));
  if (method == BootstrapMethod::none) return s;
  if (method == BootstrapMethod::block) s += ", " + std::to_string(blocks) + " blocks";
  s += ", " + std::to_string(requested) + " replicates";
  if (succeeded < requested) s += " (" + std::to_string(requested - succeeded) + " not applicable)";
  return s;
}

BootstrapResult bootstrap(std::span<const ResampleInput> inputs, const Statistic& statistic,
                          const BootstrapOptions& options) {
  BootstrapResult result;
  if (inputs.empty() || options.replicates == 0) return result;

  // Which method: block samples of consistent shape in every input, else standard errors.
  bool have_blocks = true;
  std::size_t K = 0;
  for (const auto& in : inputs) {
    if (!in.mean) throw std::invalid_argument("bootstrap: an input has no mean curve");
    if (!in.blocks || in.blocks->empty()) {
      have_blocks = false;
      continue;
    }
    if (K == 0) K = in.blocks->size();
    if (in.blocks->size() != K)
      throw std::invalid_argument("bootstrap: curves resampled together have different block counts (" +
                                  std::to_string(K) + " and " + std::to_string(in.blocks->size()) + ")");
    if (in.block_weights && in.block_weights->size() != K)
      throw std::invalid_argument("bootstrap: " + std::to_string(in.block_weights->size()) + " block weights for " +
                                  std::to_string(K) + " blocks");
    for (const auto& row : *in.blocks)
      if (row.size() != in.mean->size())
        throw std::invalid_argument("bootstrap: a block sample has " + std::to_string(row.size()) +
                                    " bins, the curve " + std::to_string(in.mean->size()));
  }
  // The parametric fallback needs every error known: a NaN (e.g. corr with fewer than 2 blocks)
  // would otherwise enter as "no noise" and shrink the error to nothing.
  bool have_se = true;
  for (const auto& in : inputs) {
    if (!in.se || in.se->size() != in.mean->size()) {
      have_se = false;
      continue;
    }
    for (double v : *in.se) have_se = have_se && std::isfinite(v) && v >= 0;
  }

  if (have_blocks && K >= options.min_blocks) {
    result.method = BootstrapMethod::block;
    result.blocks = K;
  } else if (have_se) {
    result.method = BootstrapMethod::parametric;
  } else {
    return result;
  }

  Rng rng(options.seed);
  std::vector<std::size_t> idx(K);
  std::vector<std::vector<double>> curves(inputs.size());
  result.requested = options.replicates;
  for (std::size_t r = 0; r < options.replicates; ++r) {
    if (result.method == BootstrapMethod::block) {
      for (auto& i : idx) i = rng.uniform_index(K);
      for (std::size_t c = 0; c < inputs.size(); ++c)
        curves[c] = resampled_mean(*inputs[c].blocks, idx, inputs[c].block_weights);
    } else {
      for (std::size_t c = 0; c < inputs.size(); ++c) {
        const auto& m = *inputs[c].mean;
        const auto& se = *inputs[c].se;
        curves[c].resize(m.size());
        for (std::size_t b = 0; b < m.size(); ++b) curves[c][b] = m[b] + (se[b] > 0 ? rng.gaussian(se[b]) : 0.0);
      }
    }
    auto values = statistic(curves);
    if (!values) continue;
    if (result.samples.empty()) result.samples.resize(values->size());
    if (values->size() != result.samples.size())
      throw std::logic_error("bootstrap: the statistic changed its number of outputs");
    bool finite = true;
    for (double v : *values) finite = finite && std::isfinite(v);
    if (!finite) continue;
    for (std::size_t s = 0; s < values->size(); ++s) result.samples[s].push_back((*values)[s]);
    ++result.succeeded;
  }
  return result;
}

}  // namespace grancorr::analyze
