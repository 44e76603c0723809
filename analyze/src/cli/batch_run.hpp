#pragma once
// One run of a batch: its analyses by the subcommands themselves (run_subcommand), into one results
// file per run, and the rule that decides whether the stored results are still up to date.
#include <string>
#include <vector>

#include "run_subcommand.hpp"

namespace grancorr::analyze {

// The paper's dilute limit in our normalisation: ξ_el = 1.013 σ (Maxwellian binary collisions with
// Δ = 0.26σ, area-normalised C; docs/references.md#the-seed-paper), σ the run's mean diameter. Used when --xi-el is not
// given.
inline constexpr double default_xi_el_over_sigma = 1.013;

struct BatchRunSpec {
  std::string run;                    // trajectory
  std::string results;                // DIR/<stem>.results.h5
  std::vector<std::string> analyses;  // in the order corr, xi, aniso, forces
  std::string corr_args, xi_args, aniso_args, forces_args;
  std::string xi_el;         // VALUE or REF.h5 as given to --xi-el; "" = the default above
  int threads = 0;           // corr --threads (0: its default, all cores)
  std::string command_line;  // of the batch, recorded in each group's provenance
};

enum class RunOutcome { computed, skipped };

// One analysis of a run: its subcommand, the arguments the batch gives it itself (input, output,
// settings) and the user's forwarded ones (--corr-args etc., split), in the order they run.
struct BatchStep {
  AddCommand add;
  std::vector<std::string> own, forwarded;
  std::string option;  // "--corr-args", ...
  std::string extra;   // the forwarded text as given
};
// `part`: the results file the steps write; `xi_el`: the value given to xi.
std::vector<BatchStep> batch_steps(const BatchRunSpec& spec, const std::string& part, const std::string& xi_el);

// Checks every step's forwarded options before any work, as completely as a command line's
// (check_subcommand_args): a bad --corr-args fails the batch with exit 2, not every run.
void check_batch_steps(const BatchRunSpec& spec);

// The identity of what a run's results depend on: the options (JSON) and the inputs (run, ξ_el reference).
std::string run_options_json(const BatchRunSpec& spec);

// True when spec.results holds a complete, up-to-date set: its /batch_run marker records the same
// options and the same input identities (path, size, mtime), and every analysis group still has
// the options it had when the marker was written.
bool results_up_to_date(const BatchRunSpec& spec);

// Skips an up-to-date run; otherwise runs the analyses into spec.results + ".part" (a copy of the
// existing results when readable, so other groups are kept), adds the marker
// and renames it over spec.results (the old results stay until the new set is complete). Throws on
// any failure (the message names the run and what is wrong).
RunOutcome process_run(const BatchRunSpec& spec);

}  // namespace grancorr::analyze
