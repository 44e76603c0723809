#pragma once
// The nonsmooth nonlinear conjugate-gradient momentum between Gauss–Seidel sweeps (NNCG;
// Silcowitz, Niebe & Erleben 2010), SolverSettings::method = nncg. With x_k the impulses at the
// start of sweep k, x̃ = PGS(x_k) its result and Δ_k = x̃ − x_k the sweep's change:
//     β_k = |Δ_k|² / |Δ_{k−1}|²,   d_k = β_k d_{k−1} + Δ_k,   x_{k+1} = proj(x̃ + β_k d_{k−1}),
// restarted (β_k = 0, d_k = Δ_k) at the first sweep and whenever |Δ_k| > |Δ_{k−1}| (β_k > 1: the
// iteration is not contracting along d, the momentum would amplify the error). PGS is a
// (projected) gradient step of the contact problem's quadratic form, so Δ plays the role of
// the steepest-descent direction and β that of Fletcher–Reeves' ratio. proj is the admissible
// set of the local law (P_n ≥ 0, |P_t| ≤ μ P_n): the sweep that follows is the exact local solve,
// so the fixed points are PGS's and the stopping rule (solve/stopping_rule.hpp) is unchanged.
// Each pass adds the projected momentum's impulse change to the grain velocities, the same
// push as a sweep's (solve/impulses.hpp), in the sweep order of its part (same bits for any
// team size: passes over the two bands touch disjoint grains, as their sweeps do).
#include <algorithm>
#include <cstddef>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"
#include "solve/impulses.hpp"
#include "solve/packed_cluster.hpp"

namespace grancorr::sim {

// Whether a solve under these settings adds the momentum: nncg, or automatic (normally resolved
// with the scene already: resolved()) with friction. The one test, for the loop and the set-up.
[[nodiscard]] inline bool uses_momentum(const SolverSettings& settings, const ContactLaw& law) noexcept {
  return settings.method == SolverMethod::nncg || (settings.method == SolverMethod::automatic && law.frictional());
}

// β_k from this sweep's |Δ_k|² and the previous one's (0 at the first sweep: restart).
[[nodiscard]] inline double momentum_factor(double d2, double prev_d2, bool first) noexcept {
  if (first || !(prev_d2 > 0.0)) return 0.0;
  const double beta = d2 / prev_d2;
  return beta > 1.0 ? 0.0 : beta;  // the restart rule
}

// The state of the momentum over a cluster's rows: x_k (start) and d_{k−1} (dir), per row
// (normal, and tangential when frictional: 2 per row).
struct Momentum {
  std::vector<double> start, dir;
};

// Starts the momentum at the current impulses of the m packed records (d = 0).
inline void momentum_begin_packed(Momentum& w, const PackedContact* pc, std::size_t m) {
  w.start.resize(m);
  w.dir.assign(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) w.start[k] = pc[k].pn;
}

// One momentum pass over packed records [k0, k1) (frictionless: P_n ≥ 0 is the projection).
inline void momentum_packed(Momentum& w, PackedContact* __restrict pc, std::size_t k0, std::size_t k1,
                            double* __restrict v, const double* __restrict im, double beta) {
  double* __restrict start = w.start.data();
  double* __restrict dir = w.dir.data();
  for (std::size_t k = k0; k < k1; ++k) {
    PackedContact& q = pc[k];
    const double old_dir = dir[k];
    dir[k] = beta * old_dir + (q.pn - start[k]);
    const double pn = std::max(0.0, q.pn + beta * old_dir);
    const double dp = pn - q.pn;
    start[k] = pn;
    if (dp == 0.0) continue;
    q.pn = pn;
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    push_pair<2>(v, v + 1, a, b, {dp * q.nx, dp * q.ny}, im[a], im[b]);
  }
}

// Starts the momentum at the current impulses of rows row(0), …, row(count − 1).
template <class Row>
void momentum_begin_rows(Momentum& w, const Contacts& c, std::size_t count, Row row) {
  w.start.resize(2 * count);
  w.dir.assign(2 * count, 0.0);
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t k = row(q);
    w.start[2 * q] = c.pn[k];
    w.start[2 * q + 1] = c.tangential ? c.pt[k] : 0.0;
  }
}

// One momentum pass over rows row(q0), …, row(q1 − 1) in place (grains' velocities and, when
// frictional, spins; the projection onto the Coulomb cone P_n ≥ 0, |P_t| ≤ μ P_n).
template <class Row>
void momentum_rows(Momentum& w, Grains& g, Contacts& c, std::size_t q0, std::size_t q1, Row row, double mu,
                   double beta) {
  const bool fric = mu > 0.0;
  for (std::size_t q = q0; q < q1; ++q) {
    const std::size_t k = row(q);
    const double pn_now = c.pn[k], pt_now = fric ? c.pt[k] : 0.0;
    const double dn = w.dir[2 * q], dt = w.dir[2 * q + 1];
    w.dir[2 * q] = beta * dn + (pn_now - w.start[2 * q]);
    w.dir[2 * q + 1] = beta * dt + (pt_now - w.start[2 * q + 1]);
    const double pn = std::max(0.0, pn_now + beta * dn);
    const double pt = fric ? std::clamp(pt_now + beta * dt, -mu * pn, mu * pn) : 0.0;
    w.start[2 * q] = pn;
    w.start[2 * q + 1] = pt;
    const double dpn = pn - pn_now, dpt = pt - pt_now;
    if (dpn == 0.0 && dpt == 0.0) continue;
    c.pn[k] = pn;
    if (fric) {
      c.pt[k] = pt;
      apply_impulse<true>(g, c, k, dpn, dpt);
    } else {
      apply_impulse<false>(g, c, k, dpn, 0.0);
    }
  }
}

}  // namespace grancorr::sim
