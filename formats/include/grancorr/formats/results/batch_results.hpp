#pragma once
// The /batch group of a batch table (FORMAT.md, "Results files"): one row per run of
// `grancorr-analyze batch` (its parameters and results, columns of /batch/runs), the quantities
// derived across runs (ν_bc and ν_c per (e, μ)), and notes. And the /batch_run group that batch
// leaves in each run's results file: which analysis groups it computed, with which options.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::formats {

// The columns of /batch/runs in table order: the string columns, then the float columns.
const std::vector<std::string>& batch_string_columns();
const std::vector<std::string>& batch_float_columns();

struct BatchRun {
  std::string path, status, error, regime;  // status "ok" or "failed"; error "" when ok
  std::vector<double> values;               // one per batch_float_columns(); NaN: not available
  friend bool operator==(const BatchRun&, const BatchRun&) = default;
};

// ν_bc(e, μ): where ξ/ξ_el crosses the regime threshold.
struct BatchTransition {
  double e = 0.0, mu = 0.0, nu_bc = 0.0, nu_bc_err = 0.0;
  friend bool operator==(const BatchTransition&, const BatchTransition&) = default;
};

// ν_c(e, μ) of the divergence fit ξ ∝ (ν_c − ν)^−α.
struct BatchDivergence {
  double e = 0.0, mu = 0.0, nu_c = 0.0, nu_c_err = 0.0, alpha = 0.0, alpha_err = 0.0, chi2_dof = 0.0;
  std::string note;
  friend bool operator==(const BatchDivergence&, const BatchDivergence&) = default;
};

struct BatchResults {
  std::vector<BatchRun> runs;
  std::vector<BatchTransition> nu_bc;
  std::vector<BatchDivergence> nu_c;
  std::vector<std::pair<std::string, std::string>> info;  // notes (e.g. the ξ_el source); read back in name order
  // One float column over the runs; throws std::out_of_range for a name not in batch_float_columns().
  [[nodiscard]] std::vector<double> column(std::string_view name) const;
  friend bool operator==(const BatchResults&, const BatchResults&) = default;
};

// Throws FormatError when a run does not hold one value per float column.
void write(ResultsWriter& w, const Provenance& provenance, const BatchResults& r);
BatchResults read_batch(const ResultsReader& r);

struct BatchRunResults {
  std::vector<std::string> groups;         // analysis groups computed (corr, xi, aniso, forces)
  std::vector<std::string> group_options;  // the options JSON of each group's provenance then
  friend bool operator==(const BatchRunResults&, const BatchRunResults&) = default;
};

void write(ResultsWriter& w, const Provenance& provenance, const BatchRunResults& r);
BatchRunResults read_batch_run(const ResultsReader& r);

}  // namespace grancorr::formats
