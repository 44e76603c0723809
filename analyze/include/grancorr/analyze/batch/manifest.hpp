#pragma once
// The list of runs of a batch from a manifest file: either the sweep.json of `grancorr-sim sweep`
// ({"runs":[{"path": relative to the file's directory, "nu", "e", "mu", "status"}]}) or plain text,
// one path per line (relative to the file's directory unless absolute), '#' starts a comment.
#include <limits>
#include <string>
#include <vector>

namespace grancorr::analyze {

struct ManifestEntry {
  std::string path;
  std::string sweep_status;  // "done", "pending", "failed" from sweep.json; "" from a text manifest
  double nu = std::numeric_limits<double>::quiet_NaN(), e = std::numeric_limits<double>::quiet_NaN(),
         mu = std::numeric_limits<double>::quiet_NaN();
};

// Throws std::runtime_error naming the file (and line or entry) on a missing file, bad JSON or a bad entry.
std::vector<ManifestEntry> read_manifest(const std::string& file);

}  // namespace grancorr::analyze
