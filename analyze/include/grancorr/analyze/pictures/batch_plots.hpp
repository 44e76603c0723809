#pragma once
// The figures of a batch table (the table of `grancorr-analyze batch`, formats::BatchResults,
// FORMAT.md "Results files"): ξ/σ against ν for each (e, μ) on a log
// axis, ν_bc against e, f_max against ν for each (e, μ), all with error bars, and the state
// diagram e against ν (runs coloured by regime, the ν_bc(e) and ν_c(e) lines) for each μ.
// Only runs with status "ok" are drawn. Figures are described here; render_figure draws them.
#include <string>
#include <vector>

#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/formats/results/batch_results.hpp"

namespace grancorr::analyze {

// A figure with nothing finite to draw (e.g. no ν_bc crossing in the table) is left out and its
// name added to `skipped` with the reason. (formats::read_batch checks the table on reading.)
std::vector<NamedFigure> batch_figures(const formats::BatchResults& table, std::vector<std::string>& skipped);

}  // namespace grancorr::analyze
