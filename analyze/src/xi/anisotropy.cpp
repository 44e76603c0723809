#include "grancorr/analyze/xi/anisotropy.hpp"

#include "grancorr/analyze/stats/linear_fit.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace grancorr::analyze {
namespace {

constexpr double pi = std::numbers::pi;

std::vector<double> weights_of(const std::vector<double>& sigma, std::size_t n) {
  std::vector<double> w(n, 1.0);
  bool all = sigma.size() == n;
  for (std::size_t i = 0; all && i < n; ++i) all = std::isfinite(sigma[i]) && sigma[i] > 0;
  if (all)
    for (std::size_t i = 0; i < n; ++i) w[i] = 1 / (sigma[i] * sigma[i]);
  return w;
}

// Extended fit y = c0 + Σ_{n=1}^{N} (c_n cos 2nθ + s_n sin 2nθ): coefficients [c0, c1, s1, c2, s2, …].
LinFit fit_fourier(const std::vector<double>& theta, const std::vector<double>& y, const std::vector<double>& w,
                   int N) {
  const std::size_t m = 1 + 2 * static_cast<std::size_t>(N);
  std::vector<double> X(theta.size() * m);
  for (std::size_t i = 0; i < theta.size(); ++i) {
    X[i * m] = 1;
    for (int n = 1; n <= N; ++n) {
      X[i * m + 2 * static_cast<std::size_t>(n) - 1] = std::cos(2 * n * theta[i]);
      X[i * m + 2 * static_cast<std::size_t>(n)] = std::sin(2 * n * theta[i]);
    }
  }
  return linear_fit(X, m, y, w);
}

double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

double wrap_half_pi(double a) noexcept {
  double r = std::remainder(a, pi);  // in [−π/2, π/2]
  if (r <= -pi / 2) r += pi;
  return r;
}

Eq5Fit fit_eq5(const std::vector<double>& theta, const std::vector<double>& y, const std::vector<double>& sigma) {
  Eq5Fit f;
  const std::size_t n = theta.size();
  if (y.size() != n || n < 3) return f;
  // ξ/⟨ξ⟩ − 1 = −u sin 2θ + v cos 2θ
  std::vector<double> X(2 * n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    X[2 * i] = -std::sin(2 * theta[i]);
    X[2 * i + 1] = std::cos(2 * theta[i]);
    r[i] = y[i] - 1;
  }
  const std::vector<double> w = weights_of(sigma, n);
  LinFit l = linear_fit(X, 2, r, w);
  if (!l.ok) return f;
  bool weighted = false;
  for (double wi : w) weighted = weighted || wi != 1.0;
  if (!weighted && n > 2)  // no σ given: the scatter about the fit sets the scale of the covariance
    for (double& c : l.cov) c *= l.chi2 / static_cast<double>(n - 2);
  f.ok = true;
  f.u = l.c[0];
  f.v = l.c[1];
  f.cov_uu = l.cov[0];
  f.cov_uv = l.cov[1];
  f.cov_vv = l.cov[3];
  f.chi2 = l.chi2;
  f.a0 = std::hypot(f.u, f.v);
  f.theta0 = wrap_half_pi(0.5 * std::atan2(f.v, f.u));
  if (f.a0 > 0) {
    const double a2 = f.a0 * f.a0;
    f.a0_se = std::sqrt(std::max(0.0, (f.u * f.u * f.cov_uu + f.v * f.v * f.cov_vv + 2 * f.u * f.v * f.cov_uv) / a2));
    // 2θ0 = atan2(v, u): d(2θ0) = (u dv − v du)/a0²
    f.theta0_se =
        0.5 * std::sqrt(std::max(0.0, f.v * f.v * f.cov_uu + f.u * f.u * f.cov_vv - 2 * f.u * f.v * f.cov_uv)) / a2;
  }
  return f;
}

AnisotropyResult anisotropy(const AngularCorrelation& ac, const AnisotropyOptions& opt) {
  const std::size_t nt = ac.theta.size();
  if (nt != ac.curves.size())
    throw std::invalid_argument(fmt::format("anisotropy: {} angles but {} curves", nt, ac.curves.size()));
  if (nt < 3) throw std::invalid_argument(fmt::format("anisotropy: {} angular bins; Eq. 5 needs at least 3", nt));
  for (std::size_t j = 0; j < nt; ++j) {
    if (!(ac.theta[j] >= 0 && ac.theta[j] < pi))
      throw std::invalid_argument(fmt::format("anisotropy: θ = {:g} of bin {} is outside [0, π)", ac.theta[j], j));
    ac.curves[j].validate(fmt::format("C(ℓ, θ bin {})", j));
    if (ac.curves[j].blocks.size() != ac.curves[0].blocks.size())
      throw std::invalid_argument("anisotropy: the angular bins have different numbers of block samples");
  }

  AnisotropyResult res;
  res.theta = ac.theta;
  XiOptions xo = opt.xi;
  xo.bootstrap = false;
  auto xi_of = [&](std::size_t j, const std::vector<double>& y) {
    Curve c;  // the bins and errors of bin j with the replicate's values (no block samples needed)
    c.x = ac.curves[j].x;
    c.edges = ac.curves[j].edges;
    c.se = ac.curves[j].se;
    c.y = y;
    return estimate_xi(opt.estimator, c, xo);
  };

  // On the data.
  for (std::size_t j = 0; j < nt; ++j) {
    res.xi.push_back(estimate_xi(opt.estimator, ac.curves[j], xo));
    if (!res.xi.back().applicable()) {
      res.not_applicable = fmt::format("ξ(θ) by {} not applicable in the bin θ = {:.4f}: {}",
                                       estimator_name(opt.estimator), ac.theta[j], res.xi.back().not_applicable);
      return res;
    }
  }
  std::vector<double> xi(nt);
  for (std::size_t j = 0; j < nt; ++j) xi[j] = *res.xi[j].value;
  double mean = 0;
  for (double v : xi) mean += v;
  mean /= static_cast<double>(nt);
  res.mean_xi = mean;
  res.ratio.resize(nt);
  for (std::size_t j = 0; j < nt; ++j) res.ratio[j] = xi[j] / mean;

  // Joint bootstrap of ξ(θ_j) over all bins with the same block draws.
  std::vector<ResampleInput> inputs(nt);
  for (std::size_t j = 0; j < nt; ++j) {
    const Curve& c = ac.curves[j];
    inputs[j] = ResampleInput{&c.y, &c.se, &c.blocks, c.block_weights.empty() ? nullptr : &c.block_weights};
  }
  Statistic stat = [&](const std::vector<std::vector<double>>& curves) -> std::optional<std::vector<double>> {
    std::vector<double> out(nt);
    for (std::size_t j = 0; j < nt; ++j) {
      XiEstimate e = xi_of(j, curves[j]);
      if (!e.applicable()) return std::nullopt;
      out[j] = *e.value;
    }
    return out;
  };
  BootstrapResult boot = bootstrap(inputs, stat, opt.xi.bootstrap_options);
  res.error_method = boot.describe();
  const bool have_boot = boot.succeeded >= 2;
  const double corr = boot.method == BootstrapMethod::block && boot.blocks > 1
                          ? std::sqrt(static_cast<double>(boot.blocks) / static_cast<double>(boot.blocks - 1))
                          : 1.0;
  const std::size_t R = boot.succeeded;
  // Replicate ratios and means.
  std::vector<std::vector<double>> rep_ratio(R, std::vector<double>(nt));
  std::vector<double> rep_mean(R);
  for (std::size_t r = 0; r < R; ++r) {
    double m = 0;
    for (std::size_t j = 0; j < nt; ++j) m += boot.samples[j][r];
    m /= static_cast<double>(nt);
    rep_mean[r] = m;
    for (std::size_t j = 0; j < nt; ++j) rep_ratio[r][j] = boot.samples[j][r] / m;
  }
  res.ratio_se.assign(nt, std::numeric_limits<double>::quiet_NaN());
  if (have_boot) {
    for (std::size_t j = 0; j < nt; ++j) {
      res.xi[j].standard_error = boot.standard_error(j);
      res.xi[j].error_method = "joint " + boot.describe();
      std::vector<double> col(R);
      for (std::size_t r = 0; r < R; ++r) col[r] = rep_ratio[r][j];
      res.ratio_se[j] = corr * sd_of(col);
    }
    res.mean_xi_se = corr * sd_of(rep_mean);
  }

  // Eq. 5 on the data, weighted by the bootstrap variances of the ratios.
  Eq5Fit f = fit_eq5(ac.theta, res.ratio, res.ratio_se);
  if (!f.ok) {
    res.not_applicable = "the linear fit of Eq. 5 failed";
    return res;
  }
  res.a0 = f.a0;
  res.theta0 = f.theta0;
  res.a0_fit_se = f.a0_se;
  res.theta0_fit_se = f.theta0_se;
  res.chi2 = f.chi2;
  res.dof = static_cast<double>(nt) - 2;
  res.p_value = have_boot && res.dof > 0 ? gsl_cdf_chisq_Q(f.chi2, res.dof) : std::numeric_limits<double>::quiet_NaN();
  res.theta_max = std::fmod(f.theta0 + 3 * pi / 4 + 2 * pi, pi);
  res.compression_offset = wrap_half_pi(res.theta_max - compressional_axis);
  res.theta_max_bin = ac.theta[static_cast<std::size_t>(std::max_element(xi.begin(), xi.end()) - xi.begin())];

  // Extended Fourier fit.
  const int N = std::max(1, std::min(opt.harmonics, static_cast<int>((nt - 1) / 2)));
  const std::vector<double> w = weights_of(res.ratio_se, nt);
  LinFit ext = fit_fourier(ac.theta, res.ratio, w, N);
  if (ext.ok) {
    for (int n = 1; n <= N; ++n) {
      Harmonic h;
      h.n = n;
      h.cos_coef = ext.c[2 * static_cast<std::size_t>(n) - 1];
      h.sin_coef = ext.c[2 * static_cast<std::size_t>(n)];
      h.amplitude = std::hypot(h.cos_coef, h.sin_coef);
      res.harmonics.push_back(h);
    }
    res.extended_chi2 = ext.chi2;
    res.extended_dof = static_cast<double>(nt) - static_cast<double>(1 + 2 * N);
    res.extended_p_value = have_boot && res.extended_dof > 0 ? gsl_cdf_chisq_Q(ext.chi2, res.extended_dof)
                                                             : std::numeric_limits<double>::quiet_NaN();
  }

  // The same fits on every replicate (same weights), for bootstrap errors of a0, θ0, harmonics.
  if (have_boot) {
    std::vector<double> a0s, dth, dmax;
    std::vector<std::vector<double>> amps(res.harmonics.size());
    for (std::size_t r = 0; r < R; ++r) {
      Eq5Fit fr = fit_eq5(ac.theta, rep_ratio[r], res.ratio_se);
      if (fr.ok) {
        a0s.push_back(fr.a0);
        dth.push_back(wrap_half_pi(fr.theta0 - f.theta0));
      }
      LinFit er = fit_fourier(ac.theta, rep_ratio[r], w, N);
      if (er.ok)
        for (std::size_t h = 0; h < res.harmonics.size(); ++h)
          amps[h].push_back(std::hypot(er.c[2 * h + 1], er.c[2 * h + 2]));
    }
    res.a0_se = corr * sd_of(a0s);
    res.theta0_se = corr * sd_of(dth);
    res.theta_max_se = res.theta0_se;
    for (std::size_t h = 0; h < res.harmonics.size(); ++h) res.harmonics[h].amplitude_se = corr * sd_of(amps[h]);
  } else {
    res.a0_se = res.a0_fit_se;
    res.theta0_se = res.theta0_fit_se;
    res.theta_max_se = res.theta0_fit_se;
  }
  return res;
}

}  // namespace grancorr::analyze
