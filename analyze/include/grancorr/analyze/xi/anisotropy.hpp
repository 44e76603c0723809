#pragma once
// Angular anisotropy of the correlation length, Eq. 5 of the seed paper:
//     ξ(θ)/⟨ξ⟩ = 1 − a0 sin 2(θ − θ0)
// ξ(θ_j) is estimated in every angular bin of C(ℓ,θ) by one estimator (default the integral
// ratio), ⟨ξ⟩ is the mean over the (equal-width) bins, and the fit is linear least squares in
// u = a0 cos 2θ0, v = a0 sin 2θ0 (ξ/⟨ξ⟩ − 1 = −u sin 2θ + v cos 2θ), weighted by the bootstrap
// variances of ξ(θ_j)/⟨ξ⟩. The next π-periodic harmonics (cos 2nθ, sin 2nθ, n = 2, 3, …) are fitted
// too, to show whether two Fourier terms suffice. Errors: a joint block bootstrap over frame
// blocks (all angular bins resampled with the same blocks), the whole chain ξ(θ) → ratio → fit
// re-applied to every replicate. θ is measured from the flow direction x̂, in [0, π); the
// compressional axis of a simple shear with γ̇ > 0 is θ = 3π/4, and Eq. 5 with θ0 = 0 puts the
// maximum of ξ exactly there (θ_max = θ0 + 3π/4 mod π).
#include <optional>
#include <string>
#include <vector>

#include "grancorr/analyze/xi/xi_estimators.hpp"

namespace grancorr::analyze {

inline constexpr double compressional_axis = 2.356194490192344929;  // 3π/4

struct AngularCorrelation {
  std::vector<double> theta;  // nθ bin centres, equal widths, in [0, π)
  std::vector<Curve> curves;  // C(ℓ, θ_j): same ℓ bins; block samples (if any) from the same blocks
};

struct AnisotropyOptions {
  Estimator estimator = Estimator::integral_ratio;
  XiOptions xi;       // range and noise options of the estimator (its own bootstrap is not used)
  int harmonics = 3;  // highest n of the extended fit (limited to (nθ − 1)/2)
};

// One π-periodic Fourier term c_n cos 2nθ + s_n sin 2nθ of ξ(θ)/⟨ξ⟩.
struct Harmonic {
  int n = 0;
  double cos_coef = 0, sin_coef = 0;
  double amplitude = 0;     // hypot(c_n, s_n)
  double amplitude_se = 0;  // bootstrap
  [[nodiscard]] double significance() const { return amplitude_se > 0 ? amplitude / amplitude_se : 0.0; }
};

struct AnisotropyResult {
  std::string not_applicable;  // non-empty: no numbers below are meaningful
  std::string error_method;
  std::vector<double> theta;
  std::vector<XiEstimate> xi;           // per bin; standard_error from the joint bootstrap
  std::vector<double> ratio, ratio_se;  // ξ(θ_j)/⟨ξ⟩
  double mean_xi = 0, mean_xi_se = 0;
  // Eq. 5
  double a0 = 0, a0_se = 0, a0_fit_se = 0;              // bootstrap / fit covariance
  double theta0 = 0, theta0_se = 0, theta0_fit_se = 0;  // θ0 in (−π/2, π/2]
  double chi2 = 0, dof = 0, p_value = 0;                // of the Eq. 5 fit, bootstrap σ
  // Extended fit: harmonics n = 1..N (n = 1 is the Eq. 5 term, unconstrained offset).
  std::vector<Harmonic> harmonics;
  double extended_chi2 = 0, extended_dof = 0, extended_p_value = 0;
  // Where ξ is largest
  double theta_max = 0, theta_max_se = 0;  // from the fit: θ0 + 3π/4 mod π, in [0, π)
  double theta_max_bin = 0;                // centre of the bin with the largest ξ
  double compression_offset = 0;           // θ_max − 3π/4 wrapped into (−π/2, π/2]
  [[nodiscard]] bool applicable() const noexcept { return not_applicable.empty(); }
};

// Throws std::invalid_argument on inconsistent input (sizes, θ outside [0, π), too few bins).
AnisotropyResult anisotropy(const AngularCorrelation& c, const AnisotropyOptions& options);

// The weighted linear fit of Eq. 5 on given ratios y_j ± σ_j (σ ≤ 0 or NaN: equal weights).
struct Eq5Fit {
  bool ok = false;
  double u = 0, v = 0;  // a0 cos 2θ0, a0 sin 2θ0
  double cov_uu = 0, cov_uv = 0, cov_vv = 0;
  double a0 = 0, theta0 = 0, a0_se = 0, theta0_se = 0;  // delta method from the covariance
  double chi2 = 0;
};
Eq5Fit fit_eq5(const std::vector<double>& theta, const std::vector<double>& y, const std::vector<double>& sigma);

// Wraps an angle into (−π/2, π/2] (angles of axes are defined modulo π).
double wrap_half_pi(double a) noexcept;

}  // namespace grancorr::analyze
