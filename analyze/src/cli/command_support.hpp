#pragma once
// What every grancorr-analyze subcommand needs: JSON of a possibly-NaN number and the provenance
// of a results group. (Results are read through the typed readers of grancorr/formats/results/.)
// Internal to analyze/src/cli.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

// NaN and infinities are not JSON numbers: null.
nlohmann::json num(double v);

// The provenance of the group `analysis`: the command line, every option as JSON, and the identity
// (path, size, time, hash) of each input file.
formats::Provenance make_provenance(const std::string& analysis, const std::string& command_line,
                                    const nlohmann::json& options, const std::vector<std::string>& inputs);

// The runs a command pools (corr, forces) must be distinct runs of one state: refuses the same
// file twice (by device and inode: also through another path or a link), a copy of a run (the same
// steps and first-frame positions), and, unless allow_mixed_states, runs that differ in ν, e, μ, N
// or Δ (the /parameters of FORMAT.md). Pooling either would give wrong values or error bars
// without a word. Reads the runs the command's FrameSource has open (each file opened once).
void check_pooled_runs(const FrameSource& src, bool allow_mixed_states);

}  // namespace grancorr::analyze
