#pragma once
// Appends frames to an H5MD trajectory, frame by frame, in SWMR mode: while it runs the file can be
// read, and after a kill it is readable up to the last flushed frame.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::formats {

struct WriterOptions {
  bool single_precision = false;        // float32 per-frame data (positions, velocities, forces, contacts)
  int compression = 0;                  // gzip level 0–9 (0: none); shuffle is on whenever gzip is
  ElementMask elements = all_elements;  // what to write; angular_velocity/force_tangential need frictional
  int flush_interval = 16;              // flush every this many frames (≥ 1); also on close
  bool frictional = false;              // write angular_velocity and force_tangential
  std::string author = "grancorr user";
  bool resume = false;  // open an existing file and append (after truncate_to)
};

struct RunDescription {
  double Lx = 0.0;
  double Ly = 0.0;
  std::vector<double> diameter;  // N
  std::vector<double> mass;      // N
  Parameters parameters;
};

class TrajectoryWriter {
 public:
  // Creates (or, with options.resume, reopens) `path`. Everything is laid out here, before SWMR
  // starts, because SWMR forbids creating objects afterwards.
  TrajectoryWriter(const std::string& path, const RunDescription& run, const WriterOptions& options);
  // For resume: keep only the first `frames` frames of an existing file, then append from there.
  // The file may be one whose writer was killed (its open-for-write mark is cleared): the caller
  // must make sure that no writer of it is alive.
  TrajectoryWriter(const std::string& path, const WriterOptions& options, std::int64_t keep_frames);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  void append(const FrameData& frame);
  void flush();
  void close();

  [[nodiscard]] std::int64_t frames() const noexcept;
  [[nodiscard]] std::int64_t contacts_written() const noexcept;
  [[nodiscard]] const std::string& path() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Adds (or replaces) attributes of /parameters in a closed trajectory: for facts a writer learns
// only after its last frame (a converter's checks over all frames), since SWMR writing forbids
// creating attributes once frames are appended.
void add_parameters(const std::string& path, const Parameters& parameters);

}  // namespace grancorr::formats
