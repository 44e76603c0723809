#include "grancorr/analyze/batch/batch_row.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

namespace {

std::size_t column_index(const std::string& column) {
  const auto& c = formats::batch_float_columns();
  const auto it = std::find(c.begin(), c.end(), column);
  if (it == c.end()) throw std::logic_error("batch table: no column " + column);
  return static_cast<std::size_t>(it - c.begin());
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

double BatchRow::get(const std::string& column) const { return values[column_index(column)]; }
void BatchRow::set(const std::string& column, double v) { values[column_index(column)] = v; }

void read_run_parameters(const std::string& run, BatchRow& row) {
  const formats::TrajectoryReader t(run);
  auto param = [&](const char* column, const char* name) {
    if (const auto v = t.parameter(name)) row.set(column, *v);
  };
  param("nu", "packing_fraction");
  param("e", "restitution_normal");
  param("e_t", "restitution_tangential");
  param("mu", "friction");
  param("delta", "diameter_halfwidth");
  param("dt", "time_step");
  row.set("N", static_cast<double>(t.grains()));
  row.set("frames", static_cast<double>(t.frames()));
  row.set("sigma", mean(t.diameter()));
  const std::int64_t T = t.frames();
  if (T == 0) return;
  if (const auto rate = t.parameter("shear_rate")) row.set("strain", *rate * (t.times().back() - t.times().front()));
  if (t.has_observable("temperature")) row.set("temperature", mean(t.observable("temperature", 0, T)));
  if (t.has_observable("stress")) {
    const auto s = t.stress(0, T);  // σxx, σxy, σyx, σyy per frame; compression positive
    double p = 0, tau = 0;
    for (std::int64_t k = 0; k < T; ++k) {
      p += 0.5 * (s[4 * k] + s[4 * k + 3]);
      tau += -s[4 * k + 1];
    }
    p /= static_cast<double>(T);
    tau /= static_cast<double>(T);
    row.set("pressure", p);
    row.set("tau_over_p", tau / p);
  }
}

void read_run_results(const std::string& results, const std::vector<std::string>& analyses, BatchRow& row) {
  const formats::ResultsReader r(results);
  auto want = [&](const char* a) { return std::find(analyses.begin(), analyses.end(), a) != analyses.end(); };
  if (want("corr")) r.require(formats::ResultsGroup::corr);
  if (want("xi")) {
    const formats::XiResults xi = formats::read_xi(r);
    for (const char* est : {"integral_ratio", "envelope", "damped_oscillation", "ornstein_zernike", "second_moment"}) {
      const auto* e = xi.find(est);
      if (!e) continue;  // not asked of xi (--xi-args --estimators)
      row.set(std::string("xi_") + est, e->value);
      row.set(std::string("xi_") + est + "_err", e->standard_error);
    }
    if (const auto* ir = xi.find("integral_ratio"); ir && ir->ratio) {
      row.set("xi_el", ir->ratio->xi_el);
      row.set("xi_ratio", ir->ratio->ratio_to_xi_el);
      row.set("xi_ratio_err", ir->ratio->ratio_standard_error);
      row.regime = ir->ratio->regime;
    }
  }
  if (want("aniso")) {
    const formats::AnisoResults a = formats::read_aniso(r);
    if (a.fit) {
      row.set("a0", a.fit->a0);
      row.set("a0_err", a.fit->a0_se);
      row.set("theta0", a.fit->theta0);
      row.set("theta0_err", a.fit->theta0_se);
    }
  }
  if (want("forces")) {
    const formats::ForcesResults f = formats::read_forces(r);
    row.set("f_max", f.fmax.f_max);
    row.set("f_max_err", f.fmax.bootstrap_sd);
    row.set("ks", f.comparison.ks);
    row.set("z", f.coordination.z);  // pooled over frames: frames without contacts count for nothing
    row.set("contacting_fraction", f.coordination.contacting_fraction);
    row.set("cluster_mean", f.clusters.mean_size);
  }
}

}  // namespace grancorr::analyze
