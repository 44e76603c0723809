// The invariant checks behind the solver's GRANCORR_ASSERTs (sim/src/invariants.hpp and the
// valid_… functions of sim/src/solve): a valid structure passes, a deliberately broken one
// fails, called directly (the assertions themselves run inside the other tests in debug and
// sanitize builds, where a failure aborts).
#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "grancorr/sim/stepper.hpp"
#include "grancorr/support/assert.hpp"
#include "invariants.hpp"
#include "sim_test_util.hpp"
#include "solve/active_set.hpp"
#include "solve/clusters.hpp"
#include "solve/packed_cluster.hpp"
#include "solve/solve_step.hpp"

using namespace grancorr::sim;
using Ints = std::vector<std::int32_t>;

using test::dormant_contacts;

TEST_CASE("GRANCORR_ASSERT checks in debug and sanitize builds, not in release", "[sim][invariants]") {
#if !defined(NDEBUG) || defined(__SANITIZE_ADDRESS__)
  CHECK(grancorr::support::asserts_enabled);
#else
  CHECK_FALSE(grancorr::support::asserts_enabled);
#endif
}

TEST_CASE("valid_offsets: CSR offsets from 0, non-decreasing, ending at the row count", "[sim][invariants]") {
  CHECK(valid_offsets(Ints{0, 2, 2, 5}, 5));
  CHECK(valid_offsets(Ints{0}, 0));
  const std::size_t parts[] = {0, 0, 3, 7};
  CHECK(valid_offsets(parts, 7));
  CHECK_FALSE(valid_offsets(Ints{}, 0));            // no offsets at all
  CHECK_FALSE(valid_offsets(Ints{1, 2, 5}, 5));     // not from 0
  CHECK_FALSE(valid_offsets(Ints{0, 3, 2, 5}, 5));  // decreasing
  CHECK_FALSE(valid_offsets(Ints{0, 2, 4}, 5));     // short of the rows
}

TEST_CASE("valid_permutation, valid_inverse, valid_same_rows", "[sim][invariants]") {
  CHECK(valid_permutation(Ints{2, 0, 1}));
  CHECK(valid_permutation(Ints{}));
  CHECK_FALSE(valid_permutation(Ints{0, 0, 1}));  // a repeat
  CHECK_FALSE(valid_permutation(Ints{0, 3, 1}));  // out of range
  CHECK_FALSE(valid_permutation(Ints{0, -1, 1}));
  CHECK(valid_inverse(Ints{2, 0, 1}, Ints{1, 2, 0}));
  CHECK_FALSE(valid_inverse(Ints{2, 0, 1}, Ints{2, 0, 1}));
  CHECK(valid_same_rows(Ints{4, 1, 7}, Ints{7, 4, 1}, 8));
  CHECK_FALSE(valid_same_rows(Ints{4, 1, 7}, Ints{7, 4, 2}, 8));  // another row
  CHECK_FALSE(valid_same_rows(Ints{4, 4}, Ints{4, 4}, 8));        // a row twice
}

TEST_CASE("valid_clusters: ranges sharing no grain, dormant rows alone", "[sim][invariants]") {
  // 0-1-2 chain, 3-4 pair.
  Contacts c = dormant_contacts({{0, 1}, {1, 2}, {3, 4}});
  CHECK(valid_clusters(5, c, Ints{0, 2, 3}, true));
  CHECK_FALSE(valid_clusters(5, c, Ints{0, 1, 3}, true));  // the chain cut in two: grain 1 in both
  CHECK_FALSE(valid_clusters(5, c, Ints{0, 3, 2}, true));  // not offsets
  // group_clusters' result is valid.
  Clusters cl;
  group_clusters(5, c, cl);
  CHECK(valid_clusters(5, c, cl.start, true));
  // Live clusters and dormant singletons: the chain live, the pair dormant.
  c.round = {0, 0, -1};
  CHECK(valid_clusters(5, c, Ints{0, 2, 3}, false));
  CHECK_FALSE(valid_clusters(5, c, Ints{0, 1, 2, 3}, false));  // the live chain split
  c.round = {0, -1, -1};
  CHECK_FALSE(valid_clusters(5, c, Ints{0, 2, 3}, false));  // a dormant row inside a live range
  Contacts d = dormant_contacts({{0, 1}, {3, 4}, {5, 6}});
  CHECK_FALSE(valid_clusters(7, d, Ints{0, 1, 3}, false));  // two dormant rows in one range
}

TEST_CASE("ActiveSet::valid: identities, free rows, marks", "[sim][invariants]") {
  Contacts c = dormant_contacts({{0, 1}, {1, 2}, {3, 4}, {5, 6}});
  Grains g;
  g.resize_from_diameters(std::vector<double>(7, 1.0));
  ActiveSetWork w;
  {
    const ActiveSet set(g, c, w);
    CHECK(set.valid());  // every row free and dormant, identities = rows
  }
  {
    const ActiveSet set(g, c, w);
    c.round[2] = 0;  // a live row among the free rows
    CHECK_FALSE(set.valid());
    c.round[2] = -1;
  }
  {
    const ActiveSet set(g, c, w);
    w.row_mark[1] = w.stamp_base;  // a mark that a new stamp could equal
    CHECK_FALSE(set.valid());
    w.row_mark[1] = -1;
  }
  {
    const ActiveSet set(g, c, w);
    w.row_of_id[0] = 1;  // identities no longer inverse
    CHECK_FALSE(set.valid());
  }
}

TEST_CASE("valid_unnumbered: the packed scratch's marks between solves", "[sim][invariants]") {
  Contacts c = dormant_contacts({{0, 1}, {1, 2}});
  PackedCluster p;
  p.local_of.assign(3, -1);
  CHECK(valid_unnumbered(p, c, 0, 2));
  p.local_of[2] = 0;  // left numbered by a solve
  CHECK_FALSE(valid_unnumbered(p, c, 0, 2));
  CHECK(valid_unnumbered(p, c, 0, 1));
}

TEST_CASE("a dense step's solve leaves valid clusters (the assertions run inside)", "[sim][invariants]") {
  INFO("GRANCORR_ASSERT checks in this build: " << grancorr::support::asserts_enabled);
  Scene s = test::flow(test::sanitized ? 400 : 1000, 0.82, GENERATE(0.0, 0.3), 3);
  s.solver.max_iterations = 400;
  Simulation sim(s);
  sim.run(test::sanitized ? 3 : 10);
  sim.step();
  const Contacts& c = sim.contacts();
  const Clusters& cl = sim.clusters();
  CHECK(valid_offsets(cl.start, c.size()));
  CHECK(valid_clusters(sim.grains().size(), c, cl.start, false));
  CHECK(sim.observables().largest_cluster >= kNetworkContacts);  // a network: the rounds' paths ran
}
