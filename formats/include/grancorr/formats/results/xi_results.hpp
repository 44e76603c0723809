#pragma once
// The /xi group of a results file (FORMAT.md, "Results files"): the correlation lengths that
// `grancorr-analyze xi` estimates from /corr, one entry per estimator, with ξ/ξ_el and the regime
// when an elastic reference was given.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::formats {

// ξ/ξ_el and the regime (with --xi-el).
struct XiRatioResult {
  double xi_el = 0.0, xi_el_standard_error = 0.0;
  double ratio_to_xi_el = 0.0, ratio_standard_error = 0.0;
  std::string regime;  // binary-collision or network
  friend bool operator==(const XiRatioResult&, const XiRatioResult&) = default;
};

// One estimator: the group /xi/NAME.
struct XiEstimatorResult {
  std::string name;  // integral_ratio, envelope, damped_oscillation, ornstein_zernike, second_moment
  bool applicable = false;
  double value = std::numeric_limits<double>::quiet_NaN();           // ξ, length; NaN when not applicable
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // block bootstrap
  double fit_standard_error = std::numeric_limits<double>::quiet_NaN();
  double chi2 = std::numeric_limits<double>::quiet_NaN();
  double dof = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN();
  double range_min = std::numeric_limits<double>::quiet_NaN();  // ℓ (or k) range used
  double range_max = std::numeric_limits<double>::quiet_NaN();
  std::int64_t replicates = 0, replicates_applicable = 0, points = 0;
  std::string not_applicable;  // why, when not applicable; "" otherwise
  std::string rule;            // integration rule or model, and how the range was chosen
  std::string error_method;
  // Other numbers of the estimator (attributes beyond the fixed ones); read back in name order.
  std::vector<std::pair<std::string, double>> details;
  std::optional<XiRatioResult> ratio;
  friend bool operator==(const XiEstimatorResult&, const XiEstimatorResult&) = default;
};

struct XiResults {
  std::string source;        // the /corr dataset the estimates came from
  std::string xi_el_source;  // "" without --xi-el
  double regime_threshold = 0.0;
  std::vector<XiEstimatorResult> estimators;  // in the order of /xi/estimators
  // ξ of the integral ratio against its cutoff ℓ_max; both empty when not written.
  std::vector<double> cutoff_scan_lmax, cutoff_scan_xi;

  [[nodiscard]] const XiEstimatorResult* find(std::string_view name) const noexcept;
  friend bool operator==(const XiResults&, const XiResults&) = default;
};

// Creates (replacing) /xi with its provenance, and the summary columns /xi/values and
// /xi/standard_errors from the estimators.
void write(ResultsWriter& w, const Provenance& provenance, const XiResults& r);
XiResults read_xi(const ResultsReader& r);

}  // namespace grancorr::formats
