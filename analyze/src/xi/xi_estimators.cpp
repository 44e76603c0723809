#include "grancorr/analyze/xi/xi_estimators.hpp"

#include "grancorr/analyze/stats/linear_fit.hpp"
#include "grancorr/analyze/stats/gsl_errors_off.hpp"
#include "grancorr/formats/names.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <numbers>
#include <stdexcept>

namespace grancorr::analyze {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

bool usable_se(double se) { return std::isfinite(se) && se > 0; }

double chi2_p_value(double chi2, double dof) {
  if (!(dof > 0) || !std::isfinite(chi2)) return nan;
  return gsl_cdf_chisq_Q(chi2, dof);
}

// Bins [first, last] (inclusive) whose centres lie in [lo, hi].
struct BinRange {
  std::size_t first = 0;
  std::size_t last = 0;
  [[nodiscard]] std::size_t size() const { return last + 1 - first; }
};

std::optional<BinRange> bins_in(const Curve& c, double lo, double hi) {
  std::optional<std::size_t> first, last;
  for (std::size_t b = 0; b < c.x.size(); ++b) {
    if (c.x[b] < lo || c.x[b] > hi) continue;
    if (!first) first = b;
    last = b;
  }
  if (!first) return std::nullopt;
  return BinRange{*first, *last};
}

bool significant(const Curve& c, const std::vector<double>& y, std::size_t b, double k) {
  return usable_se(c.se[b]) && std::abs(y[b]) > k * c.se[b];
}

// A quiet window: `run` consecutive bins from b, each within k standard errors of zero and their
// sum too (bins taken as independent). Per-bin significance alone ends a tail of small but coherent
// C (2 se per bin over many bins) at its first quiet stretch; the sum keeps it.
bool quiet_window(const Curve& c, const std::vector<double>& y, std::size_t b, double k, std::size_t run) {
  if (b + run > c.x.size()) run = c.x.size() - b;
  if (run == 0) return true;
  double sum = 0, var = 0;
  for (std::size_t j = b; j < b + run; ++j) {
    if (significant(c, y, j, k)) return false;
    if (!usable_se(c.se[j])) continue;
    sum += y[j];
    var += c.se[j] * c.se[j];
  }
  return !(std::abs(sum) > k * std::sqrt(var));
}

// The noise rule for the upper end: the last significant bin before the first quiet window of
// `run` bins, starting at `from`. Beyond a contact shell (`signal_at_from`: the signal runs up to
// `from`) a quiet window before any significant bin ends the search: the signal ended with the
// shell, and a significant bin far beyond is noise.
std::optional<std::size_t> noise_rule_last(const Curve& c, std::size_t from, double k, std::size_t run,
                                           bool signal_at_from = false) {
  std::optional<std::size_t> last_sig;
  for (std::size_t b = from; b < c.x.size(); ++b) {
    if (significant(c, c.y, b, k)) {
      last_sig = b;
    } else if ((last_sig || signal_at_from) && quiet_window(c, c.y, b, k, run)) {
      break;
    }
  }
  return last_sig;
}

// Resolves the range of bins: x_min given or `default_first`; x_max given or by the lmax rule.
struct ResolvedRange {
  std::optional<BinRange> bins;
  std::string why;   // when empty
  std::string rule;  // how it was chosen
};

// The estimate when the fit range is empty: not applicable, saying why.
XiEstimate without_range(Estimator which, const std::string& rule, const ResolvedRange& rr) {
  XiEstimate e;
  e.estimator = which;
  e.rule = rule;
  e.not_applicable = rr.why;
  return e;
}

ResolvedRange resolve_range(const Curve& c, const XiOptions& o, std::size_t default_first,
                            const std::string& default_first_rule) {
  ResolvedRange r;
  std::size_t first = default_first;
  if (std::isfinite(o.x_min)) {
    auto b = bins_in(c, o.x_min, std::numeric_limits<double>::infinity());
    if (!b) {
      r.why = fmt::format("no bin centre at or above the requested minimum {:g}", o.x_min);
      return r;
    }
    first = b->first;
    r.rule = fmt::format("from x_min = {:g} (given)", o.x_min);
  } else {
    r.rule = default_first_rule;
  }
  std::size_t last = c.x.size() - 1;
  if (std::isfinite(o.x_max)) {
    auto b = bins_in(c, -std::numeric_limits<double>::infinity(), o.x_max);
    if (!b) {
      r.why = fmt::format("no bin centre at or below the requested maximum {:g}", o.x_max);
      return r;
    }
    last = b->last;
    r.rule += fmt::format(" to x_max = {:g} (given)", o.x_max);
  } else if (o.lmax_rule == LmaxRule::noise) {
    // The search starts beyond the contact shell: the shell's lobe ends abruptly at the largest
    // contact distance, and a search through it stops there (at ℓ ≈ 1.75 in 5 of 6 real runs).
    std::size_t from = first;
    bool beyond_shell = false;
    if (o.skip_contact_shell) {
      const ContactShell sh = contact_shell(c, o.noise_sigma);
      if (sh.found && sh.after_bin < c.x.size() && sh.after_bin >= first) {
        from = sh.after_bin;
        beyond_shell = true;
      }
    }
    auto l = noise_rule_last(c, from, o.noise_sigma, o.noise_run, beyond_shell);
    if (!l && beyond_shell && from > first) {
      // Nothing significant beyond the shell: the signal ends with it (the dilute limit, where
      // all of C is the contact lobe).
      last = from - 1;
      r.rule +=
          fmt::format(" to the end of the contact shell (noise rule: no bin above {:g} se beyond it)", o.noise_sigma);
    } else if (!l) {
      r.why = fmt::format("no bin above the noise floor ({:g} standard errors) from x = {:g}{}", o.noise_sigma,
                          c.x[from], beyond_shell ? " (beyond the contact shell)" : "");
      return r;
    } else {
      last = *l;
      r.rule += fmt::format(
          " to the last bin above {:g} se before {} quiet bins (each and their sum within {:g} se; noise rule{})",
          o.noise_sigma, o.noise_run, o.noise_sigma, beyond_shell ? ", searched beyond the contact shell" : "");
    }
  } else {
    r.rule += " to the last bin (all)";
  }
  if (last < first) {
    r.why = fmt::format("empty range: x_min {:g} above x_max {:g}", c.x[first], c.x[last]);
    return r;
  }
  r.bins = BinRange{first, last};
  return r;
}

// Index of the largest significant |C| (the contact peak); 0 if none is significant.
std::size_t peak_bin(const Curve& c, double k) {
  std::size_t best = 0;
  double best_v = -1;
  for (std::size_t b = 0; b < c.x.size(); ++b) {
    if (!significant(c, c.y, b, k)) continue;
    if (std::abs(c.y[b]) > best_v) {
      best_v = std::abs(c.y[b]);
      best = b;
    }
  }
  return best;
}

// Default first bin of the fitting estimators: beyond the contact shell when there is one (its
// lobe is the size distribution's structure, not a decay), otherwise the largest significant |C|.
struct FitStart {
  std::size_t bin = 0;
  std::string rule;
  bool beyond_shell = false;
};
FitStart fit_start(const Curve& c, const XiOptions& o) {
  if (o.skip_contact_shell) {
    const ContactShell sh = contact_shell(c, o.noise_sigma);
    if (sh.found && sh.after_bin < c.x.size()) return {sh.after_bin, "from beyond the " + sh.rule, true};
  }
  return {peak_bin(c, o.noise_sigma), "from the largest significant |C| (no contact shell)", false};
}

// ---------------------------------------------------------------------------------------------
// Nonlinear weighted least squares through gsl_multifit_nlinear (trust region, Levenberg–Marquardt).

using Model = std::function<double(double x, const std::vector<double>& p, double* gradient)>;

struct NlFit {
  bool converged = false;
  std::string why;
  std::vector<double> p;
  std::vector<double> cov;  // p×p, row-major, (JᵀWJ)⁻¹ (not scaled by χ²/dof)
  double chi2 = nan;
};

struct NlData {
  const std::vector<double>* x;
  const std::vector<double>* y;
  const Model* model;
  std::size_t np;
};

int nl_f(const gsl_vector* p, void* data, gsl_vector* f) {
  const auto* d = static_cast<const NlData*>(data);
  std::vector<double> pv(d->np);
  for (std::size_t i = 0; i < d->np; ++i) pv[i] = gsl_vector_get(p, i);
  for (std::size_t i = 0; i < d->x->size(); ++i)
    gsl_vector_set(f, i, (*d->model)((*d->x)[i], pv, nullptr) - (*d->y)[i]);
  return GSL_SUCCESS;
}

int nl_df(const gsl_vector* p, void* data, gsl_matrix* J) {
  const auto* d = static_cast<const NlData*>(data);
  std::vector<double> pv(d->np), g(d->np);
  for (std::size_t i = 0; i < d->np; ++i) pv[i] = gsl_vector_get(p, i);
  for (std::size_t i = 0; i < d->x->size(); ++i) {
    (void)(*d->model)((*d->x)[i], pv, g.data());
    for (std::size_t j = 0; j < d->np; ++j) gsl_matrix_set(J, i, j, g[j]);
  }
  return GSL_SUCCESS;
}

NlFit nonlinear_fit(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w,
                    const std::vector<double>& p0, const Model& model) {
  GslErrorsOff guard;
  NlFit out;
  const std::size_t n = x.size(), np = p0.size();
  if (n <= np) {
    out.why = "fewer points than parameters";
    return out;
  }
  NlData data{&x, &y, &model, np};
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = nl_f;
  fdf.df = nl_df;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = np;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* ws = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, np);
  gsl_vector* pv = gsl_vector_alloc(np);
  gsl_vector* wv = gsl_vector_alloc(n);
  gsl_matrix* cov = gsl_matrix_alloc(np, np);
  for (std::size_t i = 0; i < np; ++i) gsl_vector_set(pv, i, p0[i]);
  for (std::size_t i = 0; i < n; ++i) gsl_vector_set(wv, i, w[i]);
  int info = 0;
  int status = gsl_multifit_nlinear_winit(pv, wv, &fdf, ws);
  if (status == GSL_SUCCESS) status = gsl_multifit_nlinear_driver(300, 1e-8, 1e-8, 0.0, nullptr, nullptr, &info, ws);
  if (status == GSL_EMAXITER || status == GSL_ENOPROG) {
    // At machine precision (data that the model fits exactly, or tiny errors) the trust region may
    // keep rejecting steps of rounding size. Accept the point if 20 further iterations move no
    // parameter by more than 10⁻⁹ relative.
    std::vector<double> before(np);
    for (std::size_t i = 0; i < np; ++i) before[i] = gsl_vector_get(gsl_multifit_nlinear_position(ws), i);
    (void)gsl_multifit_nlinear_driver(20, 1e-10, 1e-10, 0.0, nullptr, nullptr, &info, ws);
    bool still = true;
    for (std::size_t i = 0; i < np; ++i) {
      const double after = gsl_vector_get(gsl_multifit_nlinear_position(ws), i);
      still = still && std::abs(after - before[i]) <= 1e-9 * std::max(std::abs(before[i]), 1e-300);
    }
    if (still) status = GSL_SUCCESS;
  }
  if (status == GSL_SUCCESS) {
    const gsl_vector* pos = gsl_multifit_nlinear_position(ws);
    const gsl_vector* res = gsl_multifit_nlinear_residual(ws);  // weighted: sqrt(w)(model − y)
    double chi2 = 0;
    gsl_blas_ddot(res, res, &chi2);
    out.chi2 = chi2;
    out.p.resize(np);
    for (std::size_t i = 0; i < np; ++i) out.p[i] = gsl_vector_get(pos, i);
    gsl_matrix* J = gsl_multifit_nlinear_jac(ws);
    if (gsl_multifit_nlinear_covar(J, 0.0, cov) == GSL_SUCCESS) {
      out.cov.resize(np * np);
      for (std::size_t i = 0; i < np; ++i)
        for (std::size_t j = 0; j < np; ++j) out.cov[i * np + j] = gsl_matrix_get(cov, i, j);
    }
    bool finite = std::isfinite(chi2);
    for (double v : out.p) finite = finite && std::isfinite(v);
    out.converged = finite;
    if (!finite) out.why = "the fit diverged";
  } else {
    out.why = fmt::format("the fit did not converge ({})", gsl_strerror(status));
  }
  gsl_matrix_free(cov);
  gsl_vector_free(wv);
  gsl_vector_free(pv);
  gsl_multifit_nlinear_free(ws);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Common frame of every estimator: a core applied to the data, then to bootstrap replicates.

struct CoreOut {
  std::optional<double> xi;
  std::string why;
  double fit_se = nan;
  double chi2 = nan, dof = nan;
  std::size_t points = 0;
  double range_min = nan, range_max = nan;
  std::vector<std::pair<std::string, double>> details;
  std::vector<double> start;  // fitted parameters, to start the replicates' fits from
};

// original = true on the data (decides applicability, fills details); false on replicates.
using Core = std::function<CoreOut(const std::vector<double>& y, bool original, const std::vector<double>& start)>;

XiEstimate run_estimator(Estimator e, const Curve& c, const XiOptions& o, const std::string& rule, const Core& core) {
  XiEstimate est;
  est.estimator = e;
  est.rule = rule;
  CoreOut r = core(c.y, true, {});
  est.range_min = r.range_min;
  est.range_max = r.range_max;
  est.points = r.points;
  est.details = r.details;
  if (!r.xi) {
    est.not_applicable = r.why.empty() ? "not applicable" : r.why;
    return est;
  }
  est.value = r.xi;
  est.fit_standard_error = r.fit_se;
  est.chi2 = r.chi2;
  est.dof = r.dof;
  est.p_value = chi2_p_value(r.chi2, r.dof);
  if (!o.bootstrap) {
    est.error_method = "none (bootstrap off)";
    return est;
  }
  ResampleInput in{&c.y, &c.se, &c.blocks, c.block_weights.empty() ? nullptr : &c.block_weights};
  const std::vector<double> start = r.start;
  auto stat = [&](const std::vector<std::vector<double>>& curves) -> std::optional<std::vector<double>> {
    CoreOut rr = core(curves[0], false, start);
    if (!rr.xi) return std::nullopt;
    return std::vector<double>{*rr.xi};
  };
  BootstrapResult b = bootstrap(std::span<const ResampleInput>(&in, 1), stat, o.bootstrap_options);
  est.error_method = b.describe();
  est.replicates = b.requested;
  est.replicates_applicable = b.succeeded;
  est.standard_error = b.standard_error(0);
  return est;
}

// Midpoint rule on bins: ∫ f(ℓ) C(ℓ) dℓ ≈ Σ_b f(ℓ_b) C_b Δ_b over the bins of the range.
struct Moments {
  double m0 = 0, m1 = 0, m2 = 0;
  double m0_se = 0;  // from the per-bin errors, bins taken as independent
  double m1_se = 0;
};

Moments moments(const std::vector<double>& x, const std::vector<double>& edges, const std::vector<double>& y,
                const std::vector<double>& se, BinRange r) {
  Moments m;
  double v0 = 0, v1 = 0;
  for (std::size_t b = r.first; b <= r.last; ++b) {
    const double d = edges[b + 1] - edges[b];
    m.m0 += y[b] * d;
    m.m1 += x[b] * y[b] * d;
    m.m2 += x[b] * x[b] * y[b] * d;
    if (std::isfinite(se[b])) {
      v0 += se[b] * se[b] * d * d;
      v1 += x[b] * x[b] * se[b] * se[b] * d * d;
    }
  }
  m.m0_se = std::sqrt(v0);
  m.m1_se = std::sqrt(v1);
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ContactShell contact_shell(const Curve& c, double k) {
  ContactShell sh;
  const std::size_t n = c.x.size();
  if (n < 2 || c.y.size() != n || c.se.size() != n) return sh;
  const std::vector<double> e = c.bin_edges();
  std::size_t first = 0;
  while (first < n && !(usable_se(c.se[first]) && c.y[first] != 0)) ++first;
  if (first >= n) return sh;
  const double lc = e[first], width = e[first + 1] - e[first];
  // A hard core: the signal starts well away from ℓ = 0 (a field that starts at 0, or a grid
  // starting half a bin above it, has no shell and is not cut).
  if (!(lc >= 5 * width)) return sh;
  std::optional<std::size_t> peak;
  for (std::size_t b = first; b < n && c.x[b] <= 2 * lc; ++b)
    if (significant(c, c.y, b, k) && (!peak || std::abs(c.y[b]) > std::abs(c.y[*peak]))) peak = b;
  if (!peak) return sh;
  sh.found = true;
  sh.first_bin = first;
  sh.peak_bin = *peak;
  sh.start = lc;
  const double floor_frac = std::abs(c.y[*peak]) / 20;
  std::size_t after = *peak + 1;
  bool dropped = false;
  for (; after < n && c.x[after] <= 2 * lc; ++after) {
    const double a = std::abs(c.y[after]);
    // The edge at the largest contact distance: |C| small against the peak, within the noise (this
    // bin and the next two, each and their sum: one noisy bin of a dilute run's lobe is not its end), or
    // a third of the previous bin's by more than the noise (no decay of a resolved length drops
    // by 3× in one bin).
    const double prev = std::abs(c.y[after - 1]);
    const bool sharp = a <= prev / 3 && prev - a > k * std::hypot(c.se[after], c.se[after - 1]);  // not noise
    if (a <= floor_frac || quiet_window(c, c.y, after, k, 3) || sharp) {
      dropped = true;
      // The largest contact distance lies in the drop bin or the next (a bin straddling it holds
      // the last, few contacts): both belong to the shell.
      after = std::min(after + 2, n);
      break;
    }
  }
  sh.after_bin = std::min(after, n);
  sh.end = e[sh.after_bin];
  sh.rule = dropped ? fmt::format(
                          "contact shell [{:.4g}, {:.4g}]: peak |C| at {:.4g}, the edge (|C| ≤ peak/20, "
                          "3 bins within {:g} se, or ≤ 1/3 of the previous bin) at {:.4g}, one bin of margin",
                          sh.start, sh.end, c.x[*peak], k, c.x[sh.after_bin - 2])
                    : fmt::format("contact shell [{:.4g}, {:.4g}]: peak |C| at {:.4g}, no drop before 2ℓ_c", sh.start,
                                  sh.end, c.x[*peak]);
  return sh;
}

void Curve::validate(const std::string& what) const {
  const std::size_t n = x.size();
  if (n == 0) throw std::invalid_argument(what + ": the curve has no bins");
  if (y.size() != n || se.size() != n)
    throw std::invalid_argument(
        fmt::format("{}: {} bin centres but {} values and {} standard errors", what, n, y.size(), se.size()));
  if (!edges.empty() && edges.size() != n + 1)
    throw std::invalid_argument(fmt::format("{}: {} bins need {} edges, got {}", what, n, n + 1, edges.size()));
  if (edges.empty() && n < 2) throw std::invalid_argument(what + ": a single bin needs explicit edges");
  for (std::size_t b = 0; b < n; ++b) {
    if (!std::isfinite(x[b]) || !std::isfinite(y[b]))
      throw std::invalid_argument(fmt::format("{}: bin {} has a non-finite centre or value", what, b));
    if (b && !(x[b] > x[b - 1]))
      throw std::invalid_argument(fmt::format("{}: bin centres not increasing at bin {}", what, b));
    if (!(se[b] >= 0) && !std::isnan(se[b]))
      throw std::invalid_argument(fmt::format("{}: bin {} has a negative standard error", what, b));
  }
  if (!edges.empty())
    for (std::size_t b = 0; b < n; ++b)
      if (!(edges[b] <= x[b] && x[b] <= edges[b + 1]) || !(edges[b] < edges[b + 1]))
        throw std::invalid_argument(fmt::format("{}: bin {} centre {:g} not inside its edges [{:g}, {:g}]", what, b,
                                                x[b], edges[b], edges[b + 1]));
  if (!block_weights.empty() && block_weights.size() != blocks.size())
    throw std::invalid_argument(
        fmt::format("{}: {} block weights for {} blocks", what, block_weights.size(), blocks.size()));
  for (std::size_t k = 0; k < blocks.size(); ++k)
    if (blocks[k].size() != n)
      throw std::invalid_argument(
          fmt::format("{}: block sample {} has {} bins, the curve {}", what, k, blocks[k].size(), n));
}

Curve without_empty_bins(const Curve& c, const std::vector<double>& count) {
  const std::size_t n = c.x.size();
  if (count.size() != n || c.y.size() != n || c.se.size() != n) return c;  // validate() names the mismatch
  std::vector<std::size_t> keep;
  for (std::size_t b = 0; b < n; ++b)
    if (!(count[b] == 0.0 && !std::isfinite(c.y[b]))) keep.push_back(b);
  if (keep.size() == n || keep.empty()) return c;  // nothing to drop; or nothing left: validate() says so
  const std::vector<double> e = c.bin_edges();
  Curve out;
  out.block_weights = c.block_weights;
  out.blocks.assign(c.blocks.size(), {});
  out.edges.push_back(e[keep.front()]);
  for (std::size_t j = 0; j < keep.size(); ++j) {
    const std::size_t b = keep[j];
    out.x.push_back(c.x[b]);
    out.y.push_back(c.y[b]);
    out.se.push_back(c.se[b]);
    for (std::size_t k = 0; k < c.blocks.size(); ++k)
      if (b < c.blocks[k].size()) out.blocks[k].push_back(c.blocks[k][b]);
    const bool last = j + 1 == keep.size();
    out.edges.push_back(last ? e[b + 1] : 0.5 * (e[b + 1] + e[keep[j + 1]]));
  }
  return out;
}

std::vector<double> Curve::bin_edges() const {
  if (!edges.empty()) return edges;
  const std::size_t n = x.size();
  std::vector<double> e(n + 1);
  for (std::size_t b = 1; b < n; ++b) e[b] = 0.5 * (x[b - 1] + x[b]);
  e[0] = std::max(0.0, x[0] - (e[1] - x[0]));
  if (e[0] >= x[0]) e[0] = x[0] - (e[1] - x[0]);  // centres at or below 0: mirror without clamping
  e[n] = x[n - 1] + (x[n - 1] - e[n - 1]);
  return e;
}

double XiEstimate::detail(std::string_view name) const {
  for (const auto& [k, v] : details)
    if (k == name) return v;
  return nan;
}

namespace {
// The names, then the short names an option may use.
constexpr formats::Named<Estimator> estimator_names[] = {{"integral_ratio", Estimator::integral_ratio},
                                                         {"envelope", Estimator::envelope},
                                                         {"damped_oscillation", Estimator::damped_oscillation},
                                                         {"ornstein_zernike", Estimator::ornstein_zernike},
                                                         {"second_moment", Estimator::second_moment},
                                                         {"ratio", Estimator::integral_ratio},
                                                         {"env", Estimator::envelope},
                                                         {"osc", Estimator::damped_oscillation},
                                                         {"oz", Estimator::ornstein_zernike},
                                                         {"m2", Estimator::second_moment}};
}  // namespace

std::string_view estimator_name(Estimator e) noexcept { return formats::name_of(estimator_names, e); }

Estimator parse_estimator(std::string_view s) {
  if (const auto e = formats::value_of(estimator_names, s)) return *e;
  throw std::invalid_argument(
      fmt::format("unknown estimator '{}' (integral_ratio|ratio, envelope|env, damped_oscillation|osc, "
                  "ornstein_zernike|oz, second_moment|m2, or all)",
                  s));
}

std::vector<Estimator> parse_estimator_list(std::string_view list) {
  if (list == "all") return {std::begin(all_estimators), std::end(all_estimators)};
  std::vector<Estimator> out;
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = std::min(list.find(',', pos), list.size());
    std::string_view word = list.substr(pos, comma - pos);
    if (word.empty()) throw std::invalid_argument(fmt::format("empty estimator name in '{}'", list));
    Estimator e = parse_estimator(word);
    if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
    pos = comma + 1;
  }
  return out;
}

std::string_view lmax_rule_name(LmaxRule r) noexcept { return r == LmaxRule::all ? "all" : "noise"; }

LmaxRule parse_lmax_rule(std::string_view s) {
  if (s == "all") return LmaxRule::all;
  if (s == "noise") return LmaxRule::noise;
  throw std::invalid_argument(fmt::format("unknown ℓ_max rule '{}' (all or noise)", s));
}

// ---------------------------------------------------------------------------------------------
// (1) Integral ratio and (5) second moment

namespace {

XiEstimate moment_estimator(Estimator which, const Curve& c, const XiOptions& o) {
  c.validate(std::string(estimator_name(which)));
  const auto edges = c.bin_edges();
  ResolvedRange rr = resolve_range(c, o, 0, "from the first bin");
  const bool ratio = which == Estimator::integral_ratio;
  const std::string rule =
      std::string(ratio ? "ξ = Σ ℓ_b C_b Δ_b / Σ C_b Δ_b" : "ξ = sqrt(Σ ℓ_b² C_b Δ_b / (2 Σ C_b Δ_b))") +
      " (midpoint rule on bins), bins " + rr.rule;
  if (!rr.bins) return without_range(which, rule, rr);
  const BinRange br = *rr.bins;
  auto value_of = [&](const Moments& m) -> std::optional<double> {
    if (m.m0 == 0) return std::nullopt;
    if (ratio) {
      const double xi = m.m1 / m.m0;
      return xi > 0 ? std::optional<double>(xi) : std::nullopt;
    }
    const double q = m.m2 / (2 * m.m0);
    return q > 0 ? std::optional<double>(std::sqrt(q)) : std::nullopt;
  };
  Core core = [&](const std::vector<double>& y, bool original, const std::vector<double>&) {
    CoreOut out;
    out.range_min = edges[br.first];
    out.range_max = edges[br.last + 1];
    out.points = br.size();
    const Moments m = moments(c.x, edges, y, c.se, br);
    if (original && std::abs(m.m0) < 2 * m.m0_se) {
      out.why = fmt::format("∫C dℓ = {:.3g} ± {:.2g} is consistent with zero: the ratio is undefined", m.m0, m.m0_se);
      return out;
    }
    out.xi = value_of(m);
    if (!out.xi) {
      out.why = ratio ? fmt::format("∫ℓC/∫C = {:.3g} is not a positive length (C changes sign)", m.m1 / m.m0)
                      : fmt::format("∫ℓ²C/(2∫C) = {:.3g} is not positive (C changes sign)", m.m2 / (2 * m.m0));
      return out;
    }
    if (original) {
      out.details.emplace_back("integral_C", m.m0);
      out.details.emplace_back("integral_C_se", m.m0_se);
      // Sensitivity to the cutoff: the same ratio with the upper end at 1/2 and 3/4 of it.
      const double L = edges[br.last + 1];
      for (double f : {0.5, 0.75}) {
        auto sub = bins_in(c, c.x[br.first], f * L);
        double v = nan;
        if (sub && sub->last >= sub->first) {
          auto vv = value_of(moments(c.x, edges, y, c.se, BinRange{br.first, sub->last}));
          if (vv) v = *vv;
        }
        out.details.emplace_back(f == 0.5 ? "xi_at_half_lmax" : "xi_at_three_quarter_lmax", v);
      }
      const double x75 = out.details.back().second;
      const double change = (*out.xi - x75) / *out.xi;
      out.details.emplace_back("relative_change_three_quarter_to_full", change);
      // The last quarter's own ∫C and ∫ℓC: a large change counts only when they differ from zero by
      // more than 3 standard errors (structure, not noise; noise is what the bootstrap error covers).
      auto q3 = bins_in(c, c.x[br.first], 0.75 * L);
      bool tail_significant = true;
      if (q3 && q3->last < br.last) {
        const Moments t = moments(c.x, edges, y, c.se, BinRange{q3->last + 1, br.last});
        tail_significant = std::abs(t.m0) > 3 * t.m0_se || std::abs(t.m1) > 3 * t.m1_se;
      }
      if (tail_significant && !(std::abs(change) <= o.max_cutoff_change)) {  // also when ξ(3ℓ_max/4) is undefined
        out.why = fmt::format(
            "{} changes by {:.3g} % between the cutoffs {:.4g} and {:.4g} (limit {:.3g} %): not converged in the "
            "cutoff, "
            "the correlations reach beyond what this box measures",
            ratio ? "∫ℓC/∫C" : "sqrt(∫ℓ²C/(2∫C))", 100 * change, 0.75 * L, L, 100 * o.max_cutoff_change);
        out.xi.reset();
        return out;
      }
    }
    return out;
  };
  return run_estimator(which, c, o, rule, core);
}

}  // namespace

XiEstimate xi_integral_ratio(const Curve& c, const XiOptions& o) {
  return moment_estimator(Estimator::integral_ratio, c, o);
}
XiEstimate xi_second_moment(const Curve& c, const XiOptions& o) {
  return moment_estimator(Estimator::second_moment, c, o);
}

CutoffScan integral_ratio_cutoff_scan(const Curve& c, const XiOptions& o) {
  c.validate("integral ratio cutoff scan");
  const auto edges = c.bin_edges();
  CutoffScan scan;
  std::size_t first = 0;
  if (std::isfinite(o.x_min)) {
    auto b = bins_in(c, o.x_min, std::numeric_limits<double>::infinity());
    if (!b) return scan;
    first = b->first;
  }
  Moments m;
  double v0 = 0;
  for (std::size_t b = first; b < c.x.size(); ++b) {
    const double d = edges[b + 1] - edges[b];
    m.m0 += c.y[b] * d;
    m.m1 += c.x[b] * c.y[b] * d;
    if (std::isfinite(c.se[b])) v0 += c.se[b] * c.se[b] * d * d;
    scan.lmax.push_back(edges[b + 1]);
    const bool defined = std::abs(m.m0) >= 2 * std::sqrt(v0) && m.m0 != 0 && m.m1 / m.m0 > 0;
    scan.xi.push_back(defined ? m.m1 / m.m0 : nan);
  }
  return scan;
}

// ---------------------------------------------------------------------------------------------
// (2) Exponential envelope

XiEstimate xi_envelope(const Curve& c, const XiOptions& o) {
  c.validate("envelope");
  const auto edges = c.bin_edges();
  const double k = o.noise_sigma;
  const FitStart fs = fit_start(c, o);
  ResolvedRange rr = resolve_range(c, o, fs.bin, fs.rule);
  // Beyond a contact shell the signal must go on from the shell: a quiet window before the first
  // lobe means it ended with the shell, and a lobe found far beyond is noise (a frictional sample
  // gave ξ = 31 ± 61 from a noise lobe at ℓ ≈ 6.5 before this rule).
  const bool after_shell = fs.beyond_shell && !std::isfinite(o.x_min);
  const std::string rule = fmt::format(
                               "weighted line fit of log|C| (σ = se/|model|, refitted 3×) through the extrema of |C| "
                               "(each refined by a parabola over its half-maximum bins) above "
                               "{:g} se, one per lobe between sign changes (≥ 3 lobes), or (no sign change) a weighted "
                               "nonlinear fit of A e^(−ℓ/ξ) to C over every bin from the peak to the end of the signal "
                               "(the first quiet window of {} bins); bins ",
                               k, o.noise_run) +
                           rr.rule;
  if (!rr.bins) return without_range(Estimator::envelope, rule, rr);
  const BinRange br = *rr.bins;
  Core core = [&](const std::vector<double>& y, bool original, const std::vector<double>& start) {
    CoreOut out;
    // Replicates keep the data's choice: in decay mode the same bins, in extrema mode the same end
    // of the signal (a resampled curve must not switch mode on a noise excursion).
    const bool fixed_decay = !original && start.size() == 5 && start[0] == 0.0;
    const std::size_t end = !original && start.size() == 2 ? static_cast<std::size_t>(start[1]) : br.last;
    // Decay mode: C = A e^(−(ℓ−ℓ0)/ξ) fitted to C itself (weights 1/se²) over every usable bin from
    // the lobe's peak to the end of the signal. A fit of log|C| would need every bin significant and
    // stop at the first one that is not (on real runs: 2–4 bins beyond the shell); the bins of a
    // small tail near the noise floor carry the decay and enter here with their own weight.
    auto decay_fit = [&](std::size_t from, std::size_t to, std::vector<double> p0) {
      CoreOut d;
      std::vector<double> ts, ys, w;
      for (std::size_t b = from; b <= to; ++b)
        if (usable_se(c.se[b])) {
          ts.push_back(c.x[b] - c.x[from]);
          ys.push_back(y[b]);
          w.push_back(1 / (c.se[b] * c.se[b]));
        }
      d.points = ts.size();
      d.range_min = c.x[from];
      d.range_max = c.x[to];
      // Three points at least for two parameters, as the extrema mode (min_points may ask fewer).
      if (ts.size() < 3) {
        d.why = fmt::format(
            "only {} envelope point(s) (usable bins from the peak of the decay to the end of the signal; decay mode); "
            "need 3",
            ts.size());
        return d;
      }
      const double span = ts.back();
      const Model model = [](double t, const std::vector<double>& p, double* g) {
        const double e = std::exp(-p[1] * t);
        if (g) {
          g[0] = e;
          g[1] = -t * p[0] * e;
        }
        return p[0] * e;
      };
      if (p0.empty()) {
        // Grid over ξ (amplitude linear), from a bin width to 10× the range.
        const double dx = span / static_cast<double>(ts.size() - 1);
        double best = std::numeric_limits<double>::infinity();
        for (int j = 0; j < 24; ++j) {
          const double xi = dx * std::pow(10 * (span + dx) / dx, j / 23.0);
          double sxy = 0, sxx = 0;
          for (std::size_t i = 0; i < ts.size(); ++i) {
            const double f = std::exp(-ts[i] / xi);
            sxy += w[i] * f * ys[i];
            sxx += w[i] * f * f;
          }
          const double a = sxy / sxx;
          double chi2 = 0;
          for (std::size_t i = 0; i < ts.size(); ++i) {
            const double r = ys[i] - a * std::exp(-ts[i] / xi);
            chi2 += w[i] * r * r;
          }
          if (chi2 < best) {
            best = chi2;
            p0 = {a, 1 / xi};
          }
        }
      }
      NlFit fit = nonlinear_fit(ts, ys, w, p0, model);
      if (!fit.converged) {
        d.why = fit.why;
        return d;
      }
      const double kap = fit.p[1];
      if (!(kap > 0)) {
        d.why = fmt::format("the fitted decay does not decay (1/ξ = {:.3g})", kap);
        return d;
      }
      if (original && 1 / kap > 10 * span) {
        d.why = fmt::format("the fitted ξ = {:.3g} exceeds 10× the fitted range ({:.3g}): not determined by the data",
                            1 / kap, span);
        return d;
      }
      d.xi = 1 / kap;
      if (!fit.cov.empty()) d.fit_se = std::sqrt(fit.cov[3]) / (kap * kap);
      if (original && !(d.fit_se < *d.xi)) {
        d.why = fmt::format("ξ = {:.3g} ± {:.3g} (fit): the decay is not determined by the data", *d.xi, d.fit_se);
        d.xi.reset();
        return d;
      }
      d.chi2 = fit.chi2;
      d.dof = static_cast<double>(ts.size()) - 2;
      d.start = {0.0, static_cast<double>(from), static_cast<double>(to), fit.p[0], fit.p[1]};
      if (original) {
        d.details.emplace_back("amplitude", std::abs(fit.p[0]) * std::exp(kap * c.x[from]));
        d.details.emplace_back("lobes", 1.0);
        d.details.emplace_back("extrema_mode", 0.0);
      }
      return d;
    };
    if (fixed_decay)
      return decay_fit(static_cast<std::size_t>(start[1]), static_cast<std::size_t>(start[2]), {start[3], start[4]});
    // Lobes: maximal runs between sign changes of significant bins.
    struct Lobe {
      int sign = 0;
      std::optional<std::size_t> peak;  // largest significant |C| of the lobe
      std::size_t count = 0;            // significant bins
    };
    std::vector<Lobe> raw;
    // The signal ends at the first quiet window (noise_run bins, each and their sum below the
    // floor): beyond it, isolated noise excursions above the floor would make spurious lobes.
    std::size_t signal_end = br.first;
    for (std::size_t b = br.first; b <= end; ++b) {
      if (!significant(c, y, b, k)) {
        if ((!raw.empty() || after_shell) && quiet_window(c, y, b, k, o.noise_run)) break;
        continue;
      }
      signal_end = b;
      const int s = y[b] > 0 ? 1 : -1;
      if (raw.empty() || raw.back().sign != s) raw.push_back(Lobe{s, std::nullopt, 0});
      auto& L = raw.back();
      ++L.count;
      if (!L.peak || std::abs(y[b]) > std::abs(y[*L.peak])) L.peak = b;
    }
    // A "lobe" of a single significant bin is a noise excursion: drop it, merge what it split.
    std::vector<Lobe> lobes;
    for (const auto& L : raw) {
      if (L.count < 2 && raw.size() > 1) continue;
      if (!lobes.empty() && lobes.back().sign == L.sign) {
        auto& M = lobes.back();
        M.count += L.count;
        if (std::abs(y[*L.peak]) > std::abs(y[*M.peak])) M.peak = L.peak;
      } else {
        lobes.push_back(L);
      }
    }
    std::vector<double> px, py, pse;  // points: ℓ, |C|, se
    std::string mode;
    if (lobes.size() >= 3) {
      mode = "extrema";
      out.start = {1.0, static_cast<double>(signal_end)};
      for (const auto& L : lobes) {
        const std::size_t b = *L.peak;
        // A lobe's largest value is an extremum only if its neighbours (inside the data) are smaller.
        const bool left_ok = b > 0 && std::abs(y[b - 1]) <= std::abs(y[b]);
        const bool right_ok = b + 1 < c.x.size() && std::abs(y[b + 1]) <= std::abs(y[b]);
        if (!left_ok || !right_ok) continue;
        double xv = c.x[b], yv = std::abs(y[b]), sv = c.se[b];
        // Refine by a weighted least-squares parabola through the bins around it where |C| stays
        // above half its peak (same sign, usable errors, ≥ 2 on each side). The largest of several
        // noisy bins is biased upward, and so is the vertex value a − b²/4c of a narrow window
        // (by var(b)/4|c|); the half-maximum window makes that bias small. Every lobe of
        // e^(−ℓ/ξ)cos(2πℓ/λ + φ) has the same shape, so the window's own offset is the same for
        // all and does not change the slope.
        {
          const bool pos = y[b] > 0;
          auto inside = [&](std::size_t j) {
            return usable_se(c.se[j]) && (y[j] > 0) == pos && std::abs(y[j]) >= 0.5 * std::abs(y[b]);
          };
          std::size_t lo = b, hi = b;
          while (lo > 0 && b - lo < 15 && inside(lo - 1)) --lo;
          while (hi + 1 < c.x.size() && hi - b < 15 && inside(hi + 1)) ++hi;
          if (b - lo >= 2 && hi - b >= 2) {
            std::vector<double> X, yy, w;
            for (std::size_t j = lo; j <= hi; ++j) {
              const double t = c.x[j] - c.x[b];
              X.insert(X.end(), {1.0, t, t * t});
              yy.push_back(std::abs(y[j]));
              w.push_back(1.0 / (c.se[j] * c.se[j]));
            }
            LinFit f = linear_fit(X, 3, yy, w);
            if (f.ok && f.c[2] < 0) {
              const double t = -f.c[1] / (2 * f.c[2]);
              if (t >= c.x[lo] - c.x[b] && t <= c.x[hi] - c.x[b]) {
                const double g[3] = {1.0, t, t * t};
                double var = 0;
                for (int i = 0; i < 3; ++i)
                  for (int j = 0; j < 3; ++j) var += g[i] * g[j] * f.cov[static_cast<std::size_t>(i * 3 + j)];
                const double v = f.c[0] + f.c[1] * t + f.c[2] * t * t;
                if (v > 0 && var > 0) {
                  xv = c.x[b] + t;
                  yv = v;
                  sv = std::sqrt(var);
                }
              }
            }
          }
        }
        px.push_back(xv);
        py.push_back(yv);
        pse.push_back(sv);
      }
    } else if (lobes.size() == 1) {
      return decay_fit(*lobes.front().peak, std::max(*lobes.front().peak, signal_end), {});
    } else if (lobes.size() == 2) {
      out.why = "C changes sign once: neither a monotone decay nor the ≥ 3 extrema an envelope needs";
      return out;
    } else {
      out.why = after_shell ? fmt::format(
                                  "no signal beyond the contact shell: C is within the noise ({:g} se) from "
                                  "{:.4g} on",
                                  k, c.x[br.first])
                            : fmt::format("no bin of C above the noise floor ({:g} se) in the range", k);
      return out;
    }
    out.points = px.size();
    if (px.size() < 3 || px.size() < std::min<std::size_t>(o.min_points, 3)) {
      out.why =
          fmt::format("only {} envelope point(s) above the noise floor ({:g} se; {} mode); need 3", px.size(), k, mode);
      return out;
    }
    std::vector<double> ly(px.size()), w(px.size());
    for (std::size_t i = 0; i < px.size(); ++i) {
      ly[i] = std::log(py[i]);
      w[i] = (py[i] / pse[i]) * (py[i] / pse[i]);
    }
    double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, chi2 = 0;
    {
      GslErrorsOff guard;
      for (int iter = 0; iter < 3; ++iter) {
        if (gsl_fit_wlinear(px.data(), 1, w.data(), 1, ly.data(), 1, px.size(), &c0, &c1, &cov00, &cov01, &cov11,
                            &chi2) != GSL_SUCCESS) {
          out.why = "the line fit failed";
          return out;
        }
        // Reweight with the model's |C| (weights from observed |C| favour upward fluctuations).
        for (std::size_t i = 0; i < px.size(); ++i) {
          const double mdl = std::exp(c0 + c1 * px[i]);
          w[i] = (mdl / pse[i]) * (mdl / pse[i]);
        }
      }
      if (gsl_fit_wlinear(px.data(), 1, w.data(), 1, ly.data(), 1, px.size(), &c0, &c1, &cov00, &cov01, &cov11,
                          &chi2) != GSL_SUCCESS) {
        out.why = "the line fit failed";
        return out;
      }
    }
    out.range_min = px.front();
    out.range_max = px.back();
    if (!(c1 < 0)) {
      out.why = fmt::format("the envelope does not decay (slope of log|C| = {:.3g})", c1);
      return out;
    }
    out.xi = -1.0 / c1;
    out.fit_se = std::sqrt(cov11) / (c1 * c1);
    out.chi2 = chi2;
    out.dof = static_cast<double>(px.size()) - 2;
    if (original) {
      out.details.emplace_back("amplitude", std::exp(c0));
      out.details.emplace_back("lobes", static_cast<double>(lobes.size()));
      out.details.emplace_back("extrema_mode", mode == "extrema" ? 1.0 : 0.0);
    }
    return out;
  };
  return run_estimator(Estimator::envelope, c, o, rule, core);
}

// ---------------------------------------------------------------------------------------------
// (3) Damped oscillation  C = e^(−κt)(a cos qt + b sin qt), t = ℓ − ℓ_min; ξ = 1/κ, λ = 2π/q.

XiEstimate xi_damped_oscillation(const Curve& c, const XiOptions& o) {
  c.validate("damped oscillation");
  const double k = o.noise_sigma;
  const FitStart fs = fit_start(c, o);
  ResolvedRange rr = resolve_range(c, o, fs.bin, fs.rule);
  // Beyond a contact shell the signal must go on from the shell: a quiet window before the first
  // lobe means it ended with the shell, and a lobe found far beyond is noise (a frictional sample
  // gave ξ = 31 ± 61 from a noise lobe at ℓ ≈ 6.5 before this rule).
  const bool after_shell = fs.beyond_shell && !std::isfinite(o.x_min);
  const std::string rule =
      "weighted nonlinear least squares (GSL multifit_nlinear, trust region LM) of A e^(−ℓ/ξ) cos(2πℓ/λ + φ), "
      "weights 1/se², start from a grid over (ξ, λ) with linear amplitudes; bins " +
      rr.rule;
  if (!rr.bins) return without_range(Estimator::damped_oscillation, rule, rr);
  const BinRange br = *rr.bins;
  std::vector<double> xs;
  std::vector<std::size_t> idx;
  for (std::size_t b = br.first; b <= br.last; ++b)
    if (usable_se(c.se[b])) {
      idx.push_back(b);
      xs.push_back(c.x[b]);
    }
  const double x0 = xs.empty() ? 0.0 : xs.front();
  std::vector<double> ts(xs.size()), w(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    ts[i] = xs[i] - x0;
    w[i] = 1.0 / (c.se[idx[i]] * c.se[idx[i]]);
  }
  const double span = xs.empty() ? 0.0 : xs.back() - xs.front();
  const Model model = [](double t, const std::vector<double>& p, double* g) {
    const double e = std::exp(-p[2] * t), cq = std::cos(p[3] * t), sq = std::sin(p[3] * t);
    const double osc = p[0] * cq + p[1] * sq;
    if (g) {
      g[0] = e * cq;
      g[1] = e * sq;
      g[2] = -t * e * osc;
      g[3] = e * t * (-p[0] * sq + p[1] * cq);
    }
    return e * osc;
  };
  Core core = [&](const std::vector<double>& yall, bool original, const std::vector<double>& start) {
    CoreOut out;
    out.points = xs.size();
    if (!xs.empty()) {
      out.range_min = xs.front();
      out.range_max = xs.back();
    }
    std::vector<double> ys(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) ys[i] = yall[idx[i]];
    // Sign changes of the signal: lobes of significant bins (|C| > k se) of one sign, within the
    // signal (it ends at the first quiet window of noise_run bins); a lobe of a single significant bin is a
    // noise excursion and is dropped. Crossings are interpolated between neighbouring lobes.
    struct Run {
      bool pos;
      std::size_t first, last, count;
    };
    std::vector<Run> runs;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (!(std::abs(ys[i]) > k * c.se[idx[i]])) {
        if ((!runs.empty() || after_shell) && quiet_window(c, yall, idx[i], k, o.noise_run)) break;
        continue;
      }
      const bool pos = ys[i] > 0;
      if (runs.empty() || runs.back().pos != pos) runs.push_back(Run{pos, i, i, 0});
      runs.back().last = i;
      ++runs.back().count;
    }
    std::vector<Run> lobes;
    for (const auto& r : runs) {
      if (r.count < 2 && runs.size() > 1) continue;
      if (!lobes.empty() && lobes.back().pos == r.pos) {
        lobes.back().last = r.last;
        lobes.back().count += r.count;
      } else {
        lobes.push_back(r);
      }
    }
    std::vector<double> crossings;
    for (std::size_t l = 1; l < lobes.size(); ++l) {
      const std::size_t i0 = lobes[l - 1].last, i1 = lobes[l].first;
      const double a = ys[i0], bb = ys[i1];
      crossings.push_back(xs[i0] + (xs[i1] - xs[i0]) * a / (a - bb));
    }
    if (original && crossings.empty()) {
      out.why =
          fmt::format("C has no sign change above the noise floor ({:g} se) in the range: no oscillation to fit", k);
      return out;
    }
    if (xs.size() < std::max<std::size_t>(o.min_points, 5)) {
      out.why = fmt::format("only {} usable bins for 4 parameters", xs.size());
      return out;
    }
    std::vector<double> p0 = start;
    if (p0.empty()) {
      // Starting point: for each (κ, q) of a grid the amplitudes (a, b) are linear; keep the best.
      const double dx = span / static_cast<double>(xs.size() - 1);
      double lam0 = crossings.size() >= 2
                        ? 2 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1)
                        : 4 * (crossings.front() - x0);
      lam0 = std::clamp(lam0, 4 * dx, 4 * span + 4 * dx);
      double best = std::numeric_limits<double>::infinity();
      for (double fq : {0.5, 0.6, 0.7, 0.85, 1.0, 1.2, 1.4, 1.7, 2.0}) {
        const double q = 2 * std::numbers::pi / (lam0 / fq);
        for (int j = 0; j < 14; ++j) {
          const double xi = 2 * dx * std::pow((span + 2 * dx) * 5 / (2 * dx), j / 13.0);
          const double kap = 1 / xi;
          std::vector<double> X(2 * xs.size());
          for (std::size_t i = 0; i < xs.size(); ++i) {
            const double e = std::exp(-kap * ts[i]);
            X[2 * i] = e * std::cos(q * ts[i]);
            X[2 * i + 1] = e * std::sin(q * ts[i]);
          }
          LinFit f = linear_fit(X, 2, ys, w);
          if (f.ok && f.chi2 < best) {
            best = f.chi2;
            p0 = {f.c[0], f.c[1], kap, q};
          }
        }
      }
      if (p0.empty()) {
        out.why = "no starting point for the fit";
        return out;
      }
    }
    NlFit fit = nonlinear_fit(ts, ys, w, p0, model);
    if (!fit.converged) {
      out.why = fit.why;
      return out;
    }
    double kap = fit.p[2];
    double q = std::abs(fit.p[3]);
    if (!(kap > 0)) {
      out.why = fmt::format("the fitted amplitude does not decay (1/ξ = {:.3g})", kap);
      return out;
    }
    const double xi = 1 / kap;
    if (original && xi > 10 * span) {
      out.why = fmt::format("the fitted ξ = {:.3g} exceeds 10× the fitted range ({:.3g}): not determined by the data",
                            xi, span);
      return out;
    }
    out.xi = xi;
    if (!fit.cov.empty()) out.fit_se = std::sqrt(fit.cov[2 * 4 + 2]) / (kap * kap);
    out.chi2 = fit.chi2;
    out.dof = static_cast<double>(xs.size()) - 4;
    out.start = fit.p;
    if (original) {
      const double a = fit.p[0], bsin = fit.p[3] < 0 ? -fit.p[1] : fit.p[1];
      // a cos qt + b sin qt = A cos(qt + ψ), A = hypot(a, b), ψ = atan2(−b, a); with t = ℓ − ℓ0:
      // A e^(κℓ0) e^(−κℓ) cos(qℓ + ψ − qℓ0).
      const double A = std::hypot(a, bsin) * std::exp(kap * x0);
      double phi = std::atan2(-bsin, a) - q * x0;
      phi = std::remainder(phi, 2 * std::numbers::pi);
      const double lam = 2 * std::numbers::pi / q;
      out.details.emplace_back("amplitude", A);
      out.details.emplace_back("wavelength", lam);
      out.details.emplace_back("phase", phi);
      if (!fit.cov.empty()) out.details.emplace_back("wavelength_fit_se", std::sqrt(fit.cov[3 * 4 + 3]) * lam / q);
      out.details.emplace_back("sign_changes", static_cast<double>(crossings.size()));
    }
    return out;
  };
  return run_estimator(Estimator::damped_oscillation, c, o, rule, core);
}

// ---------------------------------------------------------------------------------------------
// (4) Ornstein–Zernike  S(k) = S0/(1 + k²ξ²) (+ B)

XiEstimate xi_ornstein_zernike(const Curve& s, const XiOptions& o) {
  s.validate("Ornstein–Zernike S(k)");
  const bool bg = o.oz_background;
  const std::size_t np = bg ? 3 : 2;
  std::string rule = fmt::format(
      "weighted nonlinear least squares (GSL multifit_nlinear) of S0/(1 + k²ξ²){} over k > 0 ", bg ? " + B" : "");
  // Candidate bins: k > 0 in the requested range.
  const double kmin_req = std::isfinite(o.x_min) ? o.x_min : 0.0;
  const double kmax_req = std::isfinite(o.x_max) ? o.x_max : std::numeric_limits<double>::infinity();
  rule += std::isfinite(o.x_max) ? fmt::format("up to k = {:g} (given)", o.x_max)
                                 : fmt::format("up to k = {:g}/ξ (self-consistent)", o.oz_kxi_max);
  if (std::isfinite(o.x_min)) rule += fmt::format(", from k = {:g} (given)", o.x_min);
  const Model model = [bg](double kk, const std::vector<double>& p, double* g) {
    const double d = 1 + kk * kk * p[1] * p[1];
    if (g) {
      g[0] = 1 / d;
      g[1] = -p[0] * 2 * kk * kk * p[1] / (d * d);
      if (bg) g[2] = 1;
    }
    return p[0] / d + (bg ? p[2] : 0.0);
  };
  auto select = [&](double kmax) {
    std::vector<std::size_t> idx;
    for (std::size_t b = 0; b < s.x.size(); ++b)
      if (s.x[b] > 0 && s.x[b] >= kmin_req && s.x[b] <= std::min(kmax, kmax_req) && usable_se(s.se[b]))
        idx.push_back(b);
    return idx;
  };
  // Fit on given bins from a start (or from a grid over ξ with S0, B linear).
  auto fit_on = [&](const std::vector<double>& y, const std::vector<std::size_t>& idx,
                    const std::vector<double>& start) -> NlFit {
    std::vector<double> ks(idx.size()), ys(idx.size()), w(idx.size());
    for (std::size_t i = 0; i < idx.size(); ++i) {
      ks[i] = s.x[idx[i]];
      ys[i] = y[idx[i]];
      w[i] = 1 / (s.se[idx[i]] * s.se[idx[i]]);
    }
    std::vector<double> p0 = start;
    if (p0.empty()) {
      double best = std::numeric_limits<double>::infinity();
      const double k_lo = ks.front(), k_hi = ks.back();
      for (int j = 0; j < 24; ++j) {
        // ξ from 0.1/k_hi to 10/k_lo, logarithmically
        const double xi = (0.1 / k_hi) * std::pow((10 / k_lo) / (0.1 / k_hi), j / 23.0);
        std::vector<double> X(np * ks.size());
        for (std::size_t i = 0; i < ks.size(); ++i) {
          X[np * i] = 1 / (1 + ks[i] * ks[i] * xi * xi);
          if (bg) X[np * i + 1] = 1;
        }
        LinFit f = linear_fit(X, np, ys, w);
        if (f.ok && f.chi2 < best) {
          best = f.chi2;
          p0 = bg ? std::vector<double>{f.c[0], xi, f.c[1]} : std::vector<double>{f.c[0], xi};
        }
      }
      if (p0.empty()) {
        NlFit bad;
        bad.why = "no starting point for the fit";
        return bad;
      }
    }
    return nonlinear_fit(ks, ys, w, p0, model);
  };
  // The bin set is chosen on the data and kept for the replicates.
  std::vector<std::size_t> idx = select(std::numeric_limits<double>::infinity());
  std::string range_why;
  NlFit first;
  if (idx.size() > np) {
    first = fit_on(s.y, idx, {});
    if (!std::isfinite(o.x_max)) {
      for (int it = 0; it < 8 && first.converged; ++it) {
        const double xi = std::abs(first.p[1]);
        auto next = select(o.oz_kxi_max / xi);
        if (next == idx) break;
        if (next.size() <= np) {
          range_why = fmt::format("only {} bins with k ≤ {:g}/ξ (ξ ≈ {:.3g}): ξ is not resolved by the smallest k",
                                  next.size(), o.oz_kxi_max, xi);
          idx = next;
          break;
        }
        idx = next;
        first = fit_on(s.y, idx, first.p);
      }
    }
  }
  Core core = [&](const std::vector<double>& y, bool original, const std::vector<double>& start) {
    CoreOut out;
    out.points = idx.size();
    if (!idx.empty()) {
      out.range_min = s.x[idx.front()];
      out.range_max = s.x[idx.back()];
    }
    if (original && !range_why.empty()) {
      out.why = range_why;
      return out;
    }
    if (idx.size() < std::max(o.min_points, np + 1)) {
      out.why = fmt::format("only {} usable bins with k > 0 for {} parameters", idx.size(), np);
      return out;
    }
    NlFit fit = original ? first : fit_on(y, idx, start);
    if (!fit.converged) {
      out.why = fit.why.empty() ? "the fit did not converge" : fit.why;
      return out;
    }
    const double xi = std::abs(fit.p[1]);
    if (original && !(fit.p[0] > 0)) {
      out.why =
          fmt::format("S0 = {:.3g} ≤ 0: S(k) does not peak at k → 0 (anticorrelated forces), no OZ form", fit.p[0]);
      return out;
    }
    if (!(xi > 0)) {
      out.why = "ξ = 0";
      return out;
    }
    if (original && xi * s.x[idx.back()] < 0.5) {
      out.why = fmt::format("kξ ≤ {:.2g} over the whole range: S(k) is flat, ξ = {:.3g} is not resolved",
                            xi * s.x[idx.back()], xi);
      return out;
    }
    out.xi = xi;
    if (!fit.cov.empty()) out.fit_se = std::sqrt(fit.cov[1 * np + 1]);
    out.chi2 = fit.chi2;
    out.dof = static_cast<double>(idx.size() - np);
    out.start = fit.p;
    if (original) {
      out.details.emplace_back("S0", fit.p[0]);
      if (bg) out.details.emplace_back("background", fit.p[2]);
      out.details.emplace_back("k_xi_max", xi * s.x[idx.back()]);
    }
    return out;
  };
  return run_estimator(Estimator::ornstein_zernike, s, o, rule, core);
}

XiEstimate estimate_xi(Estimator e, const Curve& c, const XiOptions& o) {
  switch (e) {
    case Estimator::integral_ratio:
      return xi_integral_ratio(c, o);
    case Estimator::envelope:
      return xi_envelope(c, o);
    case Estimator::damped_oscillation:
      return xi_damped_oscillation(c, o);
    case Estimator::ornstein_zernike:
      return xi_ornstein_zernike(c, o);
    case Estimator::second_moment:
      return xi_second_moment(c, o);
  }
  throw std::logic_error("estimate_xi: unknown estimator");
}

XiRatio xi_ratio(double xi, double xi_se, double xi_el, double xi_el_se) {
  XiRatio r;
  if (!(xi_el > 0) || !std::isfinite(xi)) return r;
  r.ratio = xi / xi_el;
  const double a = std::isfinite(xi_se) ? xi_se / xi : 0.0;
  const double b = std::isfinite(xi_el_se) ? xi_el_se / xi_el : 0.0;
  r.standard_error = std::abs(r.ratio) * std::hypot(a, b);
  r.regime = r.ratio < network_threshold ? "binary-collision" : "network";
  r.near_threshold = std::abs(r.ratio - network_threshold) <= 2 * r.standard_error;
  return r;
}

}  // namespace grancorr::analyze
