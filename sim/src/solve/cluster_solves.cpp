#include "solve/cluster_solves.hpp"

#include <atomic>
#include <chrono>
#include <cstddef>

#include "solve/contact_law.hpp"
#include "solve/impulses.hpp"

namespace grancorr::sim {

namespace {
// Below this many contacts in the small clusters of a call, one thread solves them (a team
// wake-up costs microseconds on a quiet machine, a time slice on a loaded one).
constexpr std::size_t kSerialContacts = 256;
}  // namespace

SolveStats solve_ranges(Grains& g, Contacts& c, const std::vector<std::pair<std::int32_t, std::int32_t>>& ranges,
                        const ContactLaw& law, const SolverSettings& settings, support::WorkerTeam& team,
                        bool apply_warm, ThreadScratch& scratch) {
  if (scratch.size() < static_cast<std::size_t>(team.size())) scratch.resize(static_cast<std::size_t>(team.size()));
  const bool fric = law.frictional();
  const bool teamwork = team.size() > 1;
  auto big = [&](std::size_t q) {
    return teamwork && static_cast<std::size_t>(ranges[q].second - ranges[q].first) >= kTeamClusterContacts;
  };
  // On thread t (0: the caller; a whole team shares the caller's scratch).
  auto solve_one = [&](std::size_t q, SolveStats& st, int t, support::WorkerTeam* whole) {
    const auto first = static_cast<std::size_t>(ranges[q].first), last = static_cast<std::size_t>(ranges[q].second);
    if (last - first == 1 && (apply_warm || c.pn[first] == 0.0)) {
      // Isolated pair: the local solve is the exact solution of the cluster (closed form).
      const std::size_t k = first;
      if (!apply_warm) {  // its impulse is in the velocities: take it out first
        c.pn[k] = -c.pn[k];
        c.pt[k] = -c.pt[k];
        apply_impulses(g, c, k, k + 1, fric);
      }
      const double un = normal_velocity(g, c, k, law.shear_rate);
      const LocalImpulse p = local_solve(c, k, law, un, fric ? tangential_velocity(g, c, k, law.shear_rate) : 0.0);
      c.pn[k] = p.pn;
      c.pt[k] = p.pt;
      apply_impulses(g, c, k, k + 1, fric);
      SolveStats one;
      one.iterations = 1;
      one.contact_updates = 1;
      st.merge(one);
      return;
    }
    st.merge(solve_cluster(g, c, first, last, law, settings, scratch[static_cast<std::size_t>(t)], whole, apply_warm));
  };
  const std::size_t n = ranges.size();
  SolveStats total;
  if (team.size() <= 1) {
    for (std::size_t q = 0; q < n; ++q) solve_one(q, total, 0, nullptr);
    return total;
  }
  // A large cluster (the giant cluster of a dense flow) goes either to the whole team, before the
  // others, or first into the queue for one thread while the rest take the small clusters; which
  // is faster is measured (split_choice.hpp: the result is the same bit for bit either way).
  using clock = std::chrono::steady_clock;
  std::vector<std::size_t> queue;
  queue.reserve(n);
  std::vector<double> alone_s(static_cast<std::size_t>(team.size()), 0.0);
  std::vector<std::int64_t> alone_updates(static_cast<std::size_t>(team.size()), 0);
  for (std::size_t q = 0; q < n; ++q) {
    if (!big(q)) continue;
    if (team.split.team_next()) {
      const auto t0 = clock::now();
      SolveStats one;
      solve_one(q, one, 0, &team);
      if (one.contact_updates > 0)
        team.split.record(true, std::chrono::duration<double>(clock::now() - t0).count(), one.contact_updates);
      total.merge(one);
    } else {
      queue.push_back(q);
    }
  }
  const std::size_t n_alone = queue.size();
  std::size_t queued_contacts = 0;
  for (std::size_t q = 0; q < n; ++q)
    if (!big(q)) {
      queue.push_back(q);
      queued_contacts += static_cast<std::size_t>(ranges[q].second - ranges[q].first);
    }
  // A few small clusters (dilute flows, late active-set rounds) are not worth waking the team.
  if (n_alone == 0 && queued_contacts < kSerialContacts) {
    for (const std::size_t q : queue) solve_one(q, total, 0, nullptr);
    return total;
  }
  // Clusters are independent, so dynamic scheduling cannot change any result; the statistics
  // are maxima and integer sums, which do not depend on the order either.
  std::atomic<std::size_t> next{0};
  std::vector<SolveStats> part(static_cast<std::size_t>(team.size()));
  team.run([&](int t) {
    const auto tt = static_cast<std::size_t>(t);
    for (std::size_t r = next.fetch_add(1); r < queue.size(); r = next.fetch_add(1)) {
      if (r >= n_alone) {
        solve_one(queue[r], part[tt], t, nullptr);
        continue;
      }
      const auto t0 = clock::now();
      const std::int64_t before = part[tt].contact_updates;
      solve_one(queue[r], part[tt], t, nullptr);
      alone_s[tt] += std::chrono::duration<double>(clock::now() - t0).count();
      alone_updates[tt] += part[tt].contact_updates - before;
    }
  });
  for (std::size_t t = 0; t < part.size(); ++t) {
    total.merge(part[t]);
    if (alone_updates[t] > 0) team.split.record(false, alone_s[t], alone_updates[t]);
  }
  return total;
}

SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, support::WorkerTeam& team, ThreadScratch& scratch,
                          bool apply_warm, std::int32_t only_round) {
  std::vector<std::pair<std::int32_t, std::int32_t>> ranges;
  for (std::size_t q = 0; q < cl.count(); ++q) {
    const std::int32_t first = cl.start[q], last = cl.start[q + 1];
    bool dirty = only_round < 0;
    for (auto k = first; k < last && !dirty; ++k) dirty = c.round[static_cast<std::size_t>(k)] == only_round;
    if (dirty) ranges.emplace_back(first, last);  // the others converged earlier, untouched since: left alone
  }
  return solve_ranges(g, c, ranges, law, settings, team, apply_warm, scratch);
}

}  // namespace grancorr::sim
