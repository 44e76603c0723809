#pragma once
// Independent clusters of a step's contacts: connected components of the graph whose nodes are
// grains and whose edges are candidate contacts. Clusters share no grain, so each is solved on its
// own — an isolated pair in closed form (one exact local solve), a converged cluster is left alone
// while others iterate — and clusters can run on different threads with results that do not depend
// on the thread count or on scheduling.
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/nlgs.hpp"
#include "grancorr/sim/worker_team.hpp"

namespace grancorr::sim {

struct Clusters {
  std::vector<std::int32_t> start;  // cluster c owns contacts [start[c], start[c+1]) after grouping
  [[nodiscard]] std::size_t count() const noexcept { return start.empty() ? 0 : start.size() - 1; }
};

// Finds the components of the first `count` contacts and reorders them so that each cluster is a
// contiguous range. Clusters appear in the order of their first contact; contacts keep their
// relative order; rows from `count` on are untouched.
void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out);
inline void group_clusters(std::size_t n_grains, Contacts& c, Clusters& out) {
  group_clusters(n_grains, c, c.size(), out);
}

// Solves the clusters that contain a contact with round == only_round (every cluster when
// only_round < 0), on the team's threads: clusters of ≥ kTeamClusterContacts contacts one after
// another by the whole team or one per thread (measured choice, split_choice.hpp; nlgs.hpp), the
// others one per thread. With
// apply_warm, the contacts' impulses are first added to the velocities (warm start); otherwise
// they are assumed to be in the velocities already. The result is the same for any team size.
SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, WorkerTeam& team, bool apply_warm = true,
                          std::int32_t only_round = -1);
// The same on a team of `threads` threads made for this call.
SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, int threads, bool apply_warm = true,
                          std::int32_t only_round = -1);

// The step's whole solve with an active set: contacts that can act on their own (impacting, or
// carrying a warm-start impulse) are clustered and solved first; then every dormant contact is
// checked against its target, the violated ones join, and only the clusters they touch are
// solved again, until no dormant contact is violated. Dormant contacts never link clusters, which
// keeps clusters small; the check guarantees the result is the same law on all candidates.
SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      WorkerTeam& team);
SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      int threads);

}  // namespace grancorr::sim
