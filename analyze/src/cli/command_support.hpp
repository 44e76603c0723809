#pragma once
// What every grancorr-analyze subcommand needs to read options and results and report errors:
// JSON of a possibly-NaN number, the provenance of a results group, one-line errors naming the
// file and object, and checked reads from a formats::ResultsReader. Internal to analyze/src.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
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

// Throws std::runtime_error "FILE: OBJECT: WHAT" (main prints it as one line, exit code 2).
[[noreturn]] void bad(const std::string& file, const std::string& object, const std::string& what);

// The dataset `ds` of `file`; missing: an error telling to run `grancorr-analyze corr` first.
formats::DatasetValues need_corr_dataset(const formats::ResultsReader& r, const std::string& file,
                                         const std::string& ds);

// As need_corr_dataset, checked to be 1-D with `expect` values (0: any number).
std::vector<double> read_vector(const formats::ResultsReader& r, const std::string& file, const std::string& ds,
                                std::size_t expect);

// The attribute `name` of `object` as a double when it is a number (integers converted), else nothing.
std::optional<double> number_attribute(const formats::ResultsReader& r, const std::string& object,
                                       const std::string& name);

}  // namespace grancorr::analyze
