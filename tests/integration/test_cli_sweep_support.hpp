#pragma once
// Shared by the sweep's end-to-end tests: small runs (200 grains, 60 frames: about a second
// each), the executable, and a bit-for-bit comparison of two runs.
#include <catch2/catch.hpp>
#include <string>

#include "common/same_trajectory.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::test {

inline const std::string sim_exe = GRANCORR_SIM_EXE;

// Shared run options of every sweep test; periodic checkpoints so that a kill finds some.
inline const std::string sweep_common =
    " -q -N 200 --warmup-strain 0.3 --frames 60 --record-every 5 --seed 4 --checkpoint-every 20";
inline const std::string sweep_grid = " --nu 0.70,0.76 --e 0.5 --mu 0,0.3";
inline const char* const sweep_names[] = {"nu0.700_e0.50_mu0.00.h5", "nu0.700_e0.50_mu0.30.h5",
                                          "nu0.760_e0.50_mu0.00.h5", "nu0.760_e0.50_mu0.30.h5"};

// Both hold the sweep's 60 frames, the same bit for bit (common/same_trajectory.hpp).
inline void check_same_run(const std::string& a_path, const std::string& b_path) {
  REQUIRE(formats::TrajectoryReader(a_path).frames() == 60);
  check_same_trajectory(a_path, b_path);
}

}  // namespace grancorr::test
