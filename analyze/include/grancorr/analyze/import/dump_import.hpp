#pragma once
// Converts the dumps of a sheared LAMMPS or LIGGGHTS run of 2D discs (a per-atom `dump custom`,
// optionally a `dump local` of the contacts, optionally the log) into a grancorr trajectory
// (formats/FORMAT.md), frame by frame: positions moved to the centred Lees–Edwards cell, the
// offset from the box tilt, per-grain and per-contact forces, observables. docs/analyses/import.md
// states the conventions and the LAMMPS pitfalls handled here.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace grancorr::analyze::import {

enum class DumpSource { lammps, liggghts };

struct ImportOptions {
  DumpSource source = DumpSource::lammps;
  std::string atoms;  // pattern of the per-atom dump (a file, a glob, LAMMPS '*' / '%' numbering)
  std::string pairs;  // pattern of the local dump of pairs ("": no contacts)
  std::string log;    // log.lammps ("": none)
  double shear_rate = std::numeric_limits<double>::quiet_NaN();   // NaN: from the log
  double time_step = std::numeric_limits<double>::quiet_NaN();    // NaN: from the log
  double density = std::numeric_limits<double>::quiet_NaN();      // NaN: masses from the dump
  double friction = std::numeric_limits<double>::quiet_NaN();     // NaN: from the log (gran/* xmu), else 0
  double restitution = std::numeric_limits<double>::quiet_NaN();  // NaN: not recorded
  std::string columns;                                            // NAME=HEADER,... renames of per-atom columns
  std::string pair_columns;  // the meaning of each local-dump column in order ("": the source's default)
  std::string output;
  bool single_precision = false;
  int compression = 0;
  bool progress = false;     // a progress line on stderr
  std::string command_line;  // recorded in /parameters
  std::string options_json;  // every option, recorded in /parameters
};

struct ImportReport {
  std::int64_t frames = 0, grains = 0, contacts = 0;
  std::int64_t overlapping_without_force = 0;  // overlapping pairs whose normal force was ≤ 0
  double max_force_deviation = std::numeric_limits<double>::quiet_NaN();  // Σ pair forces vs per-atom forces
  std::int64_t max_force_deviation_frame = -1;
  double max_distance_deviation = -1;  // |our pair distance - the dump's dist| (−1: no dist column)
  std::uint64_t text_bytes = 0;        // dump text read (uncompressed)
  std::vector<std::string> notes;      // what the user must know (truncation, several runs, ...)
};

// The default meaning of the local dump's columns: LAMMPS `compute property/local patom1 patom2`
// + `compute pair/local dist fx fy`; LIGGGHTS `compute pair/gran/local id force force_normal
// force_tangential delta` (its fixed output order).
std::string default_pair_columns(DumpSource source);

// Writes options.output (via OUTPUT.part and a rename); throws ImportError on bad input, with
// nothing left behind.
ImportReport import_dump(const ImportOptions& options);

}  // namespace grancorr::analyze::import
