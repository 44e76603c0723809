#pragma once
// The manifest DIR/sweep.json of a parameter sweep (FORMAT.md, "Sweep manifest"): the runs of
// the grid ν × e × μ with their file, parameters and status, and the sweep's provenance. Written
// by `grancorr-sim sweep` after every change of status, read by `grancorr-analyze batch --manifest`.
#include <string>
#include <vector>

#include "grancorr/formats/trajectory.hpp"

namespace grancorr::formats {

// One point of the grid.
struct SweepPoint {
  double nu = 0.0;  // packing fraction
  double e = 0.0;   // normal restitution
  double mu = 0.0;  // Coulomb friction
  friend bool operator==(const SweepPoint&, const SweepPoint&) = default;
};

enum class SweepRunStatus { pending, done, failed };
const char* status_name(SweepRunStatus s);  // "pending", "done", "failed"
// Throws std::invalid_argument for any other word.
SweepRunStatus parse_sweep_status(const std::string& word);

struct SweepManifestRun {
  std::string path;  // the run's file, relative to the manifest's directory
  SweepPoint point;
  SweepRunStatus status = SweepRunStatus::pending;
  std::string message;  // why a run failed; empty otherwise (and then not written)
  friend bool operator==(const SweepManifestRun&, const SweepManifestRun&) = default;
};

struct SweepManifest {
  std::vector<SweepManifestRun> runs;  // in grid order
  Parameters provenance;               // command line, version, revision, time, shared run options
  friend bool operator==(const SweepManifest&, const SweepManifest&) = default;
};

// JSON, two-space indented, keys in name order, doubles written so that they read back exactly.
std::string sweep_manifest_to_json(const SweepManifest& m);
// Throws FormatError "SOURCE: runs[K]: what is wrong" (or "SOURCE: not valid JSON: ...").
SweepManifest sweep_manifest_from_json(const std::string& text, const std::string& source);
// Written to PATH.tmp and renamed, so that a kill never leaves a torn manifest.
void write_sweep_manifest(const std::string& path, const SweepManifest& m);
SweepManifest read_sweep_manifest(const std::string& path);

}  // namespace grancorr::formats
