#pragma once
// The curves of a /corr group as the xi command builds them (C or C_pair with its block means,
// S(k) when stored), for the tests and the bench program that apply the estimators to real runs.
#include <optional>
#include <string>
#include <vector>

#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"

namespace xi_real {

inline grancorr::analyze::Curve c_of_l(const grancorr::formats::CorrResults& corr, bool pair = false) {
  grancorr::analyze::Curve c;
  c.x = corr.l_centers;
  c.edges = corr.l_edges;
  const auto& est = pair ? corr.C_pair : corr.C;
  c.y = est.value;
  c.se = est.error;
  if (corr.blocks) {
    const auto& b = pair ? corr.blocks->C_pair : corr.blocks->C;
    const std::size_t n = c.x.size(), G = corr.blocks->frames.size();
    c.blocks.assign(G, std::vector<double>(n));
    for (std::size_t k = 0; k < G; ++k)
      for (std::size_t i = 0; i < n; ++i) c.blocks[k][i] = b[k * n + i];
    c.block_weights = corr.blocks->frames;
  }
  c = grancorr::analyze::without_empty_bins(c, corr.pair_count.value);
  c.validate("/corr");
  return c;
}

inline std::optional<grancorr::analyze::Curve> s_of_k(const grancorr::formats::CorrResults& corr) {
  if (!corr.sk) return std::nullopt;
  const auto& sk = *corr.sk;
  grancorr::analyze::Curve s;
  s.x = sk.k_centers;
  s.edges = sk.k_edges;
  s.y = sk.S;
  s.se = sk.S_err;
  if (!sk.block_S.empty() && corr.blocks) {
    const std::size_t n = s.x.size(), G = corr.blocks->frames.size();
    s.blocks.assign(G, std::vector<double>(n));
    for (std::size_t k = 0; k < G; ++k)
      for (std::size_t i = 0; i < n; ++i) s.blocks[k][i] = sk.block_S[k * n + i];
    s.block_weights = corr.blocks->frames;
  }
  s = grancorr::analyze::without_empty_bins(s, sk.modes);
  s.validate("/corr/sk");
  return s;
}

inline grancorr::formats::CorrResults read(const std::string& file) {
  return grancorr::formats::read_corr(grancorr::formats::ResultsReader(file));
}

}  // namespace xi_real
