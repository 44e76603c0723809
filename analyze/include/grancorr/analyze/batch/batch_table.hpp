#pragma once
// The batch table (schema fixed in docs/analyses/batch.md): rows of runs plus the
// quantities derived across them, written as HDF5 (formats::ResultsWriter: /batch with its
// provenance), CSV and JSON. Each file goes to a temporary file renamed into place.
#include <string>
#include <vector>

#include "grancorr/analyze/batch/batch_row.hpp"
#include "grancorr/analyze/batch/state_diagram.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

struct BatchDerived {
  std::vector<TransitionEstimate> nu_bc;  // one per (e, μ) group of ok rows; NaN when no crossing
  std::vector<DivergenceEstimate> nu_c;   // one per group; NaN when < 4 points or no convergence
};

// ν_bc from the columns nu, xi_ratio, xi_ratio_err; ν_c from nu, xi_integral_ratio(_err); ok rows only.
BatchDerived derive_across_runs(const std::vector<BatchRow>& rows);

// The three file names of a table: `-o X.h5` (or X.csv, X.json, or X) gives X.h5, X.csv, X.json.
struct TablePaths {
  std::string h5, csv, json;
};
TablePaths table_paths(const std::string& output);

// Writes all three. `notes` go to the HDF5 /batch attributes and the JSON top level (e.g. the ξ_el source).
void write_batch_table(const TablePaths& paths, const std::vector<BatchRow>& rows, const BatchDerived& derived,
                       const formats::Provenance& provenance,
                       const std::vector<std::pair<std::string, std::string>>& notes);

}  // namespace grancorr::analyze
