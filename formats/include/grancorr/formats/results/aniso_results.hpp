#pragma once
// The /aniso group of a results file (FORMAT.md, "Results files"): the angular dependence ξ(θ)
// of the correlation length that `grancorr-analyze aniso` estimates from /corr, and the fit of
// ξ(θ)/⟨ξ⟩ = 1 − a0 sin 2(θ − θ0) with higher harmonics.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::formats {

// One harmonic n of the extended fit: cos 2nθ and sin 2nθ coefficients.
struct AnisoHarmonic {
  std::int64_t n = 0;
  double cos_coef = 0.0, sin_coef = 0.0;
  double amplitude = 0.0, amplitude_se = 0.0;
  friend bool operator==(const AnisoHarmonic&, const AnisoHarmonic&) = default;
};

// The fit, present when the anisotropy is applicable (every ξ(θ) estimated).
struct AnisoFit {
  std::vector<double> ratio, ratio_se;  // [n_theta] ξ(θ)/⟨ξ⟩
  double mean_xi = 0.0, mean_xi_se = 0.0;
  double a0 = 0.0, a0_se = 0.0, a0_fit_se = 0.0;
  double theta0 = 0.0, theta0_se = 0.0, theta0_fit_se = 0.0;  // radians
  double chi2 = 0.0, dof = 0.0, p_value = 0.0;
  double extended_chi2 = 0.0, extended_dof = 0.0, extended_p_value = 0.0;
  double theta_max = 0.0, theta_max_se = 0.0, theta_max_bin = 0.0;  // radians
  double compression_offset = 0.0;                                  // theta_max − 3π/4
  std::vector<AnisoHarmonic> harmonics;
  friend bool operator==(const AnisoFit&, const AnisoFit&) = default;
};

struct AnisoResults {
  std::vector<double> theta;  // [n_theta] bin centres, radians
  // ξ(θ) per angle bin, [m]: every bin (m = n_theta), or the bins up to the first one where the
  // estimator does not apply (m ≤ n_theta; its ξ is NaN, its reason in xi_not_applicable).
  std::vector<double> xi, xi_se;
  std::vector<std::string> xi_not_applicable;  // [m]; "" where applicable
  // Text (string datasets of /aniso/info).
  std::string estimator, source, not_applicable, error_method, blocks, model;
  std::optional<AnisoFit> fit;  // attribute applicable = 1 exactly when present
  friend bool operator==(const AnisoResults&, const AnisoResults&) = default;
};

void write(ResultsWriter& w, const Provenance& provenance, const AnisoResults& r);
AnisoResults read_aniso(const ResultsReader& r);

}  // namespace grancorr::formats
