#include <catch2/catch.hpp>
#include <algorithm>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <type_traits>
#include <vector>

#include "grancorr/sim/observables.hpp"
#include "grancorr/sim/stepper.hpp"
#include "sim_test_util.hpp"
#include "solve/cluster_solves.hpp"
#include "solve/clusters.hpp"
#include "solve/contact_law.hpp"
#include "solve/contact_rows.hpp"
#include "solve/solve_step.hpp"

using namespace grancorr::sim;

TEST_CASE("clusters are the connected components, contiguous, sharing no grain", "[sim][clusters]") {
  // A hand-made graph: 0-1-2 chain, 3-4 pair, 5-6 and 6-7 joined late, 8 alone.
  Contacts c = test::dormant_contacts({{0, 1}, {3, 4}, {5, 6}, {1, 2}, {6, 7}});
  Clusters cl;
  group_clusters(9, c, cl);
  REQUIRE(cl.count() == 3);
  CHECK(cl.start == std::vector<std::int32_t>{0, 2, 3, 5});
  // Cluster order: by first contact; inside a cluster, original order; every column permuted.
  CHECK(c.slot == std::vector<std::int32_t>{0, 3, 1, 2, 4});
  CHECK(c.pn == std::vector<double>{0, 3, 1, 2, 4});
  CHECK(c.i == std::vector<std::int32_t>{0, 1, 3, 5, 6});
}

TEST_CASE("clusters of a dense flow share no grain and are each connected; the law holds on every candidate",
          "[sim][clusters]") {
  // ν = 0.78: clusters and isolated pairs; ν = 0.82: a network, so that near contacts join the
  // first round (solve/solve_step.hpp).
  const double nu = GENERATE(0.78, 0.82);
  INFO("nu = " << nu);
  // 400 under the sanitizers: at 200 grains the flow at 0.82 may form no first-round cluster of
  // kNetworkContacts contacts (it did not with the initial states of the packing since 19 Dec).
  Scene s = test::flow(test::sanitized ? 400 : 600, nu, 0.0, 5);
  s.time_step = 2e-3;  // the former default: the cluster sizes these checks need grow with dt
  s.solver.tolerance = 1e-8;
  Simulation sim(s);
  sim.run(20);
  sim.free_flight();
  sim.detect();
  std::map<std::int32_t, bool> warm;  // slot → carried a warm-start impulse
  for (std::size_t k = 0; k < sim.contacts().size(); ++k) warm[sim.contacts().slot[k]] = sim.contacts().pn[k] > 0.0;
  sim.solve();
  const Contacts& c = sim.contacts();
  std::size_t near_joined = 0;  // first-round contacts neither impacting nor warm: the network rule
  for (std::size_t k = 0; k < c.size(); ++k)
    near_joined += c.round[k] == 0 && !warm[c.slot[k]] && c.gap[k] + sim.law().dt * c.un_pre[k] > 0.0;
  if (nu > 0.8) CHECK(near_joined > 0);
  const Clusters& cl = sim.clusters();
  std::vector<int> owner(sim.grains().size(), -1);
  std::size_t pairs = 0, live_clusters = 0, impulse_scale_n = 0;
  double impulse_scale = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.pn[k] > 0) {
      impulse_scale += c.pn[k];
      ++impulse_scale_n;
    }
  impulse_scale /= static_cast<double>(impulse_scale_n);
  for (std::size_t q = 0; q < cl.count(); ++q) {
    const auto first = static_cast<std::size_t>(cl.start[q]), last = static_cast<std::size_t>(cl.start[q + 1]);
    if (c.round[first] < 0) {
      REQUIRE(last - first == 1);  // dormant contacts are listed alone
      continue;
    }
    ++live_clusters;
    // Connected: grow from the first contact's grains over the cluster's contacts.
    std::set<int> reach{c.i[first]};
    for (bool grew = true; grew;) {
      grew = false;
      for (std::size_t k = first; k < last; ++k) {
        if (reach.count(c.i[k]) != reach.count(c.j[k])) {
          reach.insert(c.i[k]);
          reach.insert(c.j[k]);
          grew = true;
        }
      }
    }
    for (std::size_t k = first; k < last; ++k) {
      CHECK(reach.count(c.i[k]) == 1);
      CHECK(c.round[k] >= 0);
      for (const int a : {c.i[k], c.j[k]}) {
        if (owner[static_cast<std::size_t>(a)] < 0) owner[static_cast<std::size_t>(a)] = static_cast<int>(q);
        CHECK(owner[static_cast<std::size_t>(a)] == static_cast<int>(q));
      }
    }
    pairs += last - first == 1;
  }
  if (nu < 0.8) {  // with the network rule at 0.82 the near contacts link every cluster into one
    CHECK(live_clusters > 1);
    CHECK(pairs > 0);  // isolated pairs exist and take the closed-form path
  } else {
    CHECK(live_clusters >= 1);
  }
  // Signorini on every candidate, dormant ones included: u_n ≥ τ_n, P_n ≥ 0, P_n (u_n − τ_n) = 0,
  // to the solver tolerance (1e-8 of the mean impulse, in velocity units via W_nn).
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double un = normal_velocity(sim.grains(), c, k, s.shear_rate);
    const double slack = 1e-6 * impulse_scale * c.wnn[k];
    CHECK(c.pn[k] >= 0.0);
    CHECK(un >= c.target_n[k] - slack);
    if (c.pn[k] > 1e-6 * impulse_scale) CHECK(un == Approx(c.target_n[k]).margin(slack));
  }
}

namespace {
// Today's algorithm before the incremental rounds, as the reference: every round regroups all
// live contacts (stable by current position, the joined ones after) and permutes every row. The
// network rule of solve_step (solve/solve_step.hpp) is a join before the first solve. `extended` tells
// whether it applied.
SolveStats full_regroup_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law,
                             const SolverSettings& settings, grancorr::support::WorkerTeam& team, double live_gap,
                             bool& extended) {
  const std::size_t n = c.size();
  ThreadScratch scratch;
  std::vector<std::int32_t> order;
  for (std::size_t k = 0; k < n; ++k) {
    if (c.gap[k] + law.dt * c.un_pre[k] <= 0.0 || c.pn[k] > 0.0) {
      c.round[k] = 0;
      order.push_back(static_cast<std::int32_t>(k));
    } else {
      c.pn[k] = c.pt[k] = 0.0;
    }
  }
  std::size_t n_live = order.size();
  for (std::size_t k = 0; k < n; ++k)
    if (c.round[k] < 0) order.push_back(static_cast<std::int32_t>(k));
  permute_rows(c, order);
  group_clusters(g.size(), c, n_live, cl);
  // One join: the dormant rows [n_live, n) that `joins` selects go after the live ones (their
  // round set), the other dormant rows after them, and all live rows are regrouped. False if
  // none joined.
  auto join = [&](std::int32_t round, auto joins) {
    order.clear();
    for (std::size_t k = 0; k < n_live; ++k) order.push_back(static_cast<std::int32_t>(k));
    for (std::size_t k = n_live; k < n; ++k)
      if (joins(k)) {
        c.round[k] = round;
        order.push_back(static_cast<std::int32_t>(k));
      }
    if (order.size() == n_live) return false;
    const std::size_t grown = order.size();
    for (std::size_t k = n_live; k < n; ++k)
      if (c.round[k] < 0) order.push_back(static_cast<std::int32_t>(k));
    n_live = grown;
    permute_rows(c, order);
    group_clusters(g.size(), c, n_live, cl);
    return true;
  };
  std::int32_t largest = 0;
  for (std::size_t q = 0; q < cl.count(); ++q) largest = std::max(largest, cl.start[q + 1] - cl.start[q]);
  extended = live_gap > 0.0 && n_live < n && largest >= kNetworkContacts;
  if (extended) join(0, [&](std::size_t k) { return c.gap[k] + law.dt * c.un_pre[k] <= live_gap; });
  SolveStats total = solve_clusters(g, c, cl, law, settings, team, scratch, true, -1);
  for (std::int32_t round = 1; n_live < n; ++round) {
    if (!join(round, [&](std::size_t k) { return normal_velocity(g, c, k, law.shear_rate) < c.target_n[k]; })) break;
    total.merge(solve_clusters(g, c, cl, law, settings, team, scratch, false, round));
    total.rounds = round;
  }
  for (std::size_t k = n_live; k < n; ++k) cl.start.push_back(static_cast<std::int32_t>(k + 1));
  return total;
}

// The live clusters as sequences of contact identities (slots) in row order, sorted.
std::vector<std::vector<std::int32_t>> live_clusters(const Contacts& c, const Clusters& cl) {
  std::vector<std::vector<std::int32_t>> out;
  for (std::size_t q = 0; q < cl.count(); ++q) {
    if (c.round[static_cast<std::size_t>(cl.start[q])] < 0) continue;
    out.emplace_back();
    for (auto k = cl.start[q]; k < cl.start[q + 1]; ++k) out.back().push_back(c.slot[static_cast<std::size_t>(k)]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The contacts in slot order (slots are unique): the same rows whatever the layout.
Contacts by_slot(const Contacts& c) {
  std::vector<std::int32_t> order(c.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return c.slot[static_cast<std::size_t>(a)] < c.slot[static_cast<std::size_t>(b)];
  });
  Contacts s = c;
  permute_rows(s, order);
  return s;
}

// Every column equal, row by row, once both are in slot order (for_each_column: a column added
// later is compared too).
void check_same_contacts(Contacts a, Contacts b) {
  a = by_slot(a);
  b = by_slot(b);
  std::vector<std::vector<std::int32_t>*> ia, ib;
  std::vector<std::vector<double>*> da, db;
  auto collect = [](auto& ints, auto& reals) {
    return [&](auto& v) {
      if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>)
        reals.push_back(&v);
      else
        ints.push_back(&v);
    };
  };
  a.for_each_column(collect(ia, da));
  b.for_each_column(collect(ib, db));
  for (std::size_t k = 0; k < ia.size(); ++k) CHECK(*ia[k] == *ib[k]);
  for (std::size_t k = 0; k < da.size(); ++k) CHECK(*da[k] == *db[k]);
}

// Independent union–find over the live contacts' grains: each range of cl holding a live contact
// must be exactly one component (all of its contacts), every other range a single dormant row,
// and the ranges must tile the rows.
void check_components(std::size_t n_grains, const Contacts& c, const Clusters& cl) {
  std::vector<std::size_t> parent(n_grains);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto root = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a];
    return a;
  };
  std::size_t live = 0;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.round[k] >= 0) {
      ++live;
      parent[root(static_cast<std::size_t>(c.i[k]))] = root(static_cast<std::size_t>(c.j[k]));
    }
  REQUIRE(!cl.start.empty());
  CHECK(cl.start.front() == 0);
  CHECK(static_cast<std::size_t>(cl.start.back()) == c.size());
  std::map<std::size_t, std::size_t> contacts_of_root, ranges_of_root;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.round[k] >= 0) ++contacts_of_root[root(static_cast<std::size_t>(c.i[k]))];
  std::size_t in_ranges = 0, dormant_not_alone = 0;
  for (std::size_t q = 0; q < cl.count(); ++q) {
    const auto first = static_cast<std::size_t>(cl.start[q]), last = static_cast<std::size_t>(cl.start[q + 1]);
    REQUIRE(first < last);
    if (c.round[first] < 0) {
      dormant_not_alone += last - first != 1;
      continue;
    }
    const std::size_t r = root(static_cast<std::size_t>(c.i[first]));
    std::size_t outside = 0;
    for (std::size_t k = first; k < last; ++k) outside += c.round[k] < 0 || root(static_cast<std::size_t>(c.i[k])) != r;
    CHECK(outside == 0);
    CHECK(last - first == contacts_of_root[r]);  // the whole component, nothing else
    ++ranges_of_root[r];
    in_ranges += last - first;
  }
  CHECK(dormant_not_alone == 0);
  CHECK(in_ranges == live);
  std::size_t split = 0;
  for (const auto& [r, count] : ranges_of_root) split += count != 1;
  CHECK(split == 0);
  CHECK(ranges_of_root.size() == contacts_of_root.size());
}
}  // namespace

TEST_CASE("incremental active-set rounds equal a full regrouping every round, bit for bit", "[sim][clusters]") {
  // Dense flows (several rounds per step, clusters merging into the giant one), frictionless and
  // frictional. Each step's pre-solve state is solved by the reference and by solve_step on 1 and
  // 2 threads, with the incremental rounds and with the full-regrouping fallback forced, each
  // variant keeping its Clusters (and scratch) across the steps as a run does; all must agree
  // exactly. The flow itself goes on with the simulation's own solve (2 threads).
  const double nu = GENERATE(0.8, 0.83);
  const double mu = GENERATE(0.0, 0.3);
  // 0: without the network rule (solve/solve_step.hpp); 0.5: the stepper's near distance.
  const double live_alert = GENERATE(0.0, 0.5);
  INFO("nu = " << nu << ", mu = " << mu << ", live gap " << live_alert << " x alert");
  // Frictional dense solves are slow: fewer grains.
  Scene s = test::flow(test::sanitized ? 300 : (mu > 0.0 ? 600 : 1000), nu, mu, 17);
  // The figures' tolerance, and a lower sweep cap: near jamming frictional clusters reach it (a
  // capped solve must agree too), and 2000 sweeps per step make this test slow.
  s.solver.tolerance = 1e-4;
  s.solver.max_iterations = 400;
  s.threads = 2;
  s.time_step = 2e-3;  // the former default: the rounds and clusters these checks need grow with dt
  Simulation sim(s);
  sim.run(test::sanitized ? 3 : 15);
  struct Variant {
    int threads;
    bool forced;
    Clusters cl;
    StepSolveWork work;
    std::unique_ptr<grancorr::support::WorkerTeam> team;
  };
  std::vector<Variant> variants;
  for (const int threads : {1, 2})
    for (const bool forced : {false, true})
      variants.push_back(
          {threads, forced, Clusters{}, StepSolveWork{}, std::make_unique<grancorr::support::WorkerTeam>(threads)});
  grancorr::support::WorkerTeam team(1);
  std::int64_t most_rounds = 0;
  int extended_steps = 0;
  // 4 under the sanitizers: 2 steps of the 300-grain flow at 0.83 had at most 2 rounds (after the
  // packing change of 19 Dec), so the rounds' path was not exercised there.
  const int steps = test::sanitized ? 4 : 6;
  for (int step = 0; step < steps; ++step) {
    sim.free_flight();
    sim.detect();
    Grains g = sim.grains();
    Contacts c = sim.contacts();
    Clusters cl;
    const double live_gap = live_alert * sim.alert();
    bool extended = false;
    const SolveStats ref = full_regroup_step(g, c, cl, sim.law(), sim.scene().solver, team, live_gap, extended);
    most_rounds = std::max(most_rounds, ref.rounds);
    extended_steps += extended;
    const Observables b = observe(g, sim.box(), by_slot(c), sim.law().dt, 0.0);
    std::vector<double> fb;
    grain_forces(g, c, sim.law().dt, fb);
    for (auto& v : variants) {
      INFO("step " << step << ", threads " << v.threads << ", full regrouping forced: " << v.forced);
      Grains gv = sim.grains();
      Contacts cv = sim.contacts();
      v.work.active.always_regroup = v.forced;
      const SolveStats st = solve_step(gv, cv, v.cl, v.work, sim.law(), sim.scene().solver, *v.team, live_gap);
      CHECK(gv.cx == g.cx);
      CHECK(gv.cy == g.cy);
      CHECK(gv.omega == g.omega);
      check_same_contacts(cv, c);
      // Each cluster holds the same contacts in the same order as in the reference.
      CHECK(live_clusters(cv, v.cl) == live_clusters(c, cl));
      check_components(g.size(), cv, v.cl);
      test::check_same_solve_stats(st, ref);
      // Observables: sums over all contacts taken in one order (slots) for both, since only the
      // placement of whole clusters among the rows differs from the reference's.
      const Observables a = observe(gv, sim.box(), by_slot(cv), sim.law().dt, 0.0);
      for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) CHECK(a.stress[p][q] == b.stress[p][q]);
      CHECK(a.temperature == b.temperature);
      CHECK(a.kinetic_energy == b.kinetic_energy);
      CHECK(a.contact_count == b.contact_count);
      CHECK(a.coordination == b.coordination);
      CHECK(a.max_overlap == b.max_overlap);
      std::vector<double> fa;
      grain_forces(gv, cv, sim.law().dt, fa);
      CHECK(fa == fb);  // a grain's contacts are in one cluster, in the same order
    }
    sim.solve();
    sim.update();
    sim.wrap();
    sim.observe();
  }
  if (live_alert == 0.0) CHECK(most_rounds >= 3);  // real active-set rounds happened
  // The network rule was taken where the flow surely forms a first-round cluster of
  // kNetworkContacts contacts: at ν = 0.83. At ν = 0.8 with 300–1000 grains the largest first-round
  // cluster fluctuates around that size, and whether it crosses it in these 6 steps depends on
  // the initial state (after the packing change of 19 Dec: not for μ = 0 with seed 17, while
  // μ = 0.3 did); both paths are checked bit for bit above whichever is taken.
  else if (nu > 0.82)
    CHECK(extended_steps >= 1);
}
