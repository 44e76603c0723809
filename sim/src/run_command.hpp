#pragma once
// `grancorr-sim run`: the options of one simulation, their command-line spelling (shared with
// `sweep`, which forwards them to each run), and the run itself.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/trajectory.hpp"
#include "grancorr/sim/scene.hpp"

namespace grancorr::sim {

struct RunOptions {
  std::string config, output = "grancorr-run.h5", checkpoint, elements = "all", author = "grancorr user";
  double warmup_strain = 5.0;
  std::int64_t record_every = 25, frames = 200, checkpoint_every = 0, stop_after = 0;
  bool float32 = false, resume = false, quiet = false;
  int compression = 0;
  // Scene overrides (unset: the config file's value or the default).
  std::optional<std::int64_t> grains, max_iterations;
  std::optional<double> nu, sigma, delta, e, et, mu, gamma, dt, T0, skin, tol, overlap_tol, relaxation, compliance;
  std::optional<std::string> solver;  // --solver: pgs or nncg
  std::optional<std::uint64_t> seed;
  std::optional<int> threads;
};

// Which options a command takes: `run` all of them; `sweep` those shared by all its runs (no
// output, checkpoint, resume or ν, e, μ: the sweep sets them per run; threads only as --threads,
// since -j is the sweep's job count).
enum class RunOptionSet { run, sweep_shared };
void add_run_options(CLI::App& cmd, RunOptions& o, RunOptionSet set);

// The scene of these options (config file, then overrides), validated and resolved; throws
// std::invalid_argument with one line naming the bad parameter.
Scene build_scene(const RunOptions& o);
// Checks the recording options; throws std::invalid_argument naming the option.
void validate_recording(const RunOptions& o);

// The `grancorr-sim run` arguments (after "run") that give these options back exactly.
std::vector<std::string> run_arguments(const RunOptions& o);

// The parameters that define a run's trajectory (scene and recording), as /parameters stores them;
// the sweep checks an existing file against them. run_simulation adds its provenance entries.
formats::Parameters run_parameters(const Scene& s, const RunOptions& o);

// Runs the simulation; returns the exit code (0, or 128 + signal after an interruption that left
// a checkpoint). Throws std::invalid_argument on bad input before any work.
int run_simulation(const RunOptions& o, const std::string& command_line);

}  // namespace grancorr::sim
