#pragma once
// How a contact's impulse reaches its two grains, written once: the lab-frame vector
// P = P_n n + P_t t (t = (−n_y, n_x)), +P on grain j and −P on grain i, each through its inverse
// mass, and the torques −ℓ P_t of the lever arms. Inline: the sweeps' hot loops (solve/sweeps.hpp)
// are these updates; the warm start (apply_impulses) and the recorded forces use the same sums.
#include <cstddef>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

struct ImpulseVector {
  double x, y;
};
[[nodiscard]] inline ImpulseVector impulse_vector(double pn, double pt, double nx, double ny) noexcept {
  return {pn * nx - pt * ny, pn * ny + pt * nx};
}

// Adds wb P to grain b's entries and −wa P to grain a's, of arrays x and y whose grain g sits at
// Stride·g (1: the grains' own columns; 2: an interleaved (x, y) array, y = x + 1). The weights
// are the grains' inverse masses (velocities) or 1 (forces). Not __restrict: the callers' own
// qualifiers carry over when this is inlined (x and y restrict here made GCC pair the packed
// stores into vector read-modify-writes: 6 % more instructions in the packed sweep, measured).
template <std::size_t Stride>
inline void push_pair(double* x, double* y, std::size_t a, std::size_t b, ImpulseVector p, double wa,
                      double wb) noexcept {
  x[Stride * b] += p.x * wb;
  y[Stride * b] += p.y * wb;
  x[Stride * a] -= p.x * wa;
  y[Stride * a] -= p.y * wa;
}

// The spins of a frictional contact's grains: ω ← ω − ℓ P_t / I for both (the arms point
// towards the contact point from each side, so both torques have the same sign).
inline void twist_pair(double* omega, const double* inv_inertia, std::size_t a, std::size_t b, double arm_a,
                       double arm_b, double pt) noexcept {
  omega[a] -= arm_a * pt * inv_inertia[a];
  omega[b] -= arm_b * pt * inv_inertia[b];
}

// Contact k's impulse change (dpn, dpt) applied to the grain velocities (and spins when
// frictional).
template <bool Frictional>
inline void apply_impulse(Grains& g, const Contacts& c, std::size_t k, double dpn, double dpt) noexcept {
  const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
  push_pair<1>(g.cx.data(), g.cy.data(), a, b, impulse_vector(dpn, dpt, c.nx[k], c.ny[k]), g.inv_mass[a],
               g.inv_mass[b]);
  if constexpr (Frictional) twist_pair(g.omega.data(), g.inv_inertia.data(), a, b, c.arm_i[k], c.arm_j[k], dpt);
}

// Applies the impulses of contacts [first, last) to the grain velocities (the warm start).
inline void apply_impulses(Grains& g, const Contacts& c, std::size_t first, std::size_t last, bool frictional) {
  for (std::size_t k = first; k < last; ++k) {
    const double pn = c.pn[k], pt = frictional ? c.pt[k] : 0.0;
    if (pn == 0.0 && pt == 0.0) continue;
    if (frictional)
      apply_impulse<true>(g, c, k, pn, pt);
    else
      apply_impulse<false>(g, c, k, pn, pt);
  }
}

}  // namespace grancorr::sim
