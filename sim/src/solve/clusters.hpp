#pragma once
// Independent clusters of a step's contacts: connected components of the graph whose nodes are
// grains and whose edges are candidate contacts. Clusters share no grain, so each is solved on its
// own — an isolated pair in closed form (one exact local solve), a converged cluster is left alone
// while others iterate — and clusters can run on different threads with results that do not depend
// on the thread count or on scheduling.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"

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

// Whether start (offsets over rows [0, start.back())) are clusters that share no grain: every
// range holding a live row (round ≥ 0; every range when all_live) holds live rows only and no
// grain of another such range; with all_live false every other range is a single (dormant) row.
// (Connectedness is not checked: it costs a union–find per call; the tests check it.)
[[nodiscard]] bool valid_clusters(std::size_t n_grains, const Contacts& c, const std::vector<std::int32_t>& start,
                                  bool all_live);

}  // namespace grancorr::sim
