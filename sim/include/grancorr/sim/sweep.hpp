#pragma once
// Parameter sweeps: the grid ν × e × μ, the file name of each run (which gives back its values
// exactly), which runs an MPI rank does, and whether a run's file is a finished run. The manifest
// DIR/sweep.json (the runs, their parameters and status) that `grancorr-analyze batch --manifest`
// reads is formats' (grancorr/formats/sweep_manifest.hpp). The processes that do the runs are
// grancorr-sim's business (sim/src/sweep_command.cpp).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/sweep_manifest.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::sim {

using formats::SweepPoint;  // ν, e, μ

// The Cartesian grid, ν slowest, then e, then μ. Throws std::invalid_argument naming the option
// (--nu, --e, --mu) when its list is empty, holds a non-finite value or a value twice. Ranges are
// the scene's business (validate() on each run's scene).
std::vector<SweepPoint> expand_grid(const std::vector<double>& nu, const std::vector<double>& e,
                                    const std::vector<double>& mu);

// "nu0.800_e0.50_mu0.00.h5": at least 3, 2, 2 decimals, more where needed so that the name reads
// back as the exact double (two distinct values never share a name).
std::string run_file_name(const SweepPoint& p);
// The point that a name made by run_file_name stands for (no directories), nullopt for any other.
std::optional<SweepPoint> parse_run_file_name(const std::string& name);

// The runs (indices into the grid) that MPI rank `rank` of `size` does: i % size == rank, so every
// rank knows every assignment without communication. Throws std::invalid_argument on a bad rank.
std::vector<std::size_t> runs_of_rank(std::size_t n_runs, int rank, int size);

// Whether `path` is a finished run with these parameters: grancorr-sim run renames its output into
// place only after its last frame, so an existing file is complete unless it belongs to another
// run. Returns nullopt when the file is absent, "" when it holds `frames` frames and every
// parameter in `expected` with the same value, or the reason why not (one line naming the file).
std::optional<std::string> check_run_file(const std::string& path, const formats::Parameters& expected,
                                          std::int64_t frames);

}  // namespace grancorr::sim
