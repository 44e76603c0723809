#pragma once
// Checkpoints: the complete state of a run — scene, grains (positions, peculiar velocities, spins,
// radii, Verlet displacements), box and offset, the Verlet list with its warm-start impulses and
// rebuild bookkeeping, step and counters, and the run's recording progress — so that a resumed
// run is bit-identical to an uninterrupted one. Binary, native byte order (same machine), written
// to PATH.tmp and renamed, so a kill during the write leaves the previous checkpoint intact.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "grancorr/sim/stepper.hpp"

namespace grancorr::sim {

struct RunProgress {
  std::int64_t frames_recorded = 0;
  std::vector<double> temperature, pressure, shear_stress, coordination;  // per recorded frame
  std::vector<double> contacting_fraction;                                // per recorded frame
  std::int64_t iterations_sum = 0, iterations_max = 0;                    // over recorded steps
  double max_overlap = 0.0;
  std::string output_part;  // the temporary trajectory file being written
  // The run's recording options (option, value as text), which shape the file as much as the
  // scene does: a resume refuses any that differ.
  std::vector<std::pair<std::string, std::string>> recording;
};

void write_checkpoint(const std::string& path, const Simulation& sim, const RunProgress& progress);

// Reads a checkpoint; throws std::runtime_error naming the file when it is not a valid one.
Simulation read_checkpoint(const std::string& path, RunProgress& progress);

}  // namespace grancorr::sim
