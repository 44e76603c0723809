#pragma once
// Independent clusters of a step's contacts: connected components of the graph whose nodes are
// grains and whose edges are candidate contacts. Clusters share no grain, so each is solved on its
// own — an isolated pair in closed form (one exact local solve), a converged cluster is left alone
// while others iterate — and clusters can run on different threads with results that do not depend
// on the thread count or on scheduling.
#include <cstdint>
#include <utility>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/nlgs.hpp"
#include "grancorr/support/worker_team.hpp"

namespace grancorr::sim {

// Working memory of solve_step's active-set rounds, kept with the clusters across rounds and steps
// so that a round allocates nothing once the sizes have been reached (clusters.cpp).
struct ActiveSetWork {
  struct Range {
    std::int32_t first, last;  // rows [first, last) of the contacts
    std::int32_t key;          // rank of the cluster in the order of a full regrouping (clusters.cpp)
    std::int32_t lo, hi;       // its rooms: rows [lo, first) and [last, hi) hold dormant contacts only
  };
  std::vector<Range> range;             // clusters of the step so far; merged ones get last = first
  std::vector<std::int32_t> cluster_of_grain;  // live cluster holding a grain, −1: none
  std::vector<std::int32_t> parent;     // union–find: grains, then one node per cluster
  std::vector<std::int32_t> comp_of_root;
  std::vector<std::int32_t> id_of_row, row_of_id;  // contact identity = its row as built
  std::vector<std::int32_t> joined, touched, nodes, layout, dst, src;  // one round's lists
  std::vector<std::int32_t> comp_root, comp_key, comp_size, comp_order, comp_offset, comp_fill, comp_lo, comp_hi,
      comp_cluster;
  std::vector<std::int32_t> comp_stay, comp_stay_pre, comp_stay_first, comp_stay_size;  // the constituent kept in place
  std::vector<std::int32_t> row_mark, row_dst_mark, cluster_mark;
  std::int32_t stamp_base = 0;  // the marks of earlier steps are below it (so they need no clearing)
  std::vector<std::pair<std::int32_t, std::int32_t>> solve_list;
  std::vector<std::int32_t> group_start;  // the first round's grouping (solve_step)
  // The first round's grouping (solve_step, group_first_round): the near rows of the network
  // rule, a union–find over the grains, a cluster id per root (−1 between calls), and per
  // live row / first-pass cluster / near row their labels.
  std::vector<std::int32_t> near, uf, id_of_root, live_label, pass_root, pass_size, pass_label, pass_first,
      near_label, final_root, grouped;
  Contacts::RowScratch rows;
  // solve_cluster's, one per thread that solves at once: solve[t] for thread t inside team.run,
  // solve[0] on the calling thread outside it (grown to the team's size when first needed).
  std::vector<SolveScratch> solve;
  bool always_regroup = false;  // tests: take the full-regrouping path every round (same result)
};

struct Clusters {
  std::vector<std::int32_t> start;  // cluster c owns contacts [start[c], start[c+1]) after grouping
  ActiveSetWork work;               // solve_step's scratch (not part of the result)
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
// Only the solve scratch in cl.work is changed.
SolveStats solve_clusters(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, support::WorkerTeam& team, bool apply_warm = true,
                          std::int32_t only_round = -1);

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
// The first round (with the network rule's join) is grouped as a full regrouping groups it and
// the rows permuted once; a later round regroups only the clusters it touches and moves only
// their rows (clusters.cpp, ActiveSet); each cluster's rows and their order are those of a full
// regrouping each round, so the result is that of one bit for bit. On return cl.start lists the ranges in row order: the
// clusters, and each dormant contact as a range of its own (dormant rows may lie between
// clusters). The scratch in cl.work is kept for the next step.
SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      support::WorkerTeam& team, double live_gap = 0.0);

// Contacts of a first-round cluster from which solve_step treats the flow as a network (above).
inline constexpr std::int32_t kNetworkContacts = 256;

// Whether a contact (gap g, free normal velocity u⁻_n, warm-start impulse P_n) is live in the
// first round: closing within live_gap by its free velocity (g + dt u⁻_n ≤ live_gap; 0:
// impacting within the step) or carrying a warm-start impulse. Of plain values and with `|`, so
// that solve_step's classifying pass stays branch-free (which rows are live follows no pattern).
inline bool starts_live(double gap, double un_pre, double pn, double dt, double live_gap) noexcept {
  return (gap + dt * un_pre <= live_gap) | (pn > 0.0);
}

}  // namespace grancorr::sim
