#pragma once
// The grancorr trajectory: H5MD 1.1, dimension 2, one particle group "grains", Lees–Edwards
// offset, per-step contacts and observables. formats/FORMAT.md is the full contract; the names
// below are part of it.
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace grancorr::formats {

// Per-frame elements that a writer may skip and a reader may find absent.
enum class Element : unsigned {
  velocity = 1u << 0,
  force = 1u << 1,
  angular_velocity = 1u << 2,    // only meaningful when friction > 0
  contacts = 1u << 3,            // pair, normal, force_normal (+ force_tangential when frictional)
  contact_velocities = 1u << 4,  // velocity_normal_pre, velocity_tangential_pre
  observables = 1u << 5,
};
using ElementMask = unsigned;
inline constexpr ElementMask all_elements = 0x3fu;
[[nodiscard]] constexpr bool has(ElementMask m, Element e) noexcept { return (m & static_cast<unsigned>(e)) != 0; }
// Parses "velocity,force,contacts" (or "all"); throws std::invalid_argument naming a bad word.
ElementMask parse_elements(const std::string& list);
std::string element_names(ElementMask m);

// A run parameter stored as an attribute of /parameters.
using ParameterValue = std::variant<std::int64_t, double, std::string>;
using Parameters = std::map<std::string, ParameterValue>;

// The scalar observables the simulator records per frame, in /observables/NAME (value [T]).
// The stress tensor is /observables/stress (value [T][2][2]).
inline constexpr const char* scalar_observables[] = {
    "temperature",     "kinetic_energy", "contact_count", "coordination",       "solver_iterations",
    "solver_residual", "max_overlap",    "solver_capped", "candidate_contacts", "contacting_fraction"};
inline constexpr int n_scalar_observables = 10;
// Observables stored as int64 (counts); the others are floating point.
inline bool integer_observable(const std::string& name) {
  return name == "contact_count" || name == "solver_iterations" || name == "solver_capped" ||
         name == "candidate_contacts";
}

// One recorded frame, as the writer takes it: plain arrays, grain-major, x then y.
// Sizes: position/velocity/force 2N, angular_velocity N; contacts K rows.
struct FrameData {
  std::int64_t step = 0;
  double time = 0.0;
  double offset = 0.0;                   // Lees–Edwards offset Δ in [0, Lx)
  std::vector<double> position;          // wrapped into [−Lx/2, Lx/2) × [−Ly/2, Ly/2)
  std::vector<double> velocity;          // lab frame
  std::vector<double> force;             // total contact force on each grain during the step
  std::vector<double> angular_velocity;  // frictional runs only
  // Contacts active during the step (normal impulse > 0).
  std::vector<std::int32_t> pair;               // 2K: i, j
  std::vector<double> normal;                   // 2K: unit vector from i to j (minimum image)
  std::vector<double> force_normal;             // K, ≥ 0
  std::vector<double> force_tangential;         // K, along t = (−n_y, n_x); frictional runs only
  std::vector<double> velocity_normal_pre;      // K: (v_j − v_i)·n before the solve, lab frame
  std::vector<double> velocity_tangential_pre;  // K: (v_j − v_i)·t before the solve
  // Observables
  double stress[2][2] = {{0, 0}, {0, 0}};
  double scalars[n_scalar_observables] = {};  // in the order of scalar_observables
};

// The contacts of one frame, as the reader returns them (absent columns are empty).
struct FrameContacts {
  std::vector<std::int32_t> pair;
  std::vector<double> normal;
  std::vector<double> force_normal;
  std::vector<double> force_tangential;
  std::vector<double> velocity_normal_pre;
  std::vector<double> velocity_tangential_pre;
  [[nodiscard]] std::size_t size() const noexcept { return force_normal.size(); }
};

}  // namespace grancorr::formats
