#include "grancorr/analyze/xi/corr_curves.hpp"

#include <cstddef>
#include <vector>

namespace grancorr::analyze {

namespace {

// Rows [G][n] of a flat block dataset.
BlockSamples block_rows(const std::vector<double>& flat, std::size_t G, std::size_t n) {
  BlockSamples rows(G, std::vector<double>(n));
  for (std::size_t k = 0; k < G; ++k)
    for (std::size_t i = 0; i < n; ++i) rows[k][i] = flat[k * n + i];
  return rows;
}

}  // namespace

Curve curve_from_corr(const formats::CorrResults& corr, bool pair) {
  Curve c;
  c.x = corr.l_centers;
  c.edges = corr.l_edges;
  const auto& est = pair ? corr.C_pair : corr.C;
  c.y = est.value;
  c.se = est.error;
  if (corr.blocks) {
    c.blocks = block_rows(pair ? corr.blocks->C_pair : corr.blocks->C, corr.blocks->frames.size(), c.x.size());
    c.block_weights = pair ? corr.blocks->frames : corr.blocks->weight;
  }
  c = without_empty_bins(c, corr.pair_count.value);  // e.g. fft below the grid spacing (FORMAT.md)
  c.validate(formats::dataset_path(pair ? formats::CorrQuantity::C_pair : formats::CorrQuantity::C));
  return c;
}

std::optional<Curve> structure_factor_from_corr(const formats::CorrResults& corr) {
  if (!corr.sk) return std::nullopt;
  const auto& sk = *corr.sk;
  Curve s;
  s.x = sk.k_centers;
  s.edges = sk.k_edges;
  s.y = sk.S;
  s.se = sk.S_err;
  if (!sk.block_S.empty() && corr.blocks) {
    s.blocks = block_rows(sk.block_S, corr.blocks->frames.size(), s.x.size());
    s.block_weights = corr.blocks->frames;
  }
  s = without_empty_bins(s, sk.modes);
  s.validate(formats::dataset_path(formats::CorrQuantity::S));
  return s;
}

}  // namespace grancorr::analyze
