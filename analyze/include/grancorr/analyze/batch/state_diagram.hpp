#pragma once
// Quantities derived across the runs of a batch: per (e, μ) group, the network
// transition ν_bc where ξ/ξ_el crosses 1.25 (seed paper), and ν_c from the divergence of ξ,
// ξ = A (ν_c − ν)^(−α). Plain data in, plain data out; no files.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace grancorr::analyze {

// One run's point of the state diagram. Points with a non-finite ν, value or error are ignored.
struct StatePoint {
  double e = 0, mu = 0, nu = 0;
  double xi_ratio = std::numeric_limits<double>::quiet_NaN(), xi_ratio_err = std::numeric_limits<double>::quiet_NaN();
  double xi = std::numeric_limits<double>::quiet_NaN(), xi_err = std::numeric_limits<double>::quiet_NaN();
};

struct TransitionEstimate {
  double e = 0, mu = 0;
  double nu_bc = std::numeric_limits<double>::quiet_NaN();
  double nu_bc_err = std::numeric_limits<double>::quiet_NaN();
  std::size_t points = 0;     // usable points of the group
  std::size_t crossings = 0;  // upward crossings of the threshold along ν (the lowest is reported)
};

struct DivergenceEstimate {
  double e = 0, mu = 0;
  double nu_c = std::numeric_limits<double>::quiet_NaN(), nu_c_err = std::numeric_limits<double>::quiet_NaN();
  double alpha = std::numeric_limits<double>::quiet_NaN(), alpha_err = std::numeric_limits<double>::quiet_NaN();
  double amplitude = std::numeric_limits<double>::quiet_NaN(), amplitude_err = std::numeric_limits<double>::quiet_NaN();
  double chi2 = std::numeric_limits<double>::quiet_NaN();
  double chi2_dof = std::numeric_limits<double>::quiet_NaN();  // χ²/(points − 3), the fit quality
  std::size_t points = 0;  // network-regime points used in the fit (ξ/ξ_el ≥ threshold)
  std::string note;        // why there is no estimate (too few points, no convergence, ν_c or α not
                           // constrained), empty when there is
};

// Groups by exact (e, μ), in order of first appearance.
std::vector<std::vector<StatePoint>> group_by_e_mu(const std::vector<StatePoint>& points);

// ν where the piecewise-linear interpolant of ξ/ξ_el over ν (GSL gsl_interp, linear) first crosses
// `threshold` upwards (root by GSL Brent on the bracketing interval ν_i < ν_{i+1}, where it is the
// exact linear crossing).
// Its error propagates the independent errors s_i, s_{i+1} of the two ratios r_i, r_{i+1} (first
// order): with a = r_i, b = r_{i+1}, c = threshold,
//   var ν_bc = (ν_{i+1} − ν_i)² [(c − b)² s_i² + (c − a)² s_{i+1}²] / (b − a)⁴.
// Equal ν within a group are averaged (ratio mean, error combined as for a mean).
TransitionEstimate transition_crossing(const std::vector<StatePoint>& group, double threshold = 1.25);

// Weighted nonlinear least squares (GSL multifit_nlinear, trust region) of ξ = A (ν_c − ν)^(−α)
// over the network-regime points only (ξ/ξ_el ≥ `threshold`, the regime boundary of ν_bc): in the
// binary-collision regime ξ → ξ_el does not diverge, and fitting the law through those points
// drives α → 0 and ν_c → max ν. Weights 1/xi_err², parametrised A = e^a, ν_c = max ν + e^u so that
// ν_c stays above every point; errors from the covariance (not rescaled by χ²/dof: the ξ errors
// are taken as given; χ²/dof is reported), mapped back to ν_c and A by the chain rule.
// No estimate (NaN and a note) when fewer than 4 network points (3 parameters), when the fit does
// not converge, when the gap ν_c − max ν is not larger than its standard error (the data do not
// bound ν_c away from the last point), or when α < 2 σ_α (no significant divergence).
DivergenceEstimate divergence_fit(const std::vector<StatePoint>& group, double threshold = 1.25);

}  // namespace grancorr::analyze
