#include "grancorr/sim/clusters.hpp"

#include <atomic>
#include <numeric>
#include <thread>

namespace grancorr::sim {

namespace {
std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}
}  // namespace

void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out) {
  const std::size_t k = count;
  std::vector<std::int32_t> parent(n_grains);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t q = 0; q < k; ++q) {
    const std::int32_t ra = find_root(parent, c.i[q]), rb = find_root(parent, c.j[q]);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);  // smaller index wins: deterministic
  }
  // Number the clusters in the order of their first contact, then a stable counting sort.
  std::vector<std::int32_t> id_of_root(n_grains, -1), label(k);
  std::int32_t n_clusters = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::int32_t r = find_root(parent, c.i[q]);
    if (id_of_root[r] < 0) id_of_root[r] = n_clusters++;
    label[q] = id_of_root[r];
  }
  out.start.assign(static_cast<std::size_t>(n_clusters) + 1, 0);
  for (std::size_t q = 0; q < k; ++q) ++out.start[static_cast<std::size_t>(label[q]) + 1];
  std::partial_sum(out.start.begin(), out.start.end(), out.start.begin());
  std::vector<std::int32_t> fill(out.start.begin(), out.start.end() - 1), order(k);
  for (std::size_t q = 0; q < k; ++q) order[static_cast<std::size_t>(fill[label[q]]++)] = static_cast<std::int32_t>(q);
  c.permute(order);
}

SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, int threads, bool apply_warm, std::int32_t only_round) {
  const bool fric = law.frictional();
  auto solve_one = [&](std::size_t q, SolveStats& st) {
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
      LocalImpulse p{};
      if (fric) {
        const double ut = tangential_velocity(g, c, k, law.shear_rate);
        p = local_solve_coulomb(un, ut, c.target_n[k], c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction);
      } else {
        p = local_solve_normal(un, c.target_n[k], c.wnn[k]);
      }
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
    st.merge(solve_cluster(g, c, first, last, law, settings));
  };
  const std::size_t n = cl.count();
  SolveStats total;
  if (threads <= 1 || n < 2) {
    for (std::size_t q = 0; q < n; ++q) solve_one(q, total);
    return total;
  }
  // Clusters are independent, so dynamic scheduling cannot change any result; the statistics
  // are maxima and integer sums, which do not depend on the order either.
  std::atomic<std::size_t> next{0};
  std::vector<SolveStats> part(static_cast<std::size_t>(threads));
  auto work = [&](std::size_t t) {
    for (std::size_t q = next.fetch_add(1); q < n; q = next.fetch_add(1)) solve_one(q, part[t]);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, static_cast<std::size_t>(t));
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& p : part) total.merge(p);
  return total;
}

}  // namespace grancorr::sim

namespace grancorr::sim {

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      int threads) {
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
  c.permute(order);
  group_clusters(g.size(), c, n_live, cl);
  SolveStats total = solve_clusters(g, c, cl, law, settings, threads, true, -1);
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
    c.permute(order);
    n_live = grown;
    group_clusters(g.size(), c, n_live, cl);
    total.merge(solve_clusters(g, c, cl, law, settings, threads, false, round));
    total.rounds = round;
  }
  // The clusters cover the live contacts; dormant ones (P = 0) are appended as their own ranges so
  // that cl still spans every contact for the observers.
  for (std::size_t k = n_live; k < n; ++k) cl.start.push_back(static_cast<std::int32_t>(k + 1));
  return total;
}

}  // namespace grancorr::sim
