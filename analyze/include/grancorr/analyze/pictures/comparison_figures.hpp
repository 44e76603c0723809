#pragma once
// Figures that compare several runs (grancorr-analyze figure): C(ℓ) with each run's e^(−ℓ/ξ),
// ξ(θ) and its collapse ξ(θ)/⟨ξ⟩ with the Eq. 5 fit to all runs pooled, one P(f) panel per run,
// and a generic x–y figure from a table. Only descriptions (figure.hpp) are built here, from plain
// data the caller has read; lengths are given already in the unit the axes show (σ).
#include <string>
#include <vector>

#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/analyze/xi/anisotropy.hpp"

namespace grancorr::analyze {

// One run's C(ℓ) and the ξ drawn beside it (NaN or ≤ 0: no model line).
struct CorrelationCurve {
  std::string label;
  std::vector<double> l, C, C_err;
  double xi = 0.0;
  std::string xi_name;  // the estimator, for the legend
};

// C(ℓ) of every run (points with error bars, from its first bin with C ≠ 0) and, in the run's
// colour, A e^(−(ℓ−ℓ0)/ξ) from the run's largest |C| (ℓ0, A: the contact shell, with its sign).
// log: |C| on a log axis. The model lines are cut where they leave
// the range of the data shown, so the axes are the data's.
[[nodiscard]] Figure correlation_comparison(const std::vector<CorrelationCurve>& runs, bool log,
                                            const std::string& title, const std::string& length_unit);

// One run's ξ(θ) (θ in [0, π)), its mean ⟨ξ⟩ and its own Eq. 5 fit (a0, θ0).
struct AngularCurve {
  std::string label;
  std::vector<double> theta, xi, xi_err;  // ξ in the axis unit
  std::vector<double> ratio, ratio_err;   // ξ(θ)/⟨ξ⟩
  double mean_xi = 0.0, a0 = 0.0, theta0 = 0.0;
};

// ξ(θ) of every run with its own fit ⟨ξ⟩(1 − a0 sin 2(θ − θ0)) in the run's colour.
[[nodiscard]] Figure angular_comparison(const std::vector<AngularCurve>& runs, const std::string& title,
                                        const std::string& length_unit);

// The Eq. 5 fit (fit_eq5 of anisotropy.hpp) to the ratios of all runs pooled, weighted by their errors.
[[nodiscard]] Eq5Fit pooled_eq5_fit(const std::vector<AngularCurve>& runs);

// ξ(θ)/⟨ξ⟩ of every run and the pooled fit (its a0, θ0 in the legend).
[[nodiscard]] Figure angular_collapse(const std::vector<AngularCurve>& runs, const Eq5Fit& fit,
                                      const std::string& title);

// One run's P(f) (log bins) and P(f_bc); ratio = ξ/ξ_el (NaN: unknown, the title gives ξ alone).
struct ForceCurve {
  std::string label;
  std::vector<double> f, P, P_err;
  std::vector<double> f_bc, P_bc;
  double xi = 0.0, ratio = 0.0, ratio_err = 0.0;
  std::string length_unit;
};

// One panel per run: P(f) (points, error bars, log axis) beside P(f_bc) (line).
[[nodiscard]] std::vector<Figure> force_panels(const std::vector<ForceCurve>& runs);

// A table read from a CSV file with a header row: every cell as text, by column.
struct Table {
  std::string source;  // the file, for messages
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each as long as columns
};

// Reads RFC 4180 CSV (quoted fields may hold commas, "" is a quote). Throws std::runtime_error
// naming the file (and the line) when it cannot be read or a row has another number of fields.
[[nodiscard]] Table read_csv(const std::string& path);

struct XYOptions {
  std::string x, y, yerr, group;  // column names; yerr and group optional ("")
  bool log_y = false;
  std::string xlabel, ylabel, title;  // "" : the column names
  std::vector<double> hlines, vlines;
};

// Points joined in x order, one series per value of the group column (in order of appearance).
// Throws std::runtime_error naming the file when a column is missing, a cell of x, y or yerr is
// neither a number nor empty/NaN, or no row has finite x and y.
[[nodiscard]] Figure xy_figure(const Table& table, const XYOptions& options);

}  // namespace grancorr::analyze
