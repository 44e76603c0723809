#include "grancorr/sim/clusters.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <numeric>
#include <vector>

#include "grancorr/sim/worker_team.hpp"

namespace grancorr::sim {

namespace {
std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

// The grouping of group_clusters on a virtual arrangement: row q is the contact rows[q]. Rewrites
// rows[0, count) so that each cluster is contiguous (clusters in the order of their first row,
// rows in their order within a cluster), so that the caller permutes the contacts only once.
void cluster_rows(std::size_t n_grains, const Contacts& c, std::vector<std::int32_t>& rows, std::size_t count,
                  Clusters& out) {
  const std::size_t k = count;
  std::vector<std::int32_t> parent(n_grains);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t q = 0; q < k; ++q) {
    const auto r = static_cast<std::size_t>(rows[q]);
    const std::int32_t ra = find_root(parent, c.i[r]), rb = find_root(parent, c.j[r]);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);  // smaller index wins: deterministic
  }
  // Number the clusters in the order of their first contact, then a stable counting sort.
  std::vector<std::int32_t> id_of_root(n_grains, -1), label(k);
  std::int32_t n_clusters = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::int32_t r = find_root(parent, c.i[static_cast<std::size_t>(rows[q])]);
    if (id_of_root[r] < 0) id_of_root[r] = n_clusters++;
    label[q] = id_of_root[r];
  }
  out.start.assign(static_cast<std::size_t>(n_clusters) + 1, 0);
  for (std::size_t q = 0; q < k; ++q) ++out.start[static_cast<std::size_t>(label[q]) + 1];
  std::partial_sum(out.start.begin(), out.start.end(), out.start.begin());
  std::vector<std::int32_t> fill(out.start.begin(), out.start.end() - 1), grouped(k);
  for (std::size_t q = 0; q < k; ++q) grouped[static_cast<std::size_t>(fill[label[q]]++)] = rows[q];
  std::copy(grouped.begin(), grouped.end(), rows.begin());
}

}  // namespace

void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out) {
  std::vector<std::int32_t> rows(count);
  std::iota(rows.begin(), rows.end(), 0);
  cluster_rows(n_grains, c, rows, count, out);
  c.permute(rows);
}

namespace {
// Below this many contacts in the small clusters of a call, one thread solves them (a team
// wake-up costs microseconds on a quiet machine, a time slice on a loaded one).
constexpr std::size_t kSerialContacts = 256;
}  // namespace

SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, WorkerTeam& team, bool apply_warm, std::int32_t only_round) {
  const bool fric = law.frictional();
  const bool teamwork = team.size() > 1;
  auto big = [&](std::size_t q) {
    return teamwork && static_cast<std::size_t>(cl.start[q + 1] - cl.start[q]) >= kTeamClusterContacts;
  };
  auto solve_one = [&](std::size_t q, SolveStats& st, WorkerTeam* whole) {
    const auto first = static_cast<std::size_t>(cl.start[q]), last = static_cast<std::size_t>(cl.start[q + 1]);
    if (only_round >= 0) {
      bool dirty = false;
      for (std::size_t k = first; k < last && !dirty; ++k) dirty = c.round[k] == only_round;
      if (!dirty) return;  // converged earlier and untouched since: left alone
    }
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
    if (apply_warm) apply_impulses(g, c, first, last, fric);
    st.merge(solve_cluster(g, c, first, last, law, settings, whole));
  };
  const std::size_t n = cl.count();
  SolveStats total;
  if (team.size() <= 1) {
    for (std::size_t q = 0; q < n; ++q) solve_one(q, total, nullptr);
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
      solve_one(q, one, &team);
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
      queued_contacts += static_cast<std::size_t>(cl.start[q + 1] - cl.start[q]);
    }
  // A few small clusters (dilute flows, late active-set rounds) are not worth waking the team.
  if (n_alone == 0 && queued_contacts < kSerialContacts) {
    for (const std::size_t q : queue) solve_one(q, total, nullptr);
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
        solve_one(queue[r], part[tt], nullptr);
        continue;
      }
      const auto t0 = clock::now();
      const std::int64_t before = part[tt].contact_updates;
      solve_one(queue[r], part[tt], nullptr);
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
                          const SolverSettings& settings, int threads, bool apply_warm, std::int32_t only_round) {
  WorkerTeam team(threads);
  return solve_clusters(g, c, cl, law, settings, team, apply_warm, only_round);
}

}  // namespace grancorr::sim

namespace grancorr::sim {

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      int threads) {
  WorkerTeam team(threads);
  return solve_step(g, c, cl, law, settings, team);
}

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      WorkerTeam& team) {
  const std::size_t n = c.size();
  // Round 0: impacting contacts and those with a warm start; the others start dormant with P = 0.
  std::vector<std::int32_t> order;
  order.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool live = c.gap[k] + law.dt * c.un_pre[k] <= 0.0 || c.pn[k] > 0.0;
    if (live) {
      c.round[k] = 0;
      order.push_back(static_cast<std::int32_t>(k));
    } else {
      c.pn[k] = c.pt[k] = 0.0;
    }
  }
  std::size_t n_live = order.size();
  for (std::size_t k = 0; k < n; ++k)
    if (c.round[k] < 0) order.push_back(static_cast<std::int32_t>(k));
  cluster_rows(g.size(), c, order, n_live, cl);
  c.permute(order);
  SolveStats total = solve_clusters(g, c, cl, law, settings, team, true, -1);
  for (std::int32_t round = 1; n_live < n; ++round) {
    order.clear();
    for (std::size_t k = 0; k < n_live; ++k) order.push_back(static_cast<std::int32_t>(k));
    for (std::size_t k = n_live; k < n; ++k) {
      if (normal_velocity(g, c, k, law.shear_rate) < c.target_n[k]) {
        c.round[k] = round;
        order.push_back(static_cast<std::int32_t>(k));
      }
    }
    if (order.size() == n_live) break;  // no dormant contact violated: done
    const std::size_t grown = order.size();
    for (std::size_t k = n_live; k < n; ++k)
      if (c.round[k] < 0) order.push_back(static_cast<std::int32_t>(k));
    n_live = grown;
    cluster_rows(g.size(), c, order, n_live, cl);
    c.permute(order);
    total.merge(solve_clusters(g, c, cl, law, settings, team, false, round));
    total.rounds = round;
  }
  // The clusters cover the live contacts; dormant ones (P = 0) are appended as their own ranges so
  // that cl still spans every contact for the observers.
  for (std::size_t k = n_live; k < n; ++k) cl.start.push_back(static_cast<std::int32_t>(k + 1));
  return total;
}

}  // namespace grancorr::sim
