#pragma once
// One row of the batch table (its columns: formats::batch_string_columns(), batch_float_columns(),
// FORMAT.md "Results files", /batch): a run's parameters from its trajectory and its results read
// back from its results file (the groups corr, xi, aniso, forces as the subcommands wrote them).
// Not available = NaN / "".
#include <limits>
#include <string>
#include <vector>

#include "grancorr/formats/results/batch_results.hpp"

namespace grancorr::analyze {

struct BatchRow {
  std::string path;
  std::string status = "failed";  // "ok" or "failed"
  std::string error;              // "" when ok
  std::string regime;             // "binary-collision", "network" or ""
  std::vector<double> values =
      std::vector<double>(formats::batch_float_columns().size(), std::numeric_limits<double>::quiet_NaN());

  [[nodiscard]] double get(const std::string& column) const;  // throws on an unknown column
  void set(const std::string& column, double v);
};

// The run's parameters and observable means (T, p = (σxx+σyy)/2, τ/p = ⟨−σxy⟩/⟨p⟩ over the recorded
// frames, σ = mean diameter, strain = γ̇ (t_last − t_first)). Throws formats::FormatError on a bad file.
void read_run_parameters(const std::string& run, BatchRow& row);

// The results of `analyses` (names: corr, xi, aniso, forces) from a results file. Throws on a
// missing group or value.
void read_run_results(const std::string& results, const std::vector<std::string>& analyses, BatchRow& row);

}  // namespace grancorr::analyze
