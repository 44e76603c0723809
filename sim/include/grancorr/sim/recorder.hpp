#pragma once
// Records simulation frames through formats::TrajectoryWriter (formats/FORMAT.md).
#include <memory>
#include <string>

#include "grancorr/formats/trajectory_writer.hpp"
#include "grancorr/sim/stepper.hpp"

namespace grancorr::sim {

// The FrameData of the simulation's last step: wrapped positions, lab velocities, per-grain
// contact forces, angular velocities (frictional runs), the contacts with P_n > 0 with their
// pre-solve velocities, the stress and the scalar observables (solver_capped: steps whose solve
// hit the iteration cap since the last recorded frame, this step included — for the first frame
// since the start of the run, warm-up included; candidate_contacts:
// the pairs of the step's contact problem, listed pairs with gap < alert).
formats::FrameData frame_of(const Simulation& sim, formats::ElementMask elements);

// The run description: box, diameters, masses, and the given parameters.
formats::RunDescription run_description(const Simulation& sim, formats::Parameters parameters);

class Recorder {
 public:
  // New file.
  Recorder(const std::string& path, const Simulation& sim, const formats::Parameters& parameters,
           formats::WriterOptions options);
  // Resume: reopen `path`, keep its first `keep_frames` frames.
  Recorder(const std::string& path, formats::WriterOptions options, std::int64_t keep_frames);

  // Appends the frame of the simulation's last step and marks it recorded (solver_capped of the
  // next frame counts capped steps from here).
  void record(Simulation& sim);
  void flush() { writer_->flush(); }
  void close() { writer_->close(); }
  [[nodiscard]] std::int64_t frames() const noexcept { return writer_->frames(); }

 private:
  formats::WriterOptions options_;
  std::unique_ptr<formats::TrajectoryWriter> writer_;
};

}  // namespace grancorr::sim
