#pragma once
// Per-step observables. Stress is the pressure tensor (compression positive), per unit area:
//   σ_ab = (1/A) [ Σ_i m_i c_a c_b  +  Σ_contacts d_a F_b ],
// kinetic part from the end-of-step peculiar velocities, contact part from the step's impulses
// (F = P/dt, acting on j, d = r_j − r_i at the start of the step). Pressure p = (σ_xx + σ_yy)/2;
// with γ̇ > 0 the shear stress is τ = −σ_xy > 0.
// Temperature T = Σ m c² / (2 Σ m) (per unit mass and degree of freedom, translational).
// Kinetic energy = Σ ½ m c² + ½ I ω² (peculiar). Coordination = 2 × contacts / grains with at
// least one contact (the paper's z: 1 in a binary-collision gas), contacts = pairs with P_n > 0;
// 0 in a step without contacts, which a time average must leave out (run summary: frames with
// contacts only). contacting = grains with at least one contact (their number fraction is
// reported beside z: in a dilute gas z ≈ 1 while the fraction is ≈ 0).
#include <cstdint>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

struct Observables {
  double stress[2][2] = {{0, 0}, {0, 0}};
  double stress_kinetic[2][2] = {{0, 0}, {0, 0}};
  double stress_contact[2][2] = {{0, 0}, {0, 0}};
  double temperature = 0.0;
  double kinetic_energy = 0.0;
  std::int64_t contact_count = 0;
  double coordination = 0.0;
  std::int64_t contacting = 0;
  std::int64_t solver_iterations = 0;
  double solver_residual = 0.0;
  double max_overlap = 0.0;  // largest max(0, −gap): listed pairs at the step start, contacts at its end
  std::int64_t capped_clusters = 0;
  std::int64_t contact_updates = 0;
  std::int64_t rounds = 0, largest_cluster = 0;
  std::int64_t candidates = 0;  // contacts in the step's problem (gap < alert)
  double momentum[2] = {0, 0};  // Σ m c
  [[nodiscard]] double pressure() const noexcept { return 0.5 * (stress[0][0] + stress[1][1]); }
  [[nodiscard]] double shear_stress() const noexcept { return -stress[0][1]; }
};

// The observables of a state and its step's contacts (max_overlap_start: the largest overlap of
// the listed pairs at the step's start); the solver's figures are left 0 (Simulation fills them).
// touched: scratch of N flags (reused across calls).
Observables observe(const Grains& g, const formats::LeesEdwardsBox& box, const Contacts& c, double dt,
                    double max_overlap_start, std::vector<unsigned char>& touched);
inline Observables observe(const Grains& g, const formats::LeesEdwardsBox& box, const Contacts& c, double dt,
                           double max_overlap_start) {
  std::vector<unsigned char> touched;
  return observe(g, box, c, dt, max_overlap_start, touched);
}

// The paper's z over a series of frames, from each frame's coordination z_t and contacting
// fraction f_t (= contacting grains / N): pooled, Σ_t 2K_t / Σ_t contacting_t = Σ z_t f_t / Σ f_t,
// so frames without contacts count for nothing (as `grancorr-analyze forces` computes it);
// the mean contacting fraction and the fraction of frames with contacts beside it. z is 0 when no
// frame has a contact. Throws std::invalid_argument when the two series differ in length.
struct Coordination {
  double z = 0.0;
  double contacting_fraction = 0.0;
  double frames_with_contacts = 0.0;
};
Coordination pooled_coordination(const std::vector<double>& z, const std::vector<double>& fraction);

// Total contact force on each grain during the step, 2N values (x, y), F = P/dt.
void grain_forces(const Grains& g, const Contacts& c, double dt, std::vector<double>& out);

}  // namespace grancorr::sim
