#include "grancorr/analyze/pictures/batch_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <numeric>
#include <utility>

namespace grancorr::analyze {

namespace {

// The columns of the table's runs that the figures use.
struct Runs {
  std::vector<std::string> status, regime;
  std::vector<double> nu, e, mu, sigma, xi, xi_err, f_max, f_max_err;
};

struct Derived {  // ν_bc or ν_c per (e, μ)
  std::vector<double> e, mu, value, err;
};

Runs runs_of(const formats::BatchResults& t) {
  Runs r;
  for (const auto& run : t.runs) {
    r.status.push_back(run.status);
    r.regime.push_back(run.regime);
  }
  r.nu = t.column("nu");
  r.e = t.column("e");
  r.mu = t.column("mu");
  r.sigma = t.column("sigma");
  r.xi = t.column("xi_integral_ratio");
  r.xi_err = t.column("xi_integral_ratio_err");
  r.f_max = t.column("f_max");
  r.f_max_err = t.column("f_max_err");
  return r;
}

// ν_bc or ν_c (the members `value` and `err` of the table's rows T) with their (e, μ).
template <class T>
Derived derived_of(const std::vector<T>& rows, double T::*value, double T::*err) {
  Derived d;
  for (const auto& x : rows) {
    d.e.push_back(x.e);
    d.mu.push_back(x.mu);
    d.value.push_back(x.*value);
    d.err.push_back(x.*err);
  }
  return d;
}

// Rows with status "ok", grouped by exact (e, μ) in increasing e then μ, each sorted by ν.
std::vector<std::vector<std::size_t>> groups_e_mu(const Runs& r) {
  std::map<std::pair<double, double>, std::vector<std::size_t>> g;
  for (std::size_t i = 0; i < r.nu.size(); ++i)
    if (r.status[i] == "ok" && std::isfinite(r.e[i]) && std::isfinite(r.mu[i])) g[{r.e[i], r.mu[i]}].push_back(i);
  std::vector<std::vector<std::size_t>> out;
  for (auto& [key, rows] : g) {
    std::stable_sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return r.nu[a] < r.nu[b]; });
    out.push_back(std::move(rows));
  }
  return out;
}

std::vector<double> distinct_mu(const Runs& r) {
  std::vector<double> mu;
  for (std::size_t i = 0; i < r.mu.size(); ++i)
    if (r.status[i] == "ok" && std::isfinite(r.mu[i])) mu.push_back(r.mu[i]);
  std::sort(mu.begin(), mu.end());
  mu.erase(std::unique(mu.begin(), mu.end()), mu.end());
  return mu;
}

std::string group_label(double e, double mu, bool with_mu) {
  return with_mu ? fmt::format("e = {:g}, μ = {:g}", e, mu) : fmt::format("e = {:g}", e);
}

// One series per (e, μ): value(i) ± err(i) against ν, joined points.
Figure per_group_against_nu(const Runs& r, const std::vector<std::vector<std::size_t>>& groups,
                            double (*value)(const Runs&, std::size_t), double (*err)(const Runs&, std::size_t)) {
  Figure f;
  const bool with_mu = distinct_mu(r).size() > 1;
  for (const auto& rows : groups) {
    Series s;
    s.points = true;
    s.joined = true;
    s.label = group_label(r.e[rows.front()], r.mu[rows.front()], with_mu);
    for (auto i : rows) {
      s.x.push_back(r.nu[i]);
      s.y.push_back(value(r, i));
      s.yerr.push_back(err(r, i));
    }
    f.series.push_back(std::move(s));
  }
  return f;
}

double xi_over_sigma(const Runs& r, std::size_t i) { return r.xi[i] / r.sigma[i]; }
double xi_err_over_sigma(const Runs& r, std::size_t i) { return r.xi_err[i] / r.sigma[i]; }
double fmax(const Runs& r, std::size_t i) { return r.f_max[i]; }
double fmax_err(const Runs& r, std::size_t i) { return r.f_max_err[i]; }

// The line x = value(e), y = e of the derived estimates of one μ, sorted by e.
Series derived_line(const Derived& d, double mu, const std::string& label, bool dashed) {
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < d.e.size(); ++k)
    if (d.mu[k] == mu && std::isfinite(d.value[k]) && std::isfinite(d.e[k])) idx.push_back(k);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return d.e[a] < d.e[b]; });
  Series s;
  s.label = label;
  s.dashed = dashed;
  for (auto k : idx) {
    s.x.push_back(d.value[k]);
    s.y.push_back(d.e[k]);
  }
  return s;
}

}  // namespace

std::vector<NamedFigure> batch_figures(const formats::BatchResults& table, std::vector<std::string>& skipped) {
  const Runs r = runs_of(table);
  const Derived nu_bc = derived_of(table.nu_bc, &formats::BatchTransition::nu_bc, &formats::BatchTransition::nu_bc_err);
  const Derived nu_c = derived_of(table.nu_c, &formats::BatchDivergence::nu_c, &formats::BatchDivergence::nu_c_err);
  const auto groups = groups_e_mu(r);
  const auto mus = distinct_mu(r);
  const bool several_mu = mus.size() > 1;

  std::vector<NamedFigure> out;
  auto keep = [&](std::string name, Figure f, const char* what_missing) {
    f.pad_x = 0.05;     // points at the extreme ν or e stay inside the frame
    f.headroom = 0.45;  // the legend sits above the data, not on it
    if (has_data(f)) {
      out.push_back({std::move(name), std::move(f)});
    } else {
      skipped.push_back(name + ": " + what_missing);
    }
  };

  Figure xi = per_group_against_nu(r, groups, xi_over_sigma, xi_err_over_sigma);
  xi.title = "Correlation length against packing fraction (Eq. 3, integral ratio)";
  xi.xlabel = "ν";
  xi.ylabel = "ξ/σ";
  xi.log_y = true;
  keep("batch_xi_nu", std::move(xi), "no run with status ok and a finite xi_integral_ratio and sigma");

  Figure bc;
  bc.title = "Network transition ν#dbc#u (ξ/ξ#del#u = 1.25)";
  bc.xlabel = "e";
  bc.ylabel = "ν#dbc#u";
  for (double mu : several_mu ? mus : std::vector<double>{mus.empty() ? 0.0 : mus.front()}) {
    Series s;
    s.points = true;
    s.joined = true;
    s.label = several_mu ? fmt::format("μ = {:g}", mu) : "ν#dbc#u(e)";
    std::vector<std::size_t> idx(nu_bc.e.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return nu_bc.e[a] < nu_bc.e[b]; });
    for (auto k : idx) {
      if (!mus.empty() && nu_bc.mu[k] != mu) continue;
      s.x.push_back(nu_bc.e[k]);
      s.y.push_back(nu_bc.value[k]);
      s.yerr.push_back(nu_bc.err[k]);
    }
    bc.series.push_back(std::move(s));
  }
  keep("batch_nu_bc", std::move(bc), "no (e, mu) group with a crossing (nu_bc all NaN)");

  Figure fm = per_group_against_nu(r, groups, fmax, fmax_err);
  fm.title = "Most probable contact force against packing fraction";
  fm.xlabel = "ν";
  fm.ylabel = "f#dmax#u";
  keep("batch_fmax_nu", std::move(fm), "no run with status ok and a finite f_max");

  // State diagram per μ: points by regime (a fixed series order, so colours mean the same in every
  // table), the ν_bc(e) line and the ν_c(e) line.
  for (double mu : mus) {
    Figure sd;
    sd.title = several_mu ? fmt::format("State diagram, μ = {:g}", mu) : "State diagram";
    sd.xlabel = "ν";
    sd.ylabel = "e";
    for (const char* regime : {"binary-collision", "network"}) {
      Series s;
      s.points = true;
      s.label = regime;
      for (std::size_t i = 0; i < r.nu.size(); ++i)
        if (r.status[i] == "ok" && r.mu[i] == mu && r.regime[i] == regime) {
          s.x.push_back(r.nu[i]);
          s.y.push_back(r.e[i]);
        }
      sd.series.push_back(std::move(s));
    }
    sd.series.push_back(derived_line(nu_bc, mu, "ν#dbc#u(e)", false));
    sd.series.push_back(derived_line(nu_c, mu, "ν#dc#u(e)", true));
    keep(several_mu ? fmt::format("batch_state_diagram_mu{:g}", mu) : "batch_state_diagram", std::move(sd),
         "no run with a regime");
  }
  return out;
}

}  // namespace grancorr::analyze
