#include "grancorr/formats/results/batch_results.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "../results_io.hpp"
#include "../results_layout.hpp"

namespace grancorr::formats {

namespace L = results_layout::batch;
using results_io::In;
using results_io::join;

namespace {

using results_io::Field;
constexpr Field<BatchRun, std::string> string_columns[] = {{"path", &BatchRun::path},
                                                           {"status", &BatchRun::status},
                                                           {"error", &BatchRun::error},
                                                           {"regime", &BatchRun::regime}};
constexpr Field<BatchTransition, double> transition_columns[] = {{L::e, &BatchTransition::e},
                                                                 {L::mu, &BatchTransition::mu},
                                                                 {L::nu_bc_value, &BatchTransition::nu_bc},
                                                                 {L::nu_bc_err, &BatchTransition::nu_bc_err}};
constexpr Field<BatchDivergence, double> divergence_columns[] = {{L::e, &BatchDivergence::e},
                                                                 {L::mu, &BatchDivergence::mu},
                                                                 {L::nu_c_value, &BatchDivergence::nu_c},
                                                                 {L::nu_c_err, &BatchDivergence::nu_c_err},
                                                                 {L::alpha, &BatchDivergence::alpha},
                                                                 {L::alpha_err, &BatchDivergence::alpha_err},
                                                                 {L::chi2_dof, &BatchDivergence::chi2_dof}};
constexpr Field<BatchDivergence, std::string> divergence_notes[] = {{L::note, &BatchDivergence::note}};

}  // namespace

const std::vector<std::string>& batch_string_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names;
    for (const auto& f : string_columns) names.emplace_back(f.name);
    return names;
  }();
  return c;
}

const std::vector<std::string>& batch_float_columns() {
  static const std::vector<std::string> c = {"nu",
                                             "e",
                                             "e_t",
                                             "mu",
                                             "N",
                                             "delta",
                                             "dt",
                                             "frames",
                                             "strain",
                                             "xi_integral_ratio",
                                             "xi_integral_ratio_err",
                                             "xi_envelope",
                                             "xi_envelope_err",
                                             "xi_damped_oscillation",
                                             "xi_damped_oscillation_err",
                                             "xi_ornstein_zernike",
                                             "xi_ornstein_zernike_err",
                                             "xi_second_moment",
                                             "xi_second_moment_err",
                                             "xi_el",
                                             "xi_ratio",
                                             "xi_ratio_err",
                                             "a0",
                                             "a0_err",
                                             "theta0",
                                             "theta0_err",
                                             "f_max",
                                             "f_max_err",
                                             "ks",
                                             "z",
                                             "cluster_mean",
                                             "temperature",
                                             "pressure",
                                             "tau_over_p",
                                             "sigma",
                                             "contacting_fraction"};
  return c;
}

std::vector<double> BatchResults::column(std::string_view name) const {
  const auto& c = batch_float_columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) throw std::out_of_range("batch table: no column " + std::string(name));
  const auto k = static_cast<std::size_t>(it - c.begin());
  std::vector<double> v;
  for (const auto& r : runs) v.push_back(k < r.values.size() ? r.values[k] : std::numeric_limits<double>::quiet_NaN());
  return v;
}

void write(ResultsWriter& w, const Provenance& provenance, const BatchResults& r) {
  w.begin_group(std::string(group_name(ResultsGroup::batch)), provenance);
  const auto& floats = batch_float_columns();
  for (const auto& run : r.runs)
    if (run.values.size() != floats.size())
      throw FormatError(w.path(), L::runs,
                        "run " + run.path + ": " + std::to_string(run.values.size()) + " values for " +
                            std::to_string(floats.size()) + " columns");
  const std::uint64_t n = r.runs.size();
  results_io::write_columns(w, L::runs, r.runs, string_columns);
  std::vector<double> col(r.runs.size());
  for (std::size_t k = 0; k < floats.size(); ++k) {
    for (std::size_t i = 0; i < r.runs.size(); ++i) col[i] = r.runs[i].values[k];
    w.write(join(L::runs, floats[k]), col, {n});
  }
  results_io::write_columns(w, L::nu_bc, r.nu_bc, transition_columns);
  results_io::write_columns(w, L::nu_c, r.nu_c, divergence_columns);
  results_io::write_columns(w, L::nu_c, r.nu_c, divergence_notes);
  // Text as string datasets, not attributes (HDF5 1.10.8 and dense variable-length string attributes).
  for (const auto& [k, v] : r.info) results_io::write_one(w, join(L::info, k), v);
}

BatchResults read_batch(const ResultsReader& reader) {
  reader.require(ResultsGroup::batch);
  const In in(reader);
  BatchResults r;
  const std::uint64_t n = in.strings(join(L::runs, string_columns[0].name)).size();
  r.runs.resize(n);
  results_io::read_columns(in, L::runs, r.runs, string_columns);
  const auto& floats = batch_float_columns();
  for (auto& run : r.runs) run.values.resize(floats.size());
  for (std::size_t k = 0; k < floats.size(); ++k) {
    // contacting_fraction came after the first tables: absent there, NaN.
    if (floats[k] == "contacting_fraction" && !in.exists(join(L::runs, floats[k]))) {
      for (auto& run : r.runs) run.values[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const auto v = in.doubles(join(L::runs, floats[k]), {n});
    for (std::size_t i = 0; i < n; ++i) r.runs[i].values[k] = v[i];
  }
  r.nu_bc.resize(in.doubles(join(L::nu_bc, transition_columns[0].name)).size());
  results_io::read_columns(in, L::nu_bc, r.nu_bc, transition_columns);
  r.nu_c.resize(in.doubles(join(L::nu_c, divergence_columns[0].name)).size());
  results_io::read_columns(in, L::nu_c, r.nu_c, divergence_columns);
  results_io::read_columns(in, L::nu_c, r.nu_c, divergence_notes);
  if (in.exists(L::info))
    for (const auto& k : in.members(L::info)) r.info.emplace_back(k, in.string(join(L::info, k)));
  return r;
}

void write(ResultsWriter& w, const Provenance& provenance, const BatchRunResults& r) {
  namespace B = results_layout::batch_run;
  if (r.group_options.size() != r.groups.size())
    throw FormatError(w.path(), B::group_options, "one options text per group expected");
  w.begin_group(std::string(group_name(ResultsGroup::batch_run)), provenance);
  w.write_strings(B::groups, r.groups);
  w.write_strings(B::group_options, r.group_options);
}

BatchRunResults read_batch_run(const ResultsReader& reader) {
  namespace B = results_layout::batch_run;
  reader.require(ResultsGroup::batch_run);
  const In in(reader);
  BatchRunResults r;
  r.groups = in.strings(B::groups);
  r.group_options = in.strings(B::group_options, r.groups.size());
  return r;
}

}  // namespace grancorr::formats
