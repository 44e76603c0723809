#pragma once
// Solving a step's independent clusters on the team's threads: an isolated pair in closed form
// (one exact local solve), any other cluster by solve_cluster (solve/nlgs.hpp); clusters of
// ≥ kTeamClusterContacts contacts one after another by the whole team or one per thread (the
// measured choice of grancorr/support/split_choice.hpp), the others one per thread. The result is
// the same for any team size: clusters share no grain, and the statistics are maxima and integer
// sums.
#include <cstdint>
#include <utility>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"
#include "grancorr/support/worker_team.hpp"
#include "solve/clusters.hpp"
#include "solve/nlgs.hpp"
#include "solve/solve_stats.hpp"

namespace grancorr::sim {

// solve_cluster's scratch, one per thread that solves at once: [t] for thread t inside team.run,
// [0] on the calling thread outside it (grown to the team's size when first needed).
using ThreadScratch = std::vector<SolveScratch>;

// Solves the clusters ranges[q] = rows [first, last) (each one connected component), in this
// order for what is order-dependent (the measured split choice; results are not). With
// apply_warm, the contacts' impulses are first added to the velocities (warm start); otherwise
// they are assumed to be in the velocities already.
SolveStats solve_ranges(Grains& g, Contacts& c, const std::vector<std::pair<std::int32_t, std::int32_t>>& ranges,
                        const ContactLaw& law, const SolverSettings& settings, support::WorkerTeam& team,
                        bool apply_warm, ThreadScratch& scratch);

// Solves the clusters of cl that contain a contact with round == only_round (every cluster when
// only_round < 0); the others converged earlier and are left alone.
SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, support::WorkerTeam& team, ThreadScratch& scratch,
                          bool apply_warm = true, std::int32_t only_round = -1);

}  // namespace grancorr::sim
