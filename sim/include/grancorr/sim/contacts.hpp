#pragma once
// Candidate contacts of one step and the discrete impact law they obey.
//
// THE DISCRETE LAW (also in sim/README-physics.md). For a listed pair with start-of-step gap
// g = |d| − r_i − r_j (d = r_j − r_i, minimum image), normal n = d/|d|, tangent t = (−n_y, n_x),
// and relative lab velocity at the contact point u = (c_j − c_i) + γ̇ d_y x̂ − (ω_i ℓ_i + ω_j ℓ_j) t
// computed from the FREE velocities (after the SLLOD free flight, before any impulse) = u⁻:
//   • the pair enters the step's problem when g < alert (alert ≥ the largest approach dt·|u|);
//   • it is IMPACTING when the free motion would close it within the step, g + dt u⁻_n ≤ 0;
//   • normal law, Signorini–Newton: 0 ≤ P_n ⊥ (u⁺_n − τ_n) ≥ 0 with the target
//         τ_n = max(−e u⁻_n, −g/dt)   if impacting,        τ_n = −g/dt   otherwise.
//     An impacting pair leaves with exactly −e u⁻_n (Eq. 1), unless it already overlaps (g < 0,
//     only after an incomplete solve) and −g/dt is larger: then the end-of-step gap is 0, which
//     removes the overlap in one step (the gap correction). A non-impacting pair is only kept
//     from penetrating: u⁺_n ≥ −g/dt means the linearised end-of-step gap g + dt u⁺_n ≥ 0, and
//     the true gap is ≥ its linearisation (|d + δ| ≥ (d + δ)·n), so no new overlap can form.
//   • tangential law (μ > 0): target τ_t = e_t u⁻_t (Eq. 1); stick when |P_t| ≤ μ P_n can reach
//     it, otherwise slip with P_t = ∓μ P_n opposing u⁺_t − τ_t (Coulomb). A pair with P_n = 0
//     carries no tangential impulse.
// Why: the restitution is applied to the pre-collision velocity of the step the pair would
// close, so an isolated binary collision obeys Eq. 1 to rounding (the collision happens up to
// dt|u⁻_n| before touching: an error of order dt, the price of a fixed-step rigid method, and the
// reason dt is a convergence parameter). Closed contacts (g ≈ 0, u⁻_n ≈ 0) get τ_n ≈ 0, the
// perfectly plastic limit of persistent contacts in a cluster. The impulse P = P_n n + P_t t
// acts on j and −P on i; the force reported is P/dt. The contact point divides d in the ratio
// r_i : r_j (lever arms ℓ_i = r_i|d|/(r_i + r_j), ℓ_j = r_j|d|/(r_i + r_j)): the arms then sum to
// |d| even when the pair is resolved at a small gap, so angular momentum is conserved exactly.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/cell_list.hpp"
#include "grancorr/sim/grains.hpp"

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
  // pair (−∞ otherwise) and τ_gap = −g/dt. At η = 0 this is the law above (τ_n = max of the two).
  double compliance = 0.0;
  [[nodiscard]] bool frictional() const noexcept { return friction > 0.0; }
};

// Structure of arrays, one row per candidate contact of the step.
struct Contacts {
  std::vector<std::int32_t> i, j;
  std::vector<std::int32_t> slot;    // index in the neighbour list (warm-start storage)
  std::vector<double> nx, ny;        // unit normal from i to j (minimum image)
  std::vector<double> dist, gap;     // |d| and g at the start of the step
  std::vector<double> dy;            // d_y of the minimum image (affine relative velocity γ̇ d_y x̂)
  std::vector<double> un_pre, ut_pre;  // u⁻_n, u⁻_t (lab frame, free velocities)
  std::vector<double> target_n, target_t;
  std::vector<double> arm_i, arm_j;  // lever arms of the contact point, summing to |d| (below)
  std::vector<double> wnn, wtt;      // Delassus diagonal (W_nt = 0 exactly for two discs)
  std::vector<double> pn, pt;        // impulses: warm start on input, solution on output
  std::vector<std::int32_t> round;   // solve round in which the contact joined the problem (−1: dormant)
  // Whether the tangential columns (target_t, arm_i, arm_j, wtt) are in use. build_contacts fills
  // them for a frictional law only and leaves them empty otherwise (no rotational or tangential
  // work when μ = 0: ~a fifth fewer columns to write and move per step); pt (all zeros) and
  // ut_pre (recorded) are kept in both cases.
  bool tangential = true;

  // Calls f on every column in use (the one list of columns: clear, reserve, resize, permute and
  // move_rows use it, so a new column is one edit here).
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

  // Columns of a type that permute gathers in one pass over the order (contacts.cpp).
  static constexpr std::size_t kGatherBlock = 4;
  // Buffers of permute and move_rows, kGatherBlock per column type (permute gathers that many
  // columns at once; move_rows uses the first); kept by the caller so that repeated calls
  // allocate nothing.
  struct RowScratch {
    std::array<std::vector<std::int32_t>, kGatherBlock> ints;
    std::array<std::vector<double>, kGatherBlock> reals;
  };

  [[nodiscard]] std::size_t size() const noexcept { return i.size(); }
  void clear();
  void reserve(std::size_t k);
  // Reorders the first order.size() rows of every column by `order` (row r of the result is row
  // order[r] of the input, order a permutation of 0..order.size()−1); later rows are untouched.
  // One gather per column into the scratch, which then becomes the column (no copy of it first).
  void permute(const std::vector<std::int32_t>& order, RowScratch& scratch);
  void permute(const std::vector<std::int32_t>& order) {
    RowScratch scratch;
    permute(order, scratch);
  }
  // Moves rows within a subset: row dst[q] of the result is row src[q] of the input, for q <
  // dst.size(), where dst and src list the same rows (a permutation of that subset); every other
  // row is untouched. Costs O(dst.size()) per column, whatever size() is.
  void move_rows(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src, RowScratch& scratch);
};

// Working memory of build_contacts: the geometry of every listed pair (minimum-image separation,
// |d|, gap) and the slots of those within the alert distance. Kept by the caller (the Simulation
// owns one) so that the steps allocate nothing; its contents carry nothing from call to call.
struct ContactScratch {
  std::vector<double> dx, dy, dist, gap;
  std::vector<std::int32_t> close;
};

// Builds the step's contacts from the neighbour list: pairs with gap < alert, their frames,
// effective masses, pre-solve velocities, targets and warm-start impulses. Also returns the
// largest overlap max(0, −g) among all listed pairs.
double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                      const NeighbourList& nl, Contacts& out, ContactScratch& scratch);
// The same with a scratch of its own (allocates on every call: tests, one-off uses).
inline double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                             const NeighbourList& nl, Contacts& out) {
  ContactScratch scratch;
  return build_contacts(g, box, law, alert, nl, out, scratch);
}

// The two parts of contact k's normal target: τ_imp = −e u⁻_n if impacting (−∞ otherwise) and
// τ_gap = −g/dt, by the same expressions as build_contacts (so max of the two is target_n exactly).
struct NormalTargets {
  double impact, gap;
};
inline NormalTargets normal_targets(const Contacts& c, std::size_t k, const ContactLaw& law) {
  const bool impacting = c.gap[k] + law.dt * c.un_pre[k] <= 0.0;
  return {impacting ? -law.restitution_normal * c.un_pre[k] : -std::numeric_limits<double>::infinity(),
          -c.gap[k] / law.dt};
}

// Relative normal and tangential velocity of contact k for the current grain velocities.
inline double normal_velocity(const Grains& g, const Contacts& c, std::size_t k, double shear_rate) {
  const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
  return (g.cx[b] - g.cx[a] + shear_rate * c.dy[k]) * c.nx[k] + (g.cy[b] - g.cy[a]) * c.ny[k];
}
// Without the tangential columns (a frictionless law) no grain spins: u_t is Δu·t alone.
inline double tangential_velocity(const Grains& g, const Contacts& c, std::size_t k, double shear_rate) {
  const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
  const double slide = -(g.cx[b] - g.cx[a] + shear_rate * c.dy[k]) * c.ny[k] + (g.cy[b] - g.cy[a]) * c.nx[k];
  return c.tangential ? slide - g.omega[a] * c.arm_i[k] - g.omega[b] * c.arm_j[k] : slide;
}

}  // namespace grancorr::sim
