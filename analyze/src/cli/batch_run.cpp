#include "batch_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

#include "commands.hpp"
#include "grancorr/formats/results/batch_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "run_subcommand.hpp"

namespace grancorr::analyze {

namespace {

bool is_number(const std::string& s) {
  try {
    std::size_t pos = 0;
    (void)std::stod(s, &pos);
    return pos == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<formats::InputIdentity> input_identities(const BatchRunSpec& spec) {
  std::vector<formats::InputIdentity> in{formats::InputIdentity::of(spec.run)};
  if (!spec.xi_el.empty() && !is_number(spec.xi_el)) in.push_back(formats::InputIdentity::of(spec.xi_el));
  return in;
}

bool has(const std::vector<std::string>& v, const char* s) { return std::find(v.begin(), v.end(), s) != v.end(); }

}  // namespace

std::string run_options_json(const BatchRunSpec& spec) {
  nlohmann::json j = {
      {"analyses", spec.analyses},
      {"corr_args", spec.corr_args},
      {"xi_args", spec.xi_args},
      {"aniso_args", spec.aniso_args},
      {"forces_args", spec.forces_args},
      {"xi_el",
       spec.xi_el.empty() ? fmt::format("default: {} x mean diameter", default_xi_el_over_sigma) : spec.xi_el}};
  return j.dump();
}

bool results_up_to_date(const BatchRunSpec& spec) {
  if (!std::filesystem::exists(spec.results)) return false;
  try {
    const formats::ResultsReader r(spec.results);
    if (!r.has(formats::ResultsGroup::batch_run)) return false;
    const formats::Provenance p = r.provenance(formats::ResultsGroup::batch_run);
    if (p.options_json != run_options_json(spec)) return false;
    if (p.inputs != input_identities(spec)) return false;
    const formats::BatchRunResults done = formats::read_batch_run(r);
    if (done.groups != spec.analyses) return false;
    for (std::size_t k = 0; k < done.groups.size(); ++k) {
      const auto g = formats::results_group(done.groups[k]);
      if (!g || !r.has(*g) || r.provenance(*g).options_json != done.group_options[k]) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;  // an unreadable results file is recomputed, not trusted
  }
}

std::vector<BatchStep> batch_steps(const BatchRunSpec& spec, const std::string& part, const std::string& xi_el) {
  std::vector<BatchStep> steps;
  const auto& a = spec.analyses;
  const auto add = [&](AddCommand cmd, std::vector<std::string> own, const std::string& extra, const char* option) {
    steps.push_back({cmd, std::move(own), split_arguments(extra), option, extra});
  };
  if (has(a, "corr")) {
    std::vector<std::string> own{"corr", spec.run, "-o", part, "-q"};
    if (spec.threads > 0) own.insert(own.end(), {"--threads", std::to_string(spec.threads)});
    add(add_corr_command, own, spec.corr_args, "--corr-args");
  }
  if (has(a, "xi")) add(add_xi_command, {"xi", part, "--xi-el", xi_el}, spec.xi_args, "--xi-args");
  if (has(a, "aniso")) add(add_aniso_command, {"aniso", part}, spec.aniso_args, "--aniso-args");
  if (has(a, "forces")) add(add_forces_command, {"forces", spec.run, "-o", part}, spec.forces_args, "--forces-args");
  return steps;
}

void check_batch_steps(const BatchRunSpec& spec) {
  // xi and aniso write into their input (the run's .part): an -o would send their group elsewhere.
  for (const auto& step : batch_steps(spec, "batch-options-check.results.h5", spec.xi_el.empty() ? "1" : spec.xi_el))
    if (!step.forwarded.empty())
      check_subcommand_args(step.add, step.own, step.forwarded, {"-o"}, step.option + " '" + step.extra + "'");
}

RunOutcome process_run(const BatchRunSpec& spec) {
  if (results_up_to_date(spec)) return RunOutcome::skipped;
  const std::string part = spec.results + ".part";
  std::error_code ec;
  std::filesystem::remove(part, ec);
  struct RemovePart {  // a failed run leaves no half-made set behind
    const std::string& path;
    bool keep = false;
    ~RemovePart() {
      std::error_code e;
      if (!keep) std::filesystem::remove(path, e);
    }
  } cleanup{part};
  // Start from the existing results (when readable) so that groups other than ours (e.g. from a
  // user's own `xi -o`) survive; each analysis then replaces its own group.
  if (std::filesystem::exists(spec.results)) {
    bool readable = true;
    try {
      const formats::ResultsReader probe(spec.results);
    } catch (const std::exception&) {
      readable = false;
    }
    if (readable) std::filesystem::copy_file(spec.results, part, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error(spec.results + ": cannot copy to " + part + ": " + ec.message());
  }

  std::string xi_el = spec.xi_el;
  if (xi_el.empty()) {
    const formats::TrajectoryReader t(spec.run);
    const auto& d = t.diameter();
    const double sigma = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
    xi_el = fmt::format("{:.17g}", default_xi_el_over_sigma * sigma);
  }
  for (const auto& step : batch_steps(spec, part, xi_el)) {
    std::vector<std::string> args = step.own;
    args.insert(args.end(), step.forwarded.begin(), step.forwarded.end());
    std::string line = spec.command_line + "  [batch step:";
    for (const auto& a : args) line += " " + a;
    line += "]";
    if (run_subcommand(step.add, args, line, step.option + " '" + step.extra + "'", true) != 0)
      throw std::runtime_error(args.front() + " failed");
  }
  const auto& a = spec.analyses;

  formats::BatchRunResults done;
  done.groups = a;
  {
    const formats::ResultsReader r(part);
    for (const auto& name : a) {
      const auto g = formats::results_group(name);
      if (!g) throw std::logic_error("batch: no results group " + name);
      done.group_options.push_back(r.provenance(*g).options_json);
    }
  }
  {
    formats::Provenance p;
    p.analysis = "batch_run";
    p.command_line = spec.command_line;
    p.options_json = run_options_json(spec);
    p.inputs = input_identities(spec);
    formats::ResultsWriter w(part, formats::ResultsWriter::Mode::update);
    formats::write(w, p, done);
    w.commit();
  }
  std::filesystem::rename(part, spec.results, ec);
  if (ec) throw std::runtime_error(spec.results + ": cannot rename " + part + " into place: " + ec.message());
  cleanup.keep = true;
  return RunOutcome::computed;
}

}  // namespace grancorr::analyze
