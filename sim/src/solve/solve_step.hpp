#pragma once
// The step's whole solve with an active set: contacts that can act on their own (impacting, or
// carrying a warm-start impulse) are clustered first. When that makes a network (a cluster of
// ≥ kNetworkContacts contacts), every contact within live_gap of closing by its free velocity
// joins before the first solve (starts_live; see below). These are solved; then every dormant
// contact is checked against its target, the violated ones join, and only the clusters they touch
// are solved again, until no dormant contact is violated. Dormant contacts never link clusters,
// which keeps clusters small; the check guarantees the result is the same law on all candidates.
//
// Why the network rule: in a dense flow the contacts that the first solve pushes shut join the
// giant cluster a few at a time, and each of those rounds solved the whole giant cluster again
// (10⁴ grains at ν = 0.8: ~6 rounds, three quarters of the sweeps). Joining the near ones at
// once costs their sweeps (most stay open) and saves the rounds. In dilute flows, where no
// network forms, it would only merge isolated pairs (solved in closed form) into clusters, so it
// is not done there. Either way the result is the law on all candidates.
// The first round (with the network rule's join) is grouped as a full regrouping groups it
// (solve/first_round.hpp) and the rows permuted once; a later round regroups only the clusters
// it touches and moves only their rows (solve/active_set.hpp); each cluster's rows and their
// order are those of a full regrouping each round, so the result is that of one bit for bit.
#include <cstdint>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"
#include "grancorr/support/worker_team.hpp"
#include "solve/active_set.hpp"
#include "solve/cluster_solves.hpp"
#include "solve/clusters.hpp"
#include "solve/first_round.hpp"
#include "solve/solve_stats.hpp"

namespace grancorr::sim {

// Contacts of a first-round cluster from which solve_step treats the flow as a network (above).
inline constexpr std::int32_t kNetworkContacts = 256;

// Whether a contact (gap g, free normal velocity u⁻_n, warm-start impulse P_n) is live in the
// first round: closing within live_gap by its free velocity (g + dt u⁻_n ≤ live_gap; 0:
// impacting within the step) or carrying a warm-start impulse. Of plain values and with `|`, so
// that solve_step's classifying pass stays branch-free (which rows are live follows no pattern).
inline bool starts_live(double gap, double un_pre, double pn, double dt, double live_gap) noexcept {
  return (gap + dt * un_pre <= live_gap) | (pn > 0.0);
}

// solve_step's working memory, kept across steps so that a step allocates nothing once the
// sizes have been reached; its contents carry nothing from one step to the next.
struct StepSolveWork {
  ActiveSetWork active;
  FirstRoundWork first;
  ThreadScratch solve;
};

// Solves the step's contacts (above); on return cl.start lists the ranges in row order: the
// clusters, and each dormant contact as a range of its own (dormant rows may lie between
// clusters).
SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, StepSolveWork& work, const ContactLaw& law,
                      const SolverSettings& settings, support::WorkerTeam& team, double live_gap = 0.0);

}  // namespace grancorr::sim
