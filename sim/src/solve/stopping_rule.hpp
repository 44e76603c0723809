#pragma once
// The stopping rule of a cluster's Gauss–Seidel solve, written once, and the loop that applies it
// (iterate_to_rule: every solve path of solve/nlgs.cpp runs its sweeps through it).
//
// After a sweep, with ΔP the change of each contact's impulse vector in that sweep and P̄ the mean
// normal impulse of the contacts with P_n > 0,
//     sqrt(mean |ΔP|²) ≤ tol·P̄   and   max |ΔP| ≤ 16·tol·P̄            (LMGC90 'QM/16'),
// then a full residual — the largest change a Jacobi pass of local solves would make, relative
// to P̄ — must also be ≤ 16·tol; otherwise sweeping continues. Both the sweep and the final pass
// must also leave no predicted end-of-step overlap −(g + dt u_n) above law.overlap_tolerance (a
// length): near jamming P̄ is self-stress and the relative rule alone lets overlaps grow. All
// criteria are relative or lengths, so the solve is invariant under a scaling of all velocities
// with 1/dt (Bagnold invariance holds bit for bit). A cluster that reaches max_iterations sweeps
// is reported as capped, with the residual of the state it stops at.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/scene.hpp"
#include "solve/nncg.hpp"
#include "solve/solve_stats.hpp"

namespace grancorr::sim {

// LMGC90's 'QM/16': the largest change may be this many times the tolerance (the quadratic mean
// once), and so may the final Jacobi residual.
inline constexpr double kLargestChangeFactor = 16.0;

// One sweep's norms (over the contacts it swept).
struct SweepNorms {
  double sum_dp2 = 0.0, max_dp = 0.0, sum_p = 0.0;
  double overlap = 0.0;  // largest predicted end-of-step overlap −(g + dt u_n) met in the sweep
  std::int64_t active = 0;
};
// Another part's norms added to s (sums and maxima; in a fixed order, the same bits).
inline void accumulate(SweepNorms& s, const SweepNorms& p) noexcept {
  s.sum_dp2 += p.sum_dp2;
  s.max_dp = std::max(s.max_dp, p.max_dp);
  s.sum_p += p.sum_p;
  s.overlap = std::max(s.overlap, p.overlap);
  s.active += p.active;
}

// Largest change a Jacobi pass of exact local solves would make (nothing is applied), and the
// largest predicted end-of-step overlap −(g + dt u_n) of the current velocities.
struct Residual {
  double impulse = 0.0, overlap = 0.0;
};

// The sweep part of the rule on one sweep's norms over n contacts.
[[nodiscard]] inline bool sweep_converged(const SweepNorms& s, double n, double tol, double overlap_tol) noexcept {
  if (!(s.overlap <= overlap_tol)) return false;
  return s.active > 0 ? (std::sqrt(s.sum_dp2 / n) <= tol * (s.sum_p / static_cast<double>(s.active)) &&
                         s.max_dp <= kLargestChangeFactor * tol * (s.sum_p / static_cast<double>(s.active)))
                      : s.max_dp == 0.0;
}

// The residual relative to P̄ = sum_p / active (without contacts in contact: 0 or 1, whether
// anything would still change).
[[nodiscard]] inline double relative_residual(double impulse, double sum_p, std::int64_t active) noexcept {
  return active > 0 ? impulse / (sum_p / static_cast<double>(active)) : (impulse == 0.0 ? 0.0 : 1.0);
}

// The final part of the rule: the Jacobi residual against 16·tol·P̄, and the overlap.
[[nodiscard]] inline bool residual_converged(const Residual& r, double sum_p, std::int64_t active, double tol,
                                             double overlap_tol) noexcept {
  return (active > 0 ? r.impulse <= kLargestChangeFactor * tol * (sum_p / static_cast<double>(active))
                     : r.impulse == 0.0) &&
         r.overlap <= overlap_tol;
}

// Sweeps a cluster of m contacts to the rule: sweep(it) performs sweep it (1, 2, …) and returns
// its norms; residual() is the Jacobi residual of the current state; impulse_sums() the sum and
// count of the positive normal impulses (for the residual of a capped solve). With
// SolverMethod::nncg, accelerate(β) applies the momentum after each sweep that has not met the
// rule (solve/nncg.hpp; β from the sweeps' Σ|ΔP|², 0 = restart), so the rule is always judged on
// a sweep's result. On a team every thread runs this loop with the same norms, so all take the
// same decisions.
template <class Sweep, class ResidualOf, class ImpulseSums, class Accelerate>
SolveStats iterate_to_rule(std::size_t m, const ContactLaw& law, const SolverSettings& settings, Sweep sweep,
                           ResidualOf residual, ImpulseSums impulse_sums, Accelerate accelerate) {
  SolveStats st;
  st.largest_cluster = static_cast<std::int64_t>(m);
  const double tol = settings.tolerance, n = static_cast<double>(m);
  const bool nncg = uses_momentum(settings, law);
  double prev_d2 = 0.0;
  for (std::int64_t it = 1; it <= settings.max_iterations; ++it) {
    const SweepNorms s = sweep(it);
    st.iterations = it;
    st.contact_updates += static_cast<std::int64_t>(m);
    if (sweep_converged(s, n, tol, law.overlap_tolerance)) {
      const Residual res = residual();
      st.residual = relative_residual(res.impulse, s.sum_p, s.active);
      st.overlap = res.overlap;
      if (residual_converged(res, s.sum_p, s.active, tol, law.overlap_tolerance)) return st;
    }
    if (nncg && it < settings.max_iterations) {
      accelerate(momentum_factor(s.sum_dp2, prev_d2, it == 1));
      prev_d2 = s.sum_dp2;
    }
  }
  const Residual res = residual();
  const auto [sum_p, active] = impulse_sums();
  st.residual = relative_residual(res.impulse, sum_p, active);
  st.overlap = res.overlap;
  st.capped_clusters = 1;
  return st;
}

}  // namespace grancorr::sim
