#include "grancorr/analyze/pictures/results_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

namespace {

// |C| spans a few decades above the noise; bins near a sign change reach far below it and would
// stretch the axis, so the log view shows at most this many decades below the top of the data.
constexpr double log_c_decades = 5.0;
// P(f): the tail bins with one or two counts are 4–5 decades below the peak; more is noise.
constexpr double log_pf_decades = 6.0;

// The amplitude A of A e^(−ℓ/ξ) through |C| in [lo, hi]: least squares in log|C| over the bins
// where |C| exceeds twice its standard error (the signal; all bins of the range if fewer than
// two do), or through the first bin with data when the estimator's range is not an ℓ range
// (Ornstein–Zernike fits S(k)).
double anchor(const std::vector<double>& l, const std::vector<double>& absC, const std::vector<double>& se, double xi,
              double lo, double hi) {
  for (const bool significant_only : {true, false}) {
    double sum = 0.0;
    int n = 0;
    if (std::isfinite(lo) && std::isfinite(hi) && hi > lo)
      for (std::size_t i = 0; i < l.size(); ++i) {
        if (l[i] < lo || l[i] > hi || !(absC[i] > 0.0)) continue;
        if (significant_only && !(i < se.size() && absC[i] > 2.0 * se[i])) continue;
        sum += std::log(absC[i]) + l[i] / xi, ++n;
      }
    if (n >= 2) return std::exp(sum / n);
  }
  for (std::size_t i = 0; i < l.size(); ++i)
    if (absC[i] > 0.0) return absC[i] * std::exp(l[i] / xi);
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<NamedFigure> corr_figures(const formats::CorrResults& corr, const formats::XiResults* xi, double sigma) {
  const double unit = sigma > 0.0 ? sigma : 1.0;
  const std::string xl = sigma > 0.0 ? "ℓ/σ" : "ℓ";
  auto l = corr.l_centers;
  for (double& x : l) x /= unit;
  const auto& C = corr.C.value;
  const auto& Ce = corr.C.error;
  std::vector<NamedFigure> out;

  Series c{l, C, Ce, "C(ℓ) ± standard error", true, false, true};
  c.band = true;
  Figure lin;
  lin.title = "Force correlation C(ℓ) (Eq. 2)";
  lin.xlabel = xl;
  lin.ylabel = "C(ℓ)";
  lin.series.push_back(c);
  lin.markers.push_back({0.0, false, ""});
  out.push_back({"corr_C", lin});

  Figure shell = lin;
  shell.title = sigma > 0.0 ? "C(ℓ): the contact shells, ℓ < 3σ" : "C(ℓ): the first quarter of the range";
  shell.x_min = 0.0;
  shell.x_max = sigma > 0.0 ? 3.0 : 0.25 * (l.empty() ? 1.0 : l.back());
  for (std::size_t i = 1; i < 3 && sigma > 0.0; ++i) shell.markers.push_back({static_cast<double>(i), true, ""});
  out.push_back({"corr_C_shell", shell});

  Figure lg;
  lg.title = "|C(ℓ)| and e#u−ℓ/ξ#d of each estimator";
  lg.xlabel = xl;
  lg.ylabel = "|C(ℓ)|";
  lg.log_y = true;
  lg.max_decades = log_c_decades;
  lg.pad_x = 0.02;  // the first and last points inside the frame
  std::vector<double> absC(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) absC[i] = std::abs(C[i]);
  Series a{l, absC, Ce, "|C(ℓ)| ± standard error", true, false};
  a.band = true;
  lg.series.push_back(a);
  if (xi != nullptr) {
    for (const auto& est : xi->estimators) {
      const double x = est.value / unit;
      if (!est.applicable || !(x > 0.0) || !std::isfinite(x)) continue;
      const bool l_range = est.name != "ornstein_zernike";
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double lo = l_range ? est.range_min / unit : nan, hi = l_range ? est.range_max / unit : nan;
      const double amp = anchor(l, absC, Ce, x, lo, hi);
      if (!std::isfinite(amp)) continue;
      Series s;
      for (double li : l) {
        s.x.push_back(li);
        s.y.push_back(amp * std::exp(-li / x));
      }
      s.label = std::isfinite(lo) ? fmt::format("{}: ξ = {:.3g} (range {:.2g}–{:.2g})", est.name, x, lo, hi)
                                  : fmt::format("{}: ξ = {:.3g}", est.name, x);
      s.dashed = true;
      s.model = true;
      lg.series.push_back(std::move(s));
    }
  }
  out.push_back({"corr_logC", lg});
  return out;
}

std::vector<NamedFigure> aniso_figures(const formats::AnisoResults& an) {
  if (!an.fit) return {};  // anisotropy not applicable: nothing to draw
  const auto& theta = an.theta;
  const double a0 = an.fit->a0, th0 = an.fit->theta0;
  Series fit;
  for (int i = 0; i <= 180; ++i) {
    const double t = std::numbers::pi * i / 180.0;
    fit.x.push_back(t);
    fit.y.push_back(1.0 - a0 * std::sin(2.0 * (t - th0)));
  }
  fit.label = fmt::format("1 − a#d0#u sin 2(θ − θ#d0#u): a#d0#u = {:.3g}, θ#d0#u = {:.3g}", a0, th0);
  fit.model = true;
  Figure f;
  f.title = "Anisotropy of the correlation length (Eq. 5)";
  f.xlabel = "θ (rad)";
  f.ylabel = "ξ(θ)/⟨ξ⟩";
  f.pad_x = 0.03;
  f.series.push_back({theta, an.fit->ratio, an.fit->ratio_se, "ξ(θ)/⟨ξ⟩ ± standard error", true, false});
  f.series.push_back(fit);
  f.markers.push_back({3.0 * std::numbers::pi / 4.0, true, "compressional axis 3π/4"});
  std::vector<NamedFigure> out;
  out.push_back({"aniso_xi_theta", f});

  Figure p = f;
  p.polar = true;
  p.title = "ξ(θ)/⟨ξ⟩, polar (dashed circle: 1)";
  p.xlabel = "";
  p.ylabel = "";
  // C(ℓ) = C(−ℓ): draw θ and θ + π.
  for (auto& s : p.series) {
    const auto n = s.x.size();
    for (std::size_t i = 0; i < n; ++i) {
      s.x.push_back(s.x[i] + std::numbers::pi);
      s.y.push_back(s.y[i]);
    }
    s.yerr.clear();
    s.model = false;  // the circle holds both
  }
  p.markers = {{3.0 * std::numbers::pi / 4.0, true, "3π/4"}};
  out.push_back({"aniso_polar", p});
  return out;
}

std::vector<NamedFigure> forces_figures(const formats::ForcesResults& forces) {
  Figure fig;
  fig.title = "Contact-force distribution";
  fig.xlabel = "f = F#dn#u/⟨F#dn#u⟩";
  fig.ylabel = "P(f)";
  fig.log_y = true;
  fig.max_decades = log_pf_decades;
  fig.pad_x = 0.02;
  const auto& p = forces.pdf_log;
  fig.series.push_back({p.centers, p.density, p.error, "P(f) ± standard error", true, false});
  Series bc{forces.pdf_bc_log.centers,
            forces.pdf_bc_log.density,
            forces.pdf_bc_log.error,
            "P(f#dbc#u), binary collisions (Eq. 4)",
            false,
            false};
  bc.band = true;
  fig.series.push_back(bc);
  fig.markers.push_back({forces.fmax.f_max, true, fmt::format("f#dmax#u = {:.3g}", forces.fmax.f_max)});
  return {{"forces_Pf", fig}};
}

namespace {
// σ, the mean diameter, from the run the correlation came from, when that file is still there.
double mean_diameter(const formats::ResultsReader& r) {
  try {
    const auto p = r.provenance(formats::ResultsGroup::corr);
    if (p.inputs.empty()) return 0.0;
    formats::TrajectoryReader run(p.inputs.front().path);
    double s = 0.0;
    for (double d : run.diameter()) s += d;
    return s / static_cast<double>(run.diameter().size());
  } catch (const std::exception&) {
    return 0.0;  // the run is gone or moved: plot ℓ in length units
  }
}
}  // namespace

std::vector<NamedFigure> results_figures(const formats::ResultsReader& r) {
  std::vector<NamedFigure> out;
  auto add = [&](std::vector<NamedFigure> v) {
    for (auto& f : v) out.push_back(std::move(f));
  };
  if (r.has(formats::ResultsGroup::corr)) {
    const formats::CorrResults corr = formats::read_corr(r);
    std::optional<formats::XiResults> xi;
    if (r.has(formats::ResultsGroup::xi)) xi = formats::read_xi(r);
    add(corr_figures(corr, xi ? &*xi : nullptr, mean_diameter(r)));
  }
  if (r.has(formats::ResultsGroup::aniso)) add(aniso_figures(formats::read_aniso(r)));
  if (r.has(formats::ResultsGroup::forces)) add(forces_figures(formats::read_forces(r)));
  return out;
}

}  // namespace grancorr::analyze
