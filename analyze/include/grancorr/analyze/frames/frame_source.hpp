#pragma once
// FrameSource: the selected frames of one or more runs (pooled), loading only the datasets an
// analysis needs, one frame at a time (memory is bounded by one frame).
#include <cstdint>
#include <string>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

// Python-like START:STOP:STRIDE over frame indices; STOP < 0 means "to the end".
struct FrameSelection {
  std::int64_t start = 0;
  std::int64_t stop = -1;
  std::int64_t stride = 1;
  // Parses "A:B:S", "A:B", "A:" or ":"; throws std::invalid_argument with the text on error.
  static FrameSelection parse(const std::string& text);
  // The selected indices for a run with `frames` frames; throws std::out_of_range (naming the
  // range and the file's frame count) when the selection lies outside.
  [[nodiscard]] std::vector<std::int64_t> indices(std::int64_t frames, const std::string& file) const;
};

struct FrameNeeds {
  bool force = false;
  bool velocity = false;
  bool contacts = false;
  bool contact_velocities = false;
};

// One frame of one run, with what was asked.
struct Frame {
  std::size_t run = 0;     // index into the source's runs
  std::int64_t index = 0;  // frame index in that run
  std::int64_t step = 0;
  double time = 0.0;
  formats::LeesEdwardsBox box;
  std::vector<double> position;     // 2N
  std::vector<double> force;        // 2N, if asked
  std::vector<double> velocity;     // 2N, if asked
  formats::FrameContacts contacts;  // if asked
};

// Which frame a selected frame is: its run (index into the source's runs) and its index there.
struct FrameId {
  std::size_t run = 0;
  std::int64_t index = 0;
};

class FrameSource {
 public:
  // Opens every run (validating each), checks that what `needs` asks is present in each, and that
  // pooled runs have the same grain count. Throws FormatError / std::out_of_range with one line.
  FrameSource(const std::vector<std::string>& paths, const FrameSelection& selection, const FrameNeeds& needs);

  [[nodiscard]] std::size_t size() const noexcept { return order_.size(); }
  [[nodiscard]] Frame load(std::size_t k) const;
  // The k-th selected frame's (run, frame) and its box, without loading the frame's data (the box
  // is the edges plus that frame's Lees–Edwards offset). Throw std::out_of_range for k ≥ size().
  [[nodiscard]] FrameId id(std::size_t k) const;
  [[nodiscard]] formats::LeesEdwardsBox box(std::size_t k) const;
  [[nodiscard]] const formats::TrajectoryReader& run(std::size_t i) const { return runs_.at(i); }
  [[nodiscard]] std::size_t runs() const noexcept { return runs_.size(); }
  [[nodiscard]] const std::vector<std::string>& paths() const noexcept { return paths_; }

 private:
  std::vector<std::string> paths_;
  std::vector<formats::TrajectoryReader> runs_;
  std::vector<std::pair<std::size_t, std::int64_t>> order_;  // (run, frame) of each selected frame
  FrameNeeds needs_;
};

}  // namespace grancorr::analyze
