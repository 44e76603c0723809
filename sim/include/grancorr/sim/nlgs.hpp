#pragma once
// Nonlinear Gauss–Seidel over the contacts of one cluster, with an exact local solve per contact:
// frictionless, the 1D projection P_n = max(0, P_n + (τ_n − u_n)/W_nn); frictional, the 2D
// problem with the 2×2 Delassus block W solved by cases (no contact / stick / slip forward / slip
// backward) — not a cone relaxation (REFERENCES §4). Frictionless sweeps are over-relaxed by
// SolverSettings::relaxation ω (projected SOR, P_n ← max(0, P_n + ω (τ_n − u_n)/W_nn)): the same
// fixed points, fewer sweeps in large clusters; ω = 1 is the plain exact-local-solve sweep.
//
// Stopping rule (per cluster): after a sweep, with ΔP the change of each contact's impulse vector
// in that sweep and P̄ the mean normal impulse of the contacts with P_n > 0,
//     sqrt(mean |ΔP|²) ≤ tol·P̄   and   max |ΔP| ≤ 16·tol·P̄            (LMGC90 'QM/16'),
// then a full residual — the largest change a Jacobi pass of local solves would make, relative
// to P̄ — must also be ≤ 16·tol; otherwise sweeping continues. Both the sweep and the final pass
// must also leave no predicted end-of-step overlap −(g + dt u_n) above law.overlap_tolerance (a
// length): near jamming P̄ is self-stress and the relative rule alone lets overlaps grow. All
// criteria are relative or lengths, so the solve is invariant under a scaling of all velocities
// with 1/dt (Bagnold invariance holds bit for bit).
// A cluster that reaches max_iterations sweeps is reported as capped.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"

namespace grancorr::support {
class WorkerTeam;
}

namespace grancorr::sim {

struct SolveStats {
  std::int64_t iterations = 0;      // largest sweep count over the clusters of the step
  std::int64_t contact_updates = 0; // local solves performed (all clusters)
  std::int64_t capped_clusters = 0; // clusters that hit max_iterations
  double residual = 0.0;            // largest final residual over clusters (relative to P̄)
  double overlap = 0.0;             // largest predicted end-of-step overlap −(g + dt u_n) left (length)
  std::int64_t rounds = 0;          // active-set rounds of the step (clusters.hpp, solve_step)
  std::int64_t largest_cluster = 0; // contacts in the largest cluster
  void merge(const SolveStats& o) noexcept;
};

// The exact local problem of one contact. u0 = (u0_n, u0_t): the contact's relative velocity
// without its own impulse; returns the impulse solving the law for this contact alone.
struct LocalImpulse {
  double pn, pt;
};
LocalImpulse local_solve_normal(double u0n, double target_n, double wnn) noexcept;
LocalImpulse local_solve_coulomb(double u0n, double u0t, double target_n, double target_t, double wnn,
                                 double wnt, double wtt, double mu) noexcept;
// With compliance η (ContactLaw::compliance): the gap part of the normal law is the rigid problem
// with W_nn(1 + η) (u0 + W P + η W P ≥ τ_gap), the impact part keeps W_nn; the solution is the
// branch with the larger P_n (for two discs W_nt = 0, so P_t follows P_n through the cone only):
//     P_n = max(0, (τ_imp − u0_n)/W_nn, (τ_gap − u0_n)/(W_nn (1 + η))).
LocalImpulse local_solve_normal_compliant(double u0n, NormalTargets t, double wnn, double eta) noexcept;
// Contact k's exact local problem for the law (frictionless or Coulomb, rigid or compliant);
// u0 = (u0_n, u0_t) its relative velocity without its own impulse.
LocalImpulse local_solve(const Contacts& c, std::size_t k, const ContactLaw& law, double u0n, double u0t) noexcept;

// Applies the warm-start impulses of contacts [first, last) to the grain velocities.
void apply_impulses(Grains& g, const Contacts& c, std::size_t first, std::size_t last, bool frictional);

// Clusters of at least this many contacts are cut into two bands of grains and a seam (nlgs.cpp);
// with a team, two threads sweep the bands at once, then one the seam, with a barrier between
// (measured: sim/README-physics.md, "Two threads"). Smaller ones: one thread each.
inline constexpr std::size_t kTeamClusterContacts = 1024;

// Working memory of solve_cluster (a cluster's packed copy, its band and colour order, the
// norms its threads share), kept by the caller so that the solves allocate nothing once the sizes
// have been reached: one per thread that solves at once (a team solving one cluster together
// shares its caller's). Its contents carry nothing from one solve to the next. Opaque (the layout
// is nlgs.cpp's); made empty, filled at the first solve; movable, not copyable.
class SolveScratch {
 public:
  SolveScratch() noexcept;
  ~SolveScratch();
  SolveScratch(SolveScratch&&) noexcept;
  SolveScratch& operator=(SolveScratch&&) noexcept;
  struct Impl;
  Impl& impl();  // made at the first use (also after a move from this one)

 private:
  std::unique_ptr<Impl> impl_;
};

// Solves contacts [first, last) (one connected cluster) to the stopping rule; updates impulses
// and grain velocities. With apply_warm, the contacts' impulses are first added to the velocities
// (as apply_impulses; a packed cluster adds them to its packed copy, the same sums), otherwise
// they are assumed to be in the velocities already. With a team (used for clusters of
// ≥ kTeamClusterContacts contacts), its threads work on the cluster together; the result is bit
// for bit the same as without: the bands share no grain, and the norms are summed per band and
// seam, combined in a fixed order, whatever the team size.
SolveStats solve_cluster(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                         const SolverSettings& settings, SolveScratch& scratch, support::WorkerTeam* team = nullptr,
                         bool apply_warm = false);

}  // namespace grancorr::sim
