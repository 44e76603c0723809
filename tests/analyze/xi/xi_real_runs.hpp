#pragma once
// The curves of a /corr group as the xi command builds them (corr_curves.hpp: C or C_pair with its
// block means, S(k) when stored), for the tests and the bench program that apply the estimators to
// real runs.
#include <optional>
#include <string>

#include "grancorr/analyze/xi/corr_curves.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"

namespace xi_real {

inline grancorr::analyze::Curve c_of_l(const grancorr::formats::CorrResults& corr, bool pair = false) {
  return grancorr::analyze::curve_from_corr(corr, pair);
}

inline std::optional<grancorr::analyze::Curve> s_of_k(const grancorr::formats::CorrResults& corr) {
  return grancorr::analyze::structure_factor_from_corr(corr);
}

inline grancorr::formats::CorrResults read(const std::string& file) {
  return grancorr::formats::read_corr(grancorr::formats::ResultsReader(file));
}

}  // namespace xi_real
