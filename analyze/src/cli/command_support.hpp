#pragma once
// What every grancorr-analyze subcommand needs: JSON of a possibly-NaN number and the provenance
// of a results group. (Results are read through the typed readers of grancorr/formats/results/.)
// Internal to analyze/src/cli.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

// NaN and infinities are not JSON numbers: null.
nlohmann::json num(double v);

// The provenance of the group `analysis`: the command line, every option as JSON, and the identity
// (path, size, time, hash) of each input file.
formats::Provenance make_provenance(const std::string& analysis, const std::string& command_line,
                                    const nlohmann::json& options, const std::vector<std::string>& inputs);

}  // namespace grancorr::analyze
