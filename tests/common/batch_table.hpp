#pragma once
// A small batch table in the layout of /batch (FORMAT.md, "Results files"), written dataset by
// dataset with formats::ResultsWriter (so that it can be damaged), with known points for the
// figure tests: two restitutions
// e = 0.5, 0.9 at ν = 0.3, 0.5, 0.7, 0.8 (μ = 0, σ = 1.2), binary-collision up to ν = 0.5 and
// network above, plus one failed run at (ν, e) = (0.6, 0.7) with finite values that must not be
// drawn. `broken` damages the table: "missing:<column>" leaves a column out, "short:<column>"
// writes it one entry short; "no-crossing" makes every ν_bc NaN (no group crosses).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "grancorr/formats/results/batch_results.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::test {

struct BatchTablePoints {
  std::vector<double> nu{0.3, 0.5, 0.7, 0.8, 0.3, 0.5, 0.7, 0.8, 0.6};
  std::vector<double> e{0.5, 0.5, 0.5, 0.5, 0.9, 0.9, 0.9, 0.9, 0.7};
  std::vector<double> xi_over_sigma{1.0, 1.5, 3.0, 6.0, 0.9, 1.1, 1.8, 4.0, 2.0};
  std::vector<double> f_max{0.2, 0.4, 0.6, 0.7, 0.1, 0.3, 0.5, 0.6, 0.45};
  double sigma = 1.2;
  // /batch/derived: ν_bc(e), ν_c(e) for e = 0.5, 0.9.
  std::vector<double> nu_bc{0.6, 0.65}, nu_c{0.84, 0.86};
};

inline void write_batch_table(const std::string& path, const std::string& broken = "") {
  const BatchTablePoints p;
  const std::size_t n = p.nu.size();
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::create);
  formats::Provenance prov;
  prov.analysis = "batch";
  w.begin_group("batch", prov);
  auto rows = [&](const std::string& name) { return broken == "short:" + name ? n - 1 : n; };
  auto column = [&](const std::string& name, const std::vector<double>& v) {
    if (broken == "missing:" + name) return;
    const std::vector<double> c(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rows(name)));
    w.write("/batch/runs/" + name, c, {static_cast<std::uint64_t>(c.size())});
  };
  auto strings = [&](const std::string& name, const std::vector<std::string>& v) {
    if (broken == "missing:" + name) return;
    w.write_strings("/batch/runs/" + name, {v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rows(name))});
  };
  std::vector<std::string> path_col, status, error, regime;
  std::vector<double> xi, xi_err, fmax_err, sigma(n, p.sigma), mu(n, 0.0), nan(n, NAN);
  for (std::size_t i = 0; i < n; ++i) {
    path_col.push_back("run" + std::to_string(i) + ".h5");
    const bool failed = i + 1 == n;
    status.push_back(failed ? "failed" : "ok");
    error.push_back(failed ? "run8.h5: truncated" : "");
    regime.push_back(p.nu[i] <= 0.5 ? "binary-collision" : "network");
    xi.push_back(p.xi_over_sigma[i] * p.sigma);
    xi_err.push_back(0.05 * xi.back());
    fmax_err.push_back(0.02);
  }
  strings("path", path_col);
  strings("status", status);
  strings("error", error);
  strings("regime", regime);
  column("nu", p.nu);
  column("e", p.e);
  column("mu", mu);
  column("sigma", sigma);
  column("xi_integral_ratio", xi);
  column("xi_integral_ratio_err", xi_err);
  column("f_max", p.f_max);
  column("f_max_err", fmax_err);
  for (const auto& other : formats::batch_float_columns())
    if (!(other == "nu" || other == "e" || other == "mu" || other == "sigma" || other == "xi_integral_ratio" ||
          other == "xi_integral_ratio_err" || other == "f_max" || other == "f_max_err"))
      column(other, nan);
  auto derived = [&](const std::string& g, const std::vector<std::string>& names,
                     const std::vector<std::vector<double>>& v) {
    for (std::size_t k = 0; k < names.size(); ++k)
      w.write("/batch/derived/" + g + "/" + names[k], v[k], {static_cast<std::uint64_t>(v[k].size())});
  };
  const std::vector<double> bc = broken == "no-crossing" ? std::vector<double>{NAN, NAN} : p.nu_bc;
  derived("nu_bc", {"e", "mu", "nu_bc", "nu_bc_err"}, {{0.5, 0.9}, {0.0, 0.0}, bc, {0.02, 0.03}});
  derived("nu_c", {"e", "mu", "nu_c", "nu_c_err", "alpha", "alpha_err", "chi2_dof"},
          {{0.5, 0.9}, {0.0, 0.0}, p.nu_c, {0.01, 0.02}, {1.1, 1.3}, {0.2, 0.3}, {1.0, 1.2}});
  w.write_strings("/batch/derived/nu_c/note", {"", ""});
  w.commit();
}

}  // namespace grancorr::test
