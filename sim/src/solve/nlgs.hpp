#pragma once
// Nonlinear Gauss–Seidel over the contacts of one cluster, to the stopping rule
// (solve/stopping_rule.hpp): sweeps of exact local solves (solve/sweeps.hpp, solve/
// contact_law.hpp), frictionless ones over-relaxed by SolverSettings::relaxation ω (projected SOR,
// P_n ← max(0, P_n + ω (τ_n − u_n)/W_nn): the same fixed points, fewer sweeps in large
// clusters; ω = 1 is the plain exact-local-solve sweep). Forward sweeps only: alternating
// directions (symmetric Gauss–Seidel) was measured to need ~50 % more sweeps on sheared dense
// states (ν = 0.8, tol 1e-4).
//
// The paths, by cluster: frictionless clusters of ≥ kPackedContacts contacts are swept on a
// packed copy (solve/packed_cluster.hpp) in colour order (solve/sweep_order.hpp); frictional ones
// of ≥ kTeamClusterContacts in band order over the rows; the others in row order over the rows.
// Clusters of ≥ kTeamClusterContacts contacts may be swept by a team: two threads sweep the two
// bands at once, then one the seam.
#include <cstddef>
#include <memory>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"
#include "solve/solve_stats.hpp"
#include "solve/sweep_order.hpp"

namespace grancorr::support {
class WorkerTeam;
}

namespace grancorr::sim {

// Frictionless clusters of at least this many contacts are swept on a packed copy.
inline constexpr std::size_t kPackedContacts = 16;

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
