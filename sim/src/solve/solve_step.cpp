#include "solve/solve_step.hpp"

#include <algorithm>
#include <cstddef>

#include "branch_free.hpp"
#include "solve/contact_law.hpp"

namespace grancorr::sim {

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, StepSolveWork& work, const ContactLaw& law,
                      const SolverSettings& settings, support::WorkerTeam& team, double live_gap) {
  const std::size_t n = c.size();
  ActiveSetWork& w = work.active;
  FirstRoundWork& fr = work.first;
  ActiveSet set(g, c, w);
  // Round 0: impacting contacts and those with a warm start; the others start dormant with P = 0.
  // Its clusters are grouped as group_clusters does (the rows are still as built: row =
  // identity), and with the network rule grouped again with the near contacts after them, as
  // two full regroupings would do; then the rows are permuted once into that layout (install).
  // Why: the incremental join of round 0 moved the live third of the rows, and the network
  // rule's join (another third) then ran out of free rows, so most steps permuted all rows again.
  // One pass classifies the rows: live, near (dormant, closing within live_gap: the network
  // rule's candidates, joined below if the rule fires) or dormant. Branch-free: which rows are
  // live follows no pattern, and the mispredicted branches were half of solve_step's own time.
  auto& grouped = w.layout;
  grouped.resize(n);
  fr.near.resize(n);
  std::size_t n_live = 0, n_near = 0;
  {
    const double* __restrict gap = c.gap.data();
    const double* __restrict un_pre = c.un_pre.data();
    double* __restrict pn = c.pn.data();
    double* __restrict pt = c.pt.data();
    std::int32_t* __restrict round = c.round.data();
    std::int32_t* __restrict live_rows = grouped.data();
    std::int32_t* __restrict near_rows = fr.near.data();
    const double dt = law.dt;
    const bool with_near = live_gap > 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const bool live = starts_live(gap[k], un_pre[k], pn[k], dt, 0.0);
      // Not live, so pn ≤ 0 and starts_live at live_gap is the closing test alone.
      const bool near = !live & with_near & starts_live(gap[k], un_pre[k], pn[k], dt, live_gap);
      // A live row joins round 0 and keeps its impulses; a dormant one keeps its round and starts
      // with P = +0. Without a branch on live (branch_free.hpp).
      round[k] = select(live, 0, round[k]);
      pn[k] = select(live, pn[k], 0.0);
      pt[k] = select(live, pt[k], 0.0);
      live_rows[n_live] = static_cast<std::int32_t>(k);
      near_rows[n_near] = static_cast<std::int32_t>(k);
      n_live += live;
      n_near += near;
    }
  }
  grouped.resize(n_live);
  fr.near.resize(n_near);
  std::size_t dormant = n - n_live;
  FirstRound first_round(g.size(), c, fr, w.layout);
  const std::int32_t largest = first_round.live_clusters();
  // A network: the contacts closing within live_gap join the first round (solve_step.hpp).
  const bool network = live_gap > 0.0 && largest >= kNetworkContacts && !fr.near.empty();
  if (network) {
    for (const std::int32_t k : fr.near) c.round[static_cast<std::size_t>(k)] = 0;
    dormant -= fr.near.size();
  }
  first_round.finish(network);
  const auto& start = fr.group_start;
  set.install(start);  // the solve list: every cluster, in key order
  SolveStats total = solve_ranges(g, c, w.solve_list, law, settings, team, true, work.solve);
  for (std::int32_t round = 1; dormant > 0; ++round) {
    // Every dormant contact is checked, in row order (the columns read in sequence); the joined
    // ones are then taken by identity.
    w.joined.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (c.round[k] < 0 && normal_velocity(g, c, k, law.shear_rate) < c.target_n[k]) {
        c.round[k] = round;
        w.joined.push_back(w.id_of_row[k]);
      }
    if (w.joined.empty()) break;  // no dormant contact violated: done
    std::sort(w.joined.begin(), w.joined.end());
    dormant -= w.joined.size();
    set.join(round);
    total.merge(solve_ranges(g, c, w.solve_list, law, settings, team, false, work.solve));
    total.rounds = round;
  }
  // cl spans every contact for the observers: the clusters, and each dormant row on its own.
  set.write_ranges(cl);
  return total;
}

}  // namespace grancorr::sim
