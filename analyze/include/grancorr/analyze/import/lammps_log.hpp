#pragma once
// What an import needs from a LAMMPS / LIGGGHTS log file (log.lammps / log.liggghts): the
// program's version, the time step, the shear rate of `fix deform ... xy erate`, the `run`
// commands, the granular pair style. The log echoes every input line, with a second copy after
// variable substitution when the line had ${...}: the substituted copy is the one read.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace grancorr::analyze::import {

struct LammpsLog {
  std::string version;  // "LAMMPS (29 Sep 2021 - Update 2)"
  double time_step = std::numeric_limits<double>::quiet_NaN();
  double shear_rate = std::numeric_limits<double>::quiet_NaN();  // erate of fix deform on xy
  std::string deform_line;                                       // the fix deform command
  bool remap_v = false;                                          // fix deform ... remap v
  std::string pair_style;                                        // the pair_style line
  double friction = std::numeric_limits<double>::quiet_NaN();    // xmu of a gran/* pair style
  double stiffness = std::numeric_limits<double>::quiet_NaN();   // Kn of a gran/hooke* pair style
  double damping = std::numeric_limits<double>::quiet_NaN();     // gamma_n of a gran/hooke* pair style
  std::vector<std::int64_t> run_steps;                           // the N of each `run N`
  std::string units;
  int dimension = 0;
};

// Reads `path`; throws ImportError when it cannot be read or holds no LAMMPS/LIGGGHTS banner.
LammpsLog read_lammps_log(const std::string& path);

}  // namespace grancorr::analyze::import
