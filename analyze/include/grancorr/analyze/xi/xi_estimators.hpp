#pragma once
// Correlation-length estimators of a binned force correlation C(ℓ) (or, for Ornstein–Zernike, of
// the force structure factor S(k)). One function per estimator, all with the same signature and
// the same result struct; docs/analyses/xi.md states each definition, rule and range.
//
//   integral_ratio      ξ = ∫ℓC dℓ / ∫C dℓ (Eq. 3 of the seed paper), midpoint rule on the bins
//   envelope            −1/slope of a weighted straight-line fit of log|C| through its envelope
//   damped_oscillation  C = A e^(−ℓ/ξ) cos(2πℓ/λ + φ), weighted nonlinear least squares (GSL)
//   ornstein_zernike    S(k) = S0/(1 + k²ξ²) (+ background B), weighted nonlinear least squares
//   second_moment       ξ = sqrt(∫ℓ²C dℓ / (2∫C dℓ)), midpoint rule on the bins
//
// Every estimate carries a standard error from a block bootstrap over frame blocks (the whole
// estimator, including its choice of points, re-applied to each resampled curve within the range
// fixed on the data), a goodness of fit where it fits, and the range used. An estimator that does
// not apply returns no value and says why.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grancorr/analyze/stats/bootstrap.hpp"

namespace grancorr::analyze {

// A binned curve: C(ℓ) with x = ℓ (bin centres), or S(k) with x = k.
struct Curve {
  std::vector<double> x;              // n bin centres, increasing
  std::vector<double> edges;          // n+1 bin edges; empty: midpoints between centres (ends mirrored, ≥ 0)
  std::vector<double> y;              // n values
  std::vector<double> se;             // n standard errors (> 0 and finite where the bin is usable)
  BlockSamples blocks;                // optional per-block samples of y, [K][n], for the block bootstrap
  std::vector<double> block_weights;  // optional, K: frames per block (blocks of unequal length)

  // Throws std::invalid_argument (one line naming `what`) on inconsistent sizes, non-increasing
  // centres or edges, or non-finite values.
  void validate(const std::string& what) const;
  // The bin edges (given or derived).
  [[nodiscard]] std::vector<double> bin_edges() const;
};

// The curve without its empty bins: count 0 and a non-finite value (FORMAT.md: a /corr bin without
// any pair or that no FFT grid lag reaches, an S(k) bin without modes). Nothing was measured
// there, so the estimators skip them; any other non-finite value is still refused by validate().
// A gap inside the curve is shared between its neighbours (their edges meet in its middle), so
// the kept bins still tile the range; edges at the two ends are kept as they were.
[[nodiscard]] Curve without_empty_bins(const Curve& c, const std::vector<double>& count);

enum class Estimator { integral_ratio, envelope, damped_oscillation, ornstein_zernike, second_moment };
inline constexpr Estimator all_estimators[] = {Estimator::integral_ratio, Estimator::envelope,
                                               Estimator::damped_oscillation, Estimator::ornstein_zernike,
                                               Estimator::second_moment};

[[nodiscard]] std::string_view estimator_name(Estimator e) noexcept;  // "integral_ratio", ...
// Accepts the names above and the short forms ratio, env, osc, oz, m2; throws std::invalid_argument.
[[nodiscard]] Estimator parse_estimator(std::string_view name);
// "all" or a comma-separated list; throws std::invalid_argument naming the bad word.
[[nodiscard]] std::vector<Estimator> parse_estimator_list(std::string_view list);
// Whether the estimator reads S(k) (Ornstein–Zernike) rather than C(ℓ).
[[nodiscard]] constexpr bool uses_structure_factor(Estimator e) noexcept { return e == Estimator::ornstein_zernike; }

// How the upper end of the ℓ range is chosen when x_max is not given.
enum class LmaxRule {
  all,    // every bin up to the last one (the ℓ_max of the correlation analysis)
  noise,  // beyond the contact shell (if any), up to the last bin before the first window of
          // noise_run consecutive bins that are quiet: each |C| ≤ noise_sigma·se and also their
          // sum within noise_sigma standard errors of zero (a tail of small but coherent C goes on)
};
[[nodiscard]] std::string_view lmax_rule_name(LmaxRule r) noexcept;
[[nodiscard]] LmaxRule parse_lmax_rule(std::string_view s);

// The contact shell of a C(ℓ) of hard grains: no pair is closer than the smallest contact
// distance, so C starts with bins holding no signal, then the pairs in contact make a lobe that
// ends abruptly at the largest contact distance. Its structure is the grains' size distribution,
// not a decay of correlations, so the fitting estimators start beyond it. Found from the data
// (docs/analyses/xi.md): a shell exists when the first usable bin (se > 0) starts at
// ℓ_c ≥ 5 bin widths; its peak is the largest significant |C| in [ℓ_c, 2ℓ_c]; its edge is the first
// bin after the peak with |C| ≤ |C_peak|/20, or starting 3 bins within the noise (each and their
// sum within noise_sigma·se), or ≤ 1/3 of the bin before by more than the noise; the shell ends one
// bin after the edge bin (or at 2ℓ_c when no edge is found).
struct ContactShell {
  bool found = false;
  std::size_t first_bin = 0;  // first usable bin (ℓ_c)
  std::size_t peak_bin = 0;   // largest significant |C| of the shell
  std::size_t after_bin = 0;  // first bin beyond the shell (== x.size(): none left)
  double start = 0, end = 0;  // ℓ_c and the shell's upper end
  std::string rule;           // one line: what was found
};
[[nodiscard]] ContactShell contact_shell(const Curve& c, double noise_sigma = 3.0);

struct XiOptions {
  // Range of x (ℓ, or k for Ornstein–Zernike) used; NaN: the estimator's default (docs/analyses/xi.md).
  // A bin is used when its centre lies in [x_min, x_max].
  double x_min = std::numeric_limits<double>::quiet_NaN();
  double x_max = std::numeric_limits<double>::quiet_NaN();
  LmaxRule lmax_rule = LmaxRule::all;
  double noise_sigma = 3.0;    // noise floor of |C| in units of its standard error
  std::size_t noise_run = 10;  // for LmaxRule::noise
  std::size_t min_points = 4;  // fewer usable points than this: not applicable
  // Envelope and damped oscillation start beyond the contact shell (when x_min is not given), and
  // the noise rule searches beyond it; false: from the largest significant |C| as before.
  bool skip_contact_shell = true;
  // Integral ratio and second moment: not applicable when the value changes by more than this
  // (relative) between the cutoffs 3ℓ_max/4 and ℓ_max. A truncated exponential never changes by
  // more than 25 % (the limit L → 0, where ξ(L) → L/2), and noise in the tail moves it by tens of
  // per cent (test_xi_coverage), so 0.5 declines only a ratio that is not a decay length at all:
  // C changing sign or not decayed within the box (the paper's "ξ too large to be measured"),
  // and only when the last quarter's ∫C or ∫ℓC differs from zero by more than 3 standard errors.
  double max_cutoff_change = 0.5;
  bool oz_background = true;  // fit S0/(1+k²ξ²) + B (true) or without B
  double oz_kxi_max = 3.0;    // default k range of the OZ fit: k ≤ oz_kxi_max/ξ, self-consistently
  bool bootstrap = true;
  BootstrapOptions bootstrap_options;
};

struct XiEstimate {
  Estimator estimator = Estimator::integral_ratio;
  std::optional<double> value;                                       // ξ; empty when the estimator does not apply
  std::string not_applicable;                                        // why, when value is empty
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // bootstrap
  std::string error_method;    // e.g. "block bootstrap, 20 blocks, 400 replicates"
  std::size_t replicates = 0;  // bootstrap replicates drawn
  std::size_t replicates_applicable = 0;
  double fit_standard_error = std::numeric_limits<double>::quiet_NaN();  // from the fit covariance
  double chi2 = std::numeric_limits<double>::quiet_NaN();                // goodness of fit (fits only)
  double dof = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN();
  double range_min = std::numeric_limits<double>::quiet_NaN();  // x range actually used
  double range_max = std::numeric_limits<double>::quiet_NaN();
  std::size_t points = 0;  // bins (or envelope points) used
  std::string rule;        // one line: integration rule / model, and how the range was chosen
  std::vector<std::pair<std::string, double>> details;  // other parameters, sensitivities

  [[nodiscard]] bool applicable() const noexcept { return value.has_value(); }
  [[nodiscard]] double detail(std::string_view name) const;  // NaN if absent
};

XiEstimate xi_integral_ratio(const Curve& c, const XiOptions& options);
XiEstimate xi_envelope(const Curve& c, const XiOptions& options);
XiEstimate xi_damped_oscillation(const Curve& c, const XiOptions& options);
XiEstimate xi_ornstein_zernike(const Curve& s_of_k, const XiOptions& options);
XiEstimate xi_second_moment(const Curve& c, const XiOptions& options);
XiEstimate estimate_xi(Estimator e, const Curve& c, const XiOptions& options);

// The integral ratio as a function of its cutoff: ξ(L) for L at every bin's upper edge from
// x_min (the first bins where ∫C is still consistent with zero give NaN).
struct CutoffScan {
  std::vector<double> lmax;
  std::vector<double> xi;
};
CutoffScan integral_ratio_cutoff_scan(const Curve& c, const XiOptions& options);

// ξ/ξ_el and the regime of the seed paper: binary-collision below 1.25, network above.
inline constexpr double network_threshold = 1.25;
struct XiRatio {
  double ratio = std::numeric_limits<double>::quiet_NaN();
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // propagated, independent errors
  std::string regime;                                                // "binary-collision" or "network"
  bool near_threshold = false;                                       // 1.25 lies within 2 standard errors of the ratio
};
XiRatio xi_ratio(double xi, double xi_se, double xi_el, double xi_el_se);

}  // namespace grancorr::analyze
