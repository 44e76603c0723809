#pragma once
// The figures of a batch table (issue 8; the table of `grancorr-analyze batch`, group /batch of
// its HDF5 form, schema in README.md, "Batch analysis"): ξ/σ against ν for each (e, μ) on a log
// axis, ν_bc against e, f_max against ν for each (e, μ), all with error bars, and the state
// diagram e against ν (runs coloured by regime, the ν_bc(e) and ν_c(e) lines) for each μ.
// Only runs with status "ok" are drawn. Figures are described here; render_figure draws them.
#include <string>
#include <vector>

#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

struct NamedFigure {
  std::string name;  // file name without extension, e.g. "batch_xi_nu"
  Figure figure;
};

// Reads and checks every column the figures use before describing any: a missing column or one
// whose length differs from /batch/runs/path throws formats::FormatError naming `path` and the
// dataset. A figure with nothing finite to draw (e.g. no ν_bc crossing in the table) is left
// out and its name added to `skipped` with the reason.
std::vector<NamedFigure> batch_figures(const formats::ResultsReader& table, const std::string& path,
                                       std::vector<std::string>& skipped);

}  // namespace grancorr::analyze
