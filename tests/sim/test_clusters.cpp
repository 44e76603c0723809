#include <catch2/catch.hpp>
#include <set>
#include <vector>

#include "grancorr/sim/clusters.hpp"
#include "grancorr/sim/stepper.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

TEST_CASE("clusters are the connected components, contiguous, sharing no grain", "[sim][clusters]") {
  // A hand-made graph: 0-1-2 chain, 3-4 pair, 5-6 and 6-7 joined late, 8 alone.
  Contacts c;
  const std::vector<std::pair<int, int>> edges{{0, 1}, {3, 4}, {5, 6}, {1, 2}, {6, 7}};
  for (std::size_t k = 0; k < edges.size(); ++k) {
    c.i.push_back(edges[k].first);
    c.j.push_back(edges[k].second);
    c.slot.push_back(static_cast<int>(k));
    c.round.push_back(-1);
    for (auto* v : {&c.nx, &c.ny, &c.dist, &c.gap, &c.dy, &c.un_pre, &c.ut_pre, &c.target_n, &c.target_t, &c.arm_i, &c.arm_j, &c.wnn,
                    &c.wtt, &c.pn, &c.pt})
      v->push_back(static_cast<double>(k));
  }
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
  Scene s;
  s.grains = test::sanitized ? 200 : 600;
  s.packing_fraction = 0.78;
  s.seed = 5;
  s.solver.tolerance = 1e-8;
  Simulation sim(s);
  sim.run(20);
  sim.free_flight();
  sim.detect();
  sim.solve();
  const Contacts& c = sim.contacts();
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
  CHECK(live_clusters > 1);
  CHECK(pairs > 0);  // isolated pairs exist and take the closed-form path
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
