#pragma once
// The discrete contact law, written once: each contact's targets, its relative velocities and
// the exact local solves of the law for one contact alone (the sweeps apply them in turn).
//
// THE DISCRETE LAW (also in docs/physics.md). For a listed pair with start-of-step gap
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
//
// Local solves: frictionless, the 1D projection P_n = max(0, P_n + (τ_n − u_n)/W_nn); frictional,
// the 2D problem with the 2×2 Delassus block W solved by cases (no contact / stick / slip forward
// / slip backward) — not a cone relaxation (docs/references.md#contact-dynamics-solvers). All inline: they are the body
// of the sweeps' hot loops (solve/sweeps.hpp) and of the closed-form pairs (solve/cluster_solves.cpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "branch_free.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

// The two parts of a contact's normal target: τ_imp = −e u⁻_n if impacting (g + dt u⁻_n ≤ 0;
// −∞ otherwise) and τ_gap = −g/dt. The rigid target is their max (normal_target); the compliant
// law keeps them apart. Impacting or not follows no pattern: selected without a branch
// (branch_free.hpp).
struct NormalTargets {
  double impact, gap;
};
[[nodiscard]] inline NormalTargets normal_targets(double gap, double un_pre, double e, double dt) noexcept {
  const bool impacting = gap + dt * un_pre <= 0.0;
  return {select(impacting, -e * un_pre, -std::numeric_limits<double>::infinity()), -gap / dt};
}
[[nodiscard]] inline double normal_target(NormalTargets t) noexcept { return std::max(t.impact, t.gap); }
// Contact k's, from its start-of-step gap and free normal velocity (so max of the two is
// target_n exactly: build_contacts writes target_n through the same function).
[[nodiscard]] inline NormalTargets normal_targets(const Contacts& c, std::size_t k, const ContactLaw& law) noexcept {
  return normal_targets(c.gap[k], c.un_pre[k], law.restitution_normal, law.dt);
}

// Relative normal and tangential velocity of contact k for the current grain velocities.
[[nodiscard]] inline double normal_velocity(const Grains& g, const Contacts& c, std::size_t k, double shear_rate) {
  const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
  return (g.cx[b] - g.cx[a] + shear_rate * c.dy[k]) * c.nx[k] + (g.cy[b] - g.cy[a]) * c.ny[k];
}
// Without the tangential columns (a frictionless law) no grain spins: u_t is Δu·t alone.
[[nodiscard]] inline double tangential_velocity(const Grains& g, const Contacts& c, std::size_t k, double shear_rate) {
  const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
  const double slide = -(g.cx[b] - g.cx[a] + shear_rate * c.dy[k]) * c.ny[k] + (g.cy[b] - g.cy[a]) * c.nx[k];
  return c.tangential ? slide - g.omega[a] * c.arm_i[k] - g.omega[b] * c.arm_j[k] : slide;
}

// The exact local problem of one contact. u0 = (u0_n, u0_t): the contact's relative velocity
// without its own impulse; returns the impulse solving the law for this contact alone.
struct LocalImpulse {
  double pn, pt;
};
[[nodiscard]] inline LocalImpulse local_solve_normal(double u0n, double target_n, double wnn) noexcept {
  return {std::max(0.0, (target_n - u0n) / wnn), 0.0};
}

[[nodiscard]] inline LocalImpulse local_solve_coulomb(double u0n, double u0t, double target_n, double target_t,
                                                      double wnn, double wnt, double wtt, double mu) noexcept {
  // No contact: the pair reaches its normal target without any impulse.
  if (u0n >= target_n) return {0.0, 0.0};
  const double rn = target_n - u0n, rt = target_t - u0t;
  // Stick: both targets reached, inside the Coulomb cone.
  const double det = wnn * wtt - wnt * wnt;
  const double spn = (wtt * rn - wnt * rt) / det, spt = (wnn * rt - wnt * rn) / det;
  if (spn >= 0.0 && std::abs(spt) <= mu * spn) return {spn, spt};
  // Slip: P_t = s μ P_n, normal target reached, sliding (relative to the target) opposite to P_t.
  for (const double s : {1.0, -1.0}) {
    const double pn = rn / (wnn + s * mu * wnt);
    if (!(pn >= 0.0)) continue;
    const double pt = s * mu * pn;
    const double ut = u0t + wnt * pn + wtt * pt;
    if (s * (ut - target_t) <= 0.0) return {pn, pt};
  }
  // Unreachable for a positive definite W with W_nt = 0 (two discs); kept as a safe projection.
  const double pn = std::max(0.0, rn / wnn);
  return {pn, std::clamp(rt / wtt, -mu * pn, mu * pn)};
}

// With compliance η (ContactLaw::compliance): the gap part of the normal law is the rigid problem
// with W_nn(1 + η) (u0 + W P + η W P ≥ τ_gap), the impact part keeps W_nn; the solution is the
// branch with the larger P_n (for two discs W_nt = 0, so P_t follows P_n through the cone only):
//     P_n = max(0, (τ_imp − u0_n)/W_nn, (τ_gap − u0_n)/(W_nn (1 + η))).
[[nodiscard]] inline LocalImpulse local_solve_normal_compliant(double u0n, NormalTargets t, double wnn,
                                                               double eta) noexcept {
  return {std::max({0.0, (t.impact - u0n) / wnn, (t.gap - u0n) / (wnn * (1.0 + eta))}), 0.0};
}

// Contact k's exact local problem for the law (frictionless or Coulomb, rigid or compliant);
// u0 = (u0_n, u0_t) its relative velocity without its own impulse.
[[nodiscard]] inline LocalImpulse local_solve(const Contacts& c, std::size_t k, const ContactLaw& law, double u0n,
                                              double u0t) noexcept {
  if (law.compliance == 0.0) {
    return law.frictional()
               ? local_solve_coulomb(u0n, u0t, c.target_n[k], c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction)
               : local_solve_normal(u0n, c.target_n[k], c.wnn[k]);
  }
  const NormalTargets t = normal_targets(c, k, law);
  if (!law.frictional()) return local_solve_normal_compliant(u0n, t, c.wnn[k], law.compliance);
  LocalImpulse p = local_solve_coulomb(u0n, u0t, t.gap, c.target_t[k], c.wnn[k] * (1.0 + law.compliance), 0.0, c.wtt[k],
                                       law.friction);
  if (t.impact > t.gap - law.compliance * c.wnn[k] * p.pn) {  // the impact part binds at this P_n
    const LocalImpulse q =
        local_solve_coulomb(u0n, u0t, t.impact, c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction);
    if (q.pn > p.pn) p = q;
  }
  return p;
}

// The over-relaxed frictionless local solves of the sweeps (projected SOR, SolverSettings::
// relaxation ω): P ← max(0, P + ω (τ − u_n)/W). Two forms of the same step, each kept by its
// path for its bits: with W (in place, small clusters) and with 1/W (the packed records keep 1/W:
// a multiplication instead of a division in the hot loop). ω = 1: the exact local solve.
[[nodiscard]] inline double relaxed_normal(double old, double relax, double target, double un, double wnn) noexcept {
  return std::max(0.0, old + relax * (target - un) / wnn);
}
[[nodiscard]] inline double relaxed_normal_packed(double old, double relax, double target, double un,
                                                  double inv_w) noexcept {
  return max0(old + relax * (target - un) * inv_w);
}

// The compliant frictionless step: rA, rB the exact local solve's steps for the impact and the
// gap part, P ← max(0, P + ω max(rA, rB)); the violation of the compliant gap condition,
// dt (τ_gap − u_n − η W P), is the "overlap" of the stopping rule.
struct CompliantStep {
  double step, violation;
};
[[nodiscard]] inline CompliantStep compliant_step(double impact, double gap_target, double un, double old, double inv_w,
                                                  double eta, double dt) noexcept {
  const double xb = (gap_target - un) * inv_w - eta * old;  // (τ_gap − u_n − η W P)/W
  return {std::max((impact - un) * inv_w, xb / (1.0 + eta)), dt * xb / inv_w};
}

}  // namespace grancorr::sim
