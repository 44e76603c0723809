#pragma once
// The candidate contacts of one step, as data: the law's parameters (ContactLaw) and one row per
// candidate pair (Contacts), as Simulation::contacts() shows them after a step. The discrete law
// they obey is docs/physics.md's (and sim/src/solve/contact_law.hpp's, where it is solved).
// Conventions: the normal n points from grain i to grain j (minimum image), the tangent is
// t = (−n_y, n_x); the impulse P = P_n n + P_t t acts on j and −P on i; the force is P/dt.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace grancorr::sim {

struct ContactLaw {
  double restitution_normal = 0.0;
  double restitution_tangential = 0.0;
  double friction = 0.0;
  double shear_rate = 0.0;
  double dt = 0.0;
  // Largest predicted end-of-step overlap max(0, −(g + dt u_n)) a converged solve may leave, as a
  // length (SolverSettings::overlap_tolerance × σ); infinite: no geometric criterion.
  double overlap_tolerance = std::numeric_limits<double>::infinity();
  // Compliance η of the gap part of the normal law (SolverSettings::compliance; 0 = rigid):
  // 0 ≤ P_n ⊥ u⁺_n − max(τ_imp, τ_gap − η W_nn P_n) ≥ 0 with τ_imp = −e u⁻_n for an impacting
  // pair (−∞ otherwise) and τ_gap = −g/dt. At η = 0 this is the rigid law (τ_n = max of the two).
  double compliance = 0.0;
  [[nodiscard]] bool frictional() const noexcept { return friction > 0.0; }
};

// Structure of arrays, one row per candidate contact of the step.
struct Contacts {
  std::vector<std::int32_t> i, j;
  std::vector<std::int32_t> slot;      // index in the neighbour list (warm-start storage)
  std::vector<double> nx, ny;          // unit normal from i to j (minimum image)
  std::vector<double> dist, gap;       // |d| and g at the start of the step
  std::vector<double> dy;              // d_y of the minimum image (affine relative velocity γ̇ d_y x̂)
  std::vector<double> un_pre, ut_pre;  // u⁻_n, u⁻_t (lab frame, free velocities)
  std::vector<double> target_n, target_t;
  std::vector<double> arm_i, arm_j;  // lever arms of the contact point, summing to |d|
  std::vector<double> wnn, wtt;      // Delassus diagonal (W_nt = 0 exactly for two discs)
  std::vector<double> pn, pt;        // impulses: warm start on input, solution on output
  std::vector<std::int32_t> round;   // solve round in which the contact joined the problem (−1: dormant)
  // Whether the tangential columns (target_t, arm_i, arm_j, wtt) are in use. build_contacts fills
  // them for a frictional law only and leaves them empty otherwise (no rotational or tangential
  // work when μ = 0: ~a fifth fewer columns to write and move per step); pt (all zeros) and
  // ut_pre (recorded) are kept in both cases.
  bool tangential = true;

  // Calls f on every column in use (the one list of columns: clear, reserve, resize and the row
  // moves of the solver use it, so a new column is one edit here).
  template <class F>
  void for_each_column(F&& f) {
    f(i), f(j), f(slot), f(round);
    f(nx), f(ny), f(dist), f(gap), f(dy), f(un_pre), f(ut_pre), f(target_n), f(wnn), f(pn), f(pt);
    if (tangential) tangential_columns(f);
  }
  template <class F>
  void tangential_columns(F&& f) {
    f(target_t), f(arm_i), f(arm_j), f(wtt);
  }

  [[nodiscard]] std::size_t size() const noexcept { return i.size(); }
  void clear() {
    for_each_column([](auto& v) { v.clear(); });
  }
  void reserve(std::size_t k) {
    for_each_column([k](auto& v) { v.reserve(k); });
  }
};

}  // namespace grancorr::sim
