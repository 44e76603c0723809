#pragma once
// Union–find over int32 nodes (parent[a] = a for a root), written once for the clusterings of
// the solver (solve/clusters.cpp, solve/first_round.cpp, solve/active_set.cpp). The smaller root
// wins a union, so the forest (hence every labelling made from it) depends only on the order of
// the unions, never on memory or threads.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grancorr::sim {

// a's root, halving the path on the way.
inline std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[static_cast<std::size_t>(a)] != a) {
    parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
    a = parent[static_cast<std::size_t>(a)];
  }
  return a;
}

// Joins the trees of roots ra and rb (the smaller one becomes the root).
inline void unite_roots(std::vector<std::int32_t>& parent, std::int32_t ra, std::int32_t rb) {
  if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
}

// Joins the trees of a and b.
inline void unite(std::vector<std::int32_t>& parent, std::int32_t a, std::int32_t b) {
  const std::int32_t ra = find_root(parent, a), rb = find_root(parent, b);
  unite_roots(parent, ra, rb);
}

}  // namespace grancorr::sim
