#pragma once
// One Gauss–Seidel sweep over a cluster's contacts, and the Jacobi residual of the stopping rule:
// in place over the contact rows (frictionless and Coulomb) and over a packed copy
// (solve/packed_cluster.hpp). Each contact in turn gets its exact local solve (solve/
// contact_law.hpp), over-relaxed when frictionless (SolverSettings::relaxation), and its impulse
// change is applied to its grains at once (solve/impulses.hpp). Inline templates: these loops are
// the solver's hot path, compiled into the driver (solve/nlgs.cpp).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "branch_free.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "solve/contact_law.hpp"
#include "solve/impulses.hpp"
#include "solve/packed_cluster.hpp"
#include "solve/stopping_rule.hpp"

namespace grancorr::sim {

// Frictionless, in place over rows [first, last): only normal impulses and translations.
template <bool Compliant>
SweepNorms sweep_normal(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                        double relax) {
  const double shear_rate = law.shear_rate, dt = law.dt;
  SweepNorms s;
  double* __restrict cx = g.cx.data();
  double* __restrict cy = g.cy.data();
  const double* __restrict im = g.inv_mass.data();
  for (std::size_t k = first; k < last; ++k) {
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double nx = c.nx[k], ny = c.ny[k];
    const double un = (cx[b] - cx[a] + shear_rate * c.dy[k]) * nx + (cy[b] - cy[a]) * ny;
    const double old = c.pn[k];
    double pn;
    if constexpr (Compliant) {
      const NormalTargets t = normal_targets(c, k, law);
      const CompliantStep st = compliant_step(t.impact, t.gap, un, old, 1.0 / c.wnn[k], law.compliance, dt);
      s.overlap = std::max(s.overlap, st.violation);
      pn = std::max(0.0, old + relax * st.step);
    } else {
      s.overlap = std::max(s.overlap, -(c.gap[k] + dt * un));
      pn = relaxed_normal(old, relax, c.target_n[k], un, c.wnn[k]);
    }
    const double dp = pn - old;
    if (dp != 0.0) {
      c.pn[k] = pn;
      push_pair<1>(cx, cy, a, b, {dp * nx, dp * ny}, im[a], im[b]);
    }
    s.sum_dp2 += dp * dp;
    s.max_dp = std::max(s.max_dp, std::abs(dp));
    s.sum_p += pn;
    s.active += pn > 0.0;
  }
  return s;
}

// With Coulomb friction (2D local solves, rotations), in place over the rows row(0), …,
// row(count − 1).
template <class Row>
SweepNorms sweep_coulomb(Grains& g, Contacts& c, std::size_t count, Row row, const ContactLaw& law) {
  SweepNorms s;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t k = row(q);
    const double un = normal_velocity(g, c, k, law.shear_rate), ut = tangential_velocity(g, c, k, law.shear_rate);
    const double oldn = c.pn[k], oldt = c.pt[k];
    s.overlap = std::max(s.overlap, -(c.gap[k] + law.dt * (un + law.compliance * c.wnn[k] * oldn)));
    const LocalImpulse p = local_solve(c, k, law, un - c.wnn[k] * oldn, ut - c.wtt[k] * oldt);
    const double dpn = p.pn - oldn, dpt = p.pt - oldt;
    if (dpn != 0.0 || dpt != 0.0) {
      c.pn[k] = p.pn;
      c.pt[k] = p.pt;
      apply_impulse<true>(g, c, k, dpn, dpt);
    }
    const double d2 = dpn * dpn + dpt * dpt;
    s.sum_dp2 += d2;
    s.max_dp = std::max(s.max_dp, std::sqrt(d2));
    s.sum_p += p.pn;
    s.active += p.pn > 0.0;
  }
  return s;
}

// The residual in place over rows [first, last) (nothing is applied).
inline Residual jacobi_residual(const Grains& g, const Contacts& c, std::size_t first, std::size_t last,
                                const ContactLaw& law) {
  double r = 0.0, ov = 0.0;
  const bool fric = law.frictional();
  for (std::size_t k = first; k < last; ++k) {
    const double un = normal_velocity(g, c, k, law.shear_rate);
    if (law.compliance == 0.0)
      ov = std::max(ov, -(c.gap[k] + law.dt * un));
    else
      ov = std::max(ov, -(c.gap[k] + law.dt * (un + law.compliance * c.wnn[k] * c.pn[k])));
    if (!fric) {
      const double pn = local_solve(c, k, law, un - c.wnn[k] * c.pn[k], 0.0).pn;
      r = std::max(r, std::abs(pn - c.pn[k]));
    } else {
      const double ut = tangential_velocity(g, c, k, law.shear_rate);
      const LocalImpulse p = local_solve(c, k, law, un - c.wnn[k] * c.pn[k], ut - c.wtt[k] * c.pt[k]);
      r = std::max(r, std::hypot(p.pn - c.pn[k], p.pt - c.pt[k]));
    }
  }
  return {r, ov};
}

// Frictionless, over m packed records (velocities v, inverse masses im of the local grains).
template <bool Compliant>
SweepNorms sweep_packed(PackedContact* __restrict pc, std::size_t m, double* __restrict v, const double* __restrict im,
                        double dt, double relax, double eta) {
  SweepNorms s;
  for (std::size_t k = 0; k < m; ++k) {
    PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny;
    const double old = q.pn;
    double pn;
    if constexpr (Compliant) {
      const CompliantStep st = compliant_step(q.target, q.gap, un, old, q.inv_w, eta, dt);
      s.overlap = std::max(s.overlap, st.violation);
      pn = max0(old + relax * st.step);
    } else {
      s.overlap = std::max(s.overlap, -(q.gap + dt * un));
      pn = relaxed_normal_packed(old, relax, q.target, un, q.inv_w);
    }
    const double dp = pn - old;
    // Branch-free: about half the candidates of a dense step stay open (dp = 0), in no
    // predictable pattern, and a mispredicted branch cost more than the four updates (adding a
    // zero leaves a velocity unchanged).
    q.pn = pn;
    push_pair<2>(v, v + 1, a, b, {dp * q.nx, dp * q.ny}, im[a], im[b]);
    s.sum_dp2 += dp * dp;
    s.max_dp = std::max(s.max_dp, std::abs(dp));
    s.sum_p += pn;
    // pn is +0.0 or positive (max0), so pn > 0 iff its bits are not all zero: a test the compiler
    // does not turn back into a branch.
    s.active += std::bit_cast<std::uint64_t>(pn) != 0;
  }
  return s;
}

// The residual over m packed records.
template <bool Compliant>
Residual residual_packed(const PackedContact* pc, std::size_t m, const double* v, double dt, double eta) {
  double r = 0.0, ov = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny;
    if constexpr (Compliant) {
      const CompliantStep st = compliant_step(q.target, q.gap, un, q.pn, q.inv_w, eta, dt);
      r = std::max(r, std::abs(std::max(0.0, q.pn + st.step) - q.pn));
      ov = std::max(ov, st.violation);
    } else {
      r = std::max(r, std::abs(std::max(0.0, q.pn + (q.target - un) * q.inv_w) - q.pn));
      ov = std::max(ov, -(q.gap + dt * un));
    }
  }
  return {r, ov};
}

}  // namespace grancorr::sim
