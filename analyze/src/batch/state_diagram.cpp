#include "grancorr/analyze/batch/state_diagram.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_vector.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "grancorr/analyze/stats/gsl_errors_off.hpp"
#include "grancorr/analyze/stats/linear_fit.hpp"

namespace grancorr::analyze {

std::vector<std::vector<StatePoint>> group_by_e_mu(const std::vector<StatePoint>& points) {
  std::vector<std::vector<StatePoint>> groups;
  for (const auto& p : points) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.front().e == p.e && g.front().mu == p.mu; });
    if (it == groups.end())
      groups.push_back({p});
    else
      it->push_back(p);
  }
  return groups;
}

namespace {

struct Series {
  std::vector<double> nu, y, se;
};

// Usable points sorted by ν, equal ν merged into their inverse-variance weighted mean (gsl_interp
// needs strictly increasing abscissae).
Series sorted_series(const std::vector<StatePoint>& group, bool ratio) {
  std::map<double, std::pair<double, double>> acc;  // ν -> (Σ w y, Σ w)
  for (const auto& p : group) {
    const double y = ratio ? p.xi_ratio : p.xi, s = ratio ? p.xi_ratio_err : p.xi_err;
    if (!std::isfinite(p.nu) || !std::isfinite(y) || !std::isfinite(s) || !(s > 0)) continue;
    auto& a = acc[p.nu];
    a.first += y / (s * s);
    a.second += 1.0 / (s * s);
  }
  Series out;
  for (const auto& [nu, a] : acc) {
    out.nu.push_back(nu);
    out.y.push_back(a.first / a.second);
    out.se.push_back(1.0 / std::sqrt(a.second));
  }
  return out;
}

struct InterpDeleter {
  void operator()(gsl_interp* p) const { gsl_interp_free(p); }
};
struct AccelDeleter {
  void operator()(gsl_interp_accel* p) const { gsl_interp_accel_free(p); }
};
struct SolverDeleter {
  void operator()(gsl_root_fsolver* p) const { gsl_root_fsolver_free(p); }
};

struct InterpCall {
  const gsl_interp* interp;
  const Series* s;
  gsl_interp_accel* acc;
  double threshold;
};

double interp_minus_threshold(double nu, void* params) {
  const auto* c = static_cast<const InterpCall*>(params);
  return gsl_interp_eval(c->interp, c->s->nu.data(), c->s->y.data(), nu, c->acc) - c->threshold;
}

}  // namespace

TransitionEstimate transition_crossing(const std::vector<StatePoint>& group, double threshold) {
  TransitionEstimate t;
  if (group.empty()) return t;
  t.e = group.front().e;
  t.mu = group.front().mu;
  const Series s = sorted_series(group, true);
  t.points = s.nu.size();
  if (s.nu.size() < 2) return t;
  std::size_t first = s.nu.size();
  for (std::size_t i = 0; i + 1 < s.nu.size(); ++i) {
    if (s.y[i] < threshold && s.y[i + 1] >= threshold) {
      ++t.crossings;
      if (first == s.nu.size()) first = i;
    }
  }
  if (first == s.nu.size()) return t;
  const GslErrorsOff guard;
  std::unique_ptr<gsl_interp, InterpDeleter> interp(gsl_interp_alloc(gsl_interp_linear, s.nu.size()));
  std::unique_ptr<gsl_interp_accel, AccelDeleter> acc(gsl_interp_accel_alloc());
  if (gsl_interp_init(interp.get(), s.nu.data(), s.y.data(), s.nu.size()) != GSL_SUCCESS)
    throw std::runtime_error("state diagram: interpolation of xi/xi_el over nu failed");
  const std::size_t i = first;
  double root = s.nu[i + 1];
  if (s.y[i + 1] > threshold) {  // else the crossing is the upper point itself
    InterpCall call{interp.get(), &s, acc.get(), threshold};
    gsl_function f{&interp_minus_threshold, &call};
    std::unique_ptr<gsl_root_fsolver, SolverDeleter> solver(gsl_root_fsolver_alloc(gsl_root_fsolver_brent));
    gsl_root_fsolver_set(solver.get(), &f, s.nu[i], s.nu[i + 1]);
    for (int it = 0; it < 200; ++it) {
      if (gsl_root_fsolver_iterate(solver.get()) != GSL_SUCCESS) break;
      root = gsl_root_fsolver_root(solver.get());
      if (gsl_root_test_interval(gsl_root_fsolver_x_lower(solver.get()), gsl_root_fsolver_x_upper(solver.get()), 0,
                                 1e-14) == GSL_SUCCESS)
        break;
    }
  }
  t.nu_bc = root;
  const double a = s.y[i], b = s.y[i + 1], c = threshold, dnu = s.nu[i + 1] - s.nu[i];
  const double d2 = (b - a) * (b - a);
  t.nu_bc_err = std::abs(dnu) *
                std::sqrt((c - b) * (c - b) * s.se[i] * s.se[i] + (c - a) * (c - a) * s.se[i + 1] * s.se[i + 1]) / d2;
  return t;
}

namespace {

struct FitData {
  const Series* s;
  double nu_top;
};

// Residuals (model − ξ)/se with model = e^a (ν_top + e^u − ν)^(−α), parameters (a, u, α).
int residuals(const gsl_vector* p, void* params, gsl_vector* f) {
  const auto* d = static_cast<const FitData*>(params);
  const double A = std::exp(gsl_vector_get(p, 0)), gap = std::exp(gsl_vector_get(p, 1)), alpha = gsl_vector_get(p, 2);
  for (std::size_t k = 0; k < d->s->nu.size(); ++k) {
    const double dist = d->nu_top + gap - d->s->nu[k];
    gsl_vector_set(f, k, (A * std::pow(dist, -alpha) - d->s->y[k]) / d->s->se[k]);
  }
  return GSL_SUCCESS;
}

int jacobian(const gsl_vector* p, void* params, gsl_matrix* J) {
  const auto* d = static_cast<const FitData*>(params);
  const double A = std::exp(gsl_vector_get(p, 0)), gap = std::exp(gsl_vector_get(p, 1)), alpha = gsl_vector_get(p, 2);
  for (std::size_t k = 0; k < d->s->nu.size(); ++k) {
    const double dist = d->nu_top + gap - d->s->nu[k];
    const double m = A * std::pow(dist, -alpha), w = 1.0 / d->s->se[k];
    gsl_matrix_set(J, k, 0, m * w);
    gsl_matrix_set(J, k, 1, -alpha * m / dist * gap * w);
    gsl_matrix_set(J, k, 2, -m * std::log(dist) * w);
  }
  return GSL_SUCCESS;
}

struct WorkspaceDeleter {
  void operator()(gsl_multifit_nlinear_workspace* w) const { gsl_multifit_nlinear_free(w); }
};
struct MatrixDeleter {
  void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
};
struct VectorDeleter {
  void operator()(gsl_vector* v) const { gsl_vector_free(v); }
};

}  // namespace

DivergenceEstimate divergence_fit(const std::vector<StatePoint>& group, double threshold) {
  DivergenceEstimate d;
  if (group.empty()) return d;
  d.e = group.front().e;
  d.mu = group.front().mu;
  std::vector<StatePoint> network;  // a point without a finite ratio has no known regime: left out
  for (const auto& p : group)
    if (std::isfinite(p.xi_ratio) && p.xi_ratio >= threshold) network.push_back(p);
  const Series s = sorted_series(network, false);
  d.points = s.nu.size();
  if (s.nu.size() < 4) {
    d.note = fmt::format("{} network-regime points (xi/xi_el >= {:g}) with xi and its error, need 4", s.nu.size(),
                         threshold);
    return d;
  }
  for (double y : s.y)
    if (!(y > 0)) {
      d.note = "xi <= 0 at some nu: no power law";
      return d;
    }
  const double top = s.nu.back(), span = s.nu.back() - s.nu.front();
  // Start: for a few trial gaps ν_c − max ν, the weighted linear fit of log ξ = log A − α log(ν_c − ν);
  // the gap with the smallest χ² of that linearised fit seeds the nonlinear fit.
  double best_chi2 = std::numeric_limits<double>::infinity(), a0 = 0, u0 = 0, alpha0 = 1;
  for (double g : {0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0}) {
    const double gap = g * std::max(span, 1e-3);
    std::vector<double> X, y, w;  // rows (1, log(ν_c − ν))
    for (std::size_t k = 0; k < s.nu.size(); ++k) {
      X.push_back(1.0);
      X.push_back(std::log(top + gap - s.nu[k]));
      y.push_back(std::log(s.y[k]));
      w.push_back((s.y[k] / s.se[k]) * (s.y[k] / s.se[k]));  // se of log ξ ≈ se/ξ
    }
    const LinFit lf = linear_fit(X, 2, y, w);
    if (!lf.ok) continue;
    if (lf.chi2 < best_chi2) {
      best_chi2 = lf.chi2;
      a0 = lf.c[0];
      u0 = std::log(gap);
      alpha0 = -lf.c[1];
    }
  }
  const GslErrorsOff guard;
  FitData data{&s, top};
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = residuals;
  fdf.df = jacobian;
  fdf.fvv = nullptr;
  fdf.n = s.nu.size();
  fdf.p = 3;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, WorkspaceDeleter> w(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, fdf.n, fdf.p));
  std::unique_ptr<gsl_vector, VectorDeleter> p0(gsl_vector_alloc(3));
  gsl_vector_set(p0.get(), 0, a0);
  gsl_vector_set(p0.get(), 1, u0);
  gsl_vector_set(p0.get(), 2, alpha0);
  gsl_multifit_nlinear_init(p0.get(), &fdf, w.get());
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 1e-12, nullptr, nullptr, &info, w.get());
  const gsl_vector* p = gsl_multifit_nlinear_position(w.get());
  if (status != GSL_SUCCESS) {
    // Where it stopped tells which way it ran off (ν_c onto the last point, or away to infinity).
    d.note = fmt::format("the fit did not converge ({}); it stopped at nu_c - max nu = {:.2g}, alpha = {:.2g}",
                         gsl_strerror(status), std::exp(gsl_vector_get(p, 1)), gsl_vector_get(p, 2));
    return d;
  }
  std::unique_ptr<gsl_matrix, MatrixDeleter> cov(gsl_matrix_alloc(3, 3));
  gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w.get()), 0.0, cov.get());
  const double a = gsl_vector_get(p, 0), u = gsl_vector_get(p, 1);
  const gsl_vector* f = gsl_multifit_nlinear_residual(w.get());
  double chi2 = 0;
  gsl_blas_ddot(f, f, &chi2);
  const double gap = std::exp(u), gap_err = gap * std::sqrt(gsl_matrix_get(cov.get(), 1, 1));
  const double alpha = gsl_vector_get(p, 2), alpha_err = std::sqrt(gsl_matrix_get(cov.get(), 2, 2));
  d.chi2 = chi2;
  d.chi2_dof = chi2 / static_cast<double>(s.nu.size() - 3);
  if (!std::isfinite(gap_err) || !std::isfinite(alpha_err)) {
    d.note = "the fit's covariance is singular: nu_c and alpha are not determined";
    return d;
  }
  // A gap within 2 of its own errors (the same 2 σ as for α) means ν_c could be the last point
  // itself: the pinning of a fit without a divergence in the data, not an estimate.
  if (!(gap > 2 * gap_err)) {
    d.note = fmt::format("nu_c - max nu = {:.2g} +- {:.2g}: the data do not bound nu_c above the last point (2 sigma)",
                         gap, gap_err);
    return d;
  }
  if (!(alpha > 2 * alpha_err)) {
    d.note = fmt::format("alpha = {:.2g} +- {:.2g} is not significantly positive (2 sigma): no divergence", alpha,
                         alpha_err);
    return d;
  }
  d.amplitude = std::exp(a);
  d.amplitude_err = d.amplitude * std::sqrt(gsl_matrix_get(cov.get(), 0, 0));
  d.nu_c = top + gap;
  d.nu_c_err = gap_err;
  d.alpha = alpha;
  d.alpha_err = alpha_err;
  return d;
}

}  // namespace grancorr::analyze
