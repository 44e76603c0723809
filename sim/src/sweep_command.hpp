#pragma once
// `grancorr-sim sweep`: the runs of a grid ν × e × μ as `grancorr-sim run` processes, N at a
// time, split across MPI ranks under mpirun; resumable; DIR/sweep.json lists them with status.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace grancorr::sim {

struct SweepOptions {
  RunOptions shared;  // options of every run (not output, checkpoint, resume, nu, e, mu)
  std::vector<double> nu, e, mu{0.0};
  std::string out;
  std::optional<int> jobs;  // unset: the cores, or 1 per rank under mpirun
  bool quiet = false;
};

void add_sweep_options(CLI::App& cmd, SweepOptions& o);

// Returns the exit code: 0 when every run is done, 1 when some failed, 128 + signal when
// interrupted (the runs then left checkpoints). Throws std::invalid_argument on bad input before
// any work.
int run_sweep(const SweepOptions& o, const std::string& command_line);

}  // namespace grancorr::sim
