#pragma once
// Binary-collision forces (seed paper, Eq. 4): the force a contact would carry if it were an
// isolated collision of its two grains, from the pre-solve relative normal velocity alone.
//
//   F_bc = (1 + e) μ_ij (−u) / dt,   μ_ij = m_i m_j / (m_i + m_j),   u = (v_j − v_i)·n
//
// with n the unit vector from i to j, so u < 0 for approaching grains. Derivation: the impact
// law u_after = −e u and an impulse J n on j (−J n on i) give Δu = J/μ_ij, so J = −(1+e) μ_ij u;
// dividing by the time step gives the mean force over the step.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/formats/trajectory.hpp"

namespace grancorr::analyze {

// Run constants needed by Eq. 4.
struct CollisionParameters {
  double restitution = 0.0;  // normal restitution coefficient e (parameter "restitution_normal")
  double time_step = 0.0;    // dt (parameter "time_step")
};

[[nodiscard]] constexpr double reduced_mass(double mi, double mj) noexcept { return mi * mj / (mi + mj); }

// True when the grains approach before the solve: u = (v_j − v_i)·n < 0.
[[nodiscard]] constexpr bool approaching(double velocity_normal_pre) noexcept { return velocity_normal_pre < 0.0; }

// Eq. 4 for one contact. Meaningful for approaching contacts (positive there); for u ≥ 0 it is
// ≤ 0 and callers should not count the contact as a collision.
[[nodiscard]] constexpr double binary_collision_force(double mi, double mj, double velocity_normal_pre,
                                                      const CollisionParameters& p) noexcept {
  return (1.0 + p.restitution) * reduced_mass(mi, mj) * (-velocity_normal_pre) / p.time_step;
}

// Eq. 4 for every contact of a frame: F_bc for approaching contacts, 0 for the others.
// Throws std::invalid_argument when the pre-solve velocities are absent, a grain index is out of
// range of `mass`, or the parameters are not physical (dt ≤ 0, e outside [0, 1]).
[[nodiscard]] std::vector<double> binary_collision_forces(const formats::FrameContacts& contacts,
                                                          const std::vector<double>& mass,
                                                          const CollisionParameters& p);

// Whether a contact's force equals its binary-collision force within a relative tolerance:
// approaching and |F_n − F_bc| ≤ tol · F_bc.
[[nodiscard]] constexpr bool equals_binary_force(double force_normal, double force_bc, double tol) noexcept {
  return force_bc > 0.0 && (force_normal - force_bc <= tol * force_bc) && (force_bc - force_normal <= tol * force_bc);
}

}  // namespace grancorr::analyze
