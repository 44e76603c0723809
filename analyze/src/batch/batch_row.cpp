#include "grancorr/analyze/batch/batch_row.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <variant>

#include "../cli/command_support.hpp"  // interim: results reading moves to formats/
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

const std::vector<std::string>& batch_string_columns() {
  static const std::vector<std::string> c = {"path", "status", "error", "regime"};
  return c;
}

const std::vector<std::string>& batch_float_columns() {
  static const std::vector<std::string> c = {
      "nu", "e", "e_t", "mu", "N", "delta", "dt", "frames", "strain",
      "xi_integral_ratio", "xi_integral_ratio_err", "xi_envelope", "xi_envelope_err",
      "xi_damped_oscillation", "xi_damped_oscillation_err", "xi_ornstein_zernike", "xi_ornstein_zernike_err",
      "xi_second_moment", "xi_second_moment_err", "xi_el", "xi_ratio", "xi_ratio_err",
      "a0", "a0_err", "theta0", "theta0_err", "f_max", "f_max_err", "ks", "z", "cluster_mean",
      "temperature", "pressure", "tau_over_p", "sigma"};
  return c;
}

namespace {

std::size_t column_index(const std::string& column) {
  const auto& c = batch_float_columns();
  const auto it = std::find(c.begin(), c.end(), column);
  if (it == c.end()) throw std::logic_error("batch table: no column " + column);
  return static_cast<std::size_t>(it - c.begin());
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double number(const formats::ResultsReader& r, const std::string& file, const std::string& obj, const std::string& name) {
  if (const auto v = number_attribute(r, obj, name)) return *v;
  throw std::runtime_error(file + ": " + obj + ": attribute " + name + " is not a number");
}

void require(const formats::ResultsReader& r, const std::string& file, const std::string& group) {
  if (!r.exists(group)) throw std::runtime_error(file + ": " + group + ": missing");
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
  if (want("corr")) require(r, results, "/corr");
  if (want("xi")) {
    require(r, results, "/xi");
    for (const char* est : {"integral_ratio", "envelope", "damped_oscillation", "ornstein_zernike", "second_moment"}) {
      const std::string g = std::string("/xi/") + est;
      if (!r.exists(g)) continue;  // not asked of xi (--xi-args --estimators)
      row.set(std::string("xi_") + est, number(r, results, g, "value"));
      row.set(std::string("xi_") + est + "_err", number(r, results, g, "standard_error"));
    }
    const std::string ir = "/xi/integral_ratio";
    if (r.exists(ir + "/regime")) {
      row.set("xi_el", number(r, results, ir, "xi_el"));
      row.set("xi_ratio", number(r, results, ir, "ratio_to_xi_el"));
      row.set("xi_ratio_err", number(r, results, ir, "ratio_standard_error"));
      const auto reg = r.read_strings(ir + "/regime");
      if (!reg.empty()) row.regime = reg.front();
    }
  }
  if (want("aniso")) {
    require(r, results, "/aniso");
    if (number(r, results, "/aniso", "applicable") == 1.0) {
      row.set("a0", number(r, results, "/aniso", "a0"));
      row.set("a0_err", number(r, results, "/aniso", "a0_se"));
      row.set("theta0", number(r, results, "/aniso", "theta0"));
      row.set("theta0_err", number(r, results, "/aniso", "theta0_se"));
    }
  }
  if (want("forces")) {
    require(r, results, "/forces");
    row.set("f_max", number(r, results, "/forces/fmax", "f_max"));
    row.set("f_max_err", number(r, results, "/forces/fmax", "bootstrap_sd"));
    row.set("ks", number(r, results, "/forces/comparison", "ks"));
    row.set("z", number(r, results, "/forces/coordination", "z"));
    row.set("cluster_mean", number(r, results, "/forces/clusters", "mean_size"));
  }
}

}  // namespace grancorr::analyze
