#pragma once
// Reads any file that follows the grancorr H5MD layout (formats/FORMAT.md), whoever wrote it.
// Opens read-only, validates the layout once at open (versions, ranks, shapes, claimed sizes against
// the stored bytes, monotonic steps, contact offsets), and reads only what it is asked, by
// hyperslab: memory is bounded by the request. Values are checked for finiteness, and contact
// indices for range, as they are read.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::formats {

struct ElementInfo {
  std::string path;  // e.g. /particles/grains/position/value
  std::vector<std::uint64_t> shape;
  std::string type;  // "float32", "float64", "int32", "int64"
  std::uint64_t storage_bytes = 0;
};

// True when `path` is a grancorr results file (an analysis group at its root, no /h5md): what a
// command that takes trajectories skips or refuses as "a results file, not a trajectory".
// False for anything else, unreadable files included (the reader then says what is wrong).
[[nodiscard]] bool is_results_file(const std::string& path);

class TrajectoryReader {
 public:
  explicit TrajectoryReader(const std::string& path);
  ~TrajectoryReader();
  TrajectoryReader(TrajectoryReader&&) noexcept;
  TrajectoryReader& operator=(TrajectoryReader&&) noexcept;

  [[nodiscard]] const std::string& path() const noexcept;
  [[nodiscard]] std::int64_t grains() const noexcept;
  [[nodiscard]] std::int64_t frames() const noexcept;  // complete frames: the leading ones whose step is written
  [[nodiscard]] bool has(Element e) const noexcept;
  [[nodiscard]] bool frictional() const noexcept;  // angular_velocity or force_tangential present
  [[nodiscard]] double Lx() const noexcept;
  [[nodiscard]] double Ly() const noexcept;

  [[nodiscard]] const std::vector<double>& diameter() const noexcept;
  [[nodiscard]] const std::vector<double>& mass() const noexcept;
  [[nodiscard]] const Parameters& parameters() const noexcept;
  // A numeric parameter, or nullopt when absent; throws when present but not numeric.
  [[nodiscard]] std::optional<double> parameter(const std::string& name) const;
  // A numeric parameter that an analysis needs: throws FormatError naming it when absent.
  [[nodiscard]] double require_parameter(const std::string& name) const;
  [[nodiscard]] std::string author() const;
  [[nodiscard]] std::string creator() const;

  [[nodiscard]] const std::vector<std::int64_t>& steps() const noexcept;  // [frames]
  [[nodiscard]] const std::vector<double>& times() const noexcept;        // [frames]
  [[nodiscard]] double offset(std::int64_t frame) const;
  [[nodiscard]] LeesEdwardsBox box(std::int64_t frame) const;

  // Per-grain arrays of one frame, 2N (x, y interleaved) or N values.
  [[nodiscard]] std::vector<double> position(std::int64_t frame) const;
  [[nodiscard]] std::vector<double> velocity(std::int64_t frame) const;
  [[nodiscard]] std::vector<double> force(std::int64_t frame) const;
  [[nodiscard]] std::vector<double> angular_velocity(std::int64_t frame) const;
  // Frames [first, first+count) of an element, frame-major.
  [[nodiscard]] std::vector<double> positions(std::int64_t first, std::int64_t count) const;

  // Contacts of one frame; `with_velocities` also reads the pre-solve velocities.
  [[nodiscard]] std::int64_t contact_count(std::int64_t frame) const;
  [[nodiscard]] std::int64_t total_contacts() const noexcept;
  [[nodiscard]] FrameContacts contacts(std::int64_t frame, bool with_velocities = false) const;

  // Observables: a scalar series /observables/NAME/value over [first, first+count), or stress.
  [[nodiscard]] bool has_observable(const std::string& name) const;
  [[nodiscard]] std::vector<double> observable(const std::string& name, std::int64_t first, std::int64_t count) const;
  [[nodiscard]] std::vector<double> stress(std::int64_t first, std::int64_t count) const;  // 4 per frame

  // Every dataset present below the layout's groups, with shape, type and stored size.
  [[nodiscard]] std::vector<ElementInfo> elements() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace grancorr::formats
