#include "solve/clusters.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"
#include "solve/contact_rows.hpp"
#include "solve/union_find.hpp"

namespace grancorr::sim {

namespace {
// The grouping of group_clusters on a virtual arrangement: row q is the contact rows[q]. Rewrites
// rows[0, count) so that each cluster is contiguous (clusters in the order of their first row,
// rows in their order within a cluster), so that the caller permutes the contacts only once.
void cluster_rows(std::size_t n_grains, const Contacts& c, std::vector<std::int32_t>& rows, std::size_t count,
                  std::vector<std::int32_t>& start) {
  const std::size_t k = count;
  std::vector<std::int32_t> parent(n_grains);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t q = 0; q < k; ++q) {
    const auto r = static_cast<std::size_t>(rows[q]);
    unite(parent, c.i[r], c.j[r]);
  }
  // Number the clusters in the order of their first contact, then a stable counting sort.
  std::vector<std::int32_t> id_of_root(n_grains, -1), label(k);
  std::int32_t n_clusters = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::int32_t r = find_root(parent, c.i[static_cast<std::size_t>(rows[q])]);
    if (id_of_root[r] < 0) id_of_root[r] = n_clusters++;
    label[q] = id_of_root[r];
  }
  start.assign(static_cast<std::size_t>(n_clusters) + 1, 0);
  for (std::size_t q = 0; q < k; ++q) ++start[static_cast<std::size_t>(label[q]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1), grouped(k);
  for (std::size_t q = 0; q < k; ++q) grouped[static_cast<std::size_t>(fill[label[q]]++)] = rows[q];
  std::copy(grouped.begin(), grouped.end(), rows.begin());
}
}  // namespace

void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out) {
  std::vector<std::int32_t> rows(count);
  std::iota(rows.begin(), rows.end(), 0);
  cluster_rows(n_grains, c, rows, count, out.start);
  permute_rows(c, rows);
  GRANCORR_ASSERT(valid_offsets(out.start, count), "the clusters' offsets tile the grouped rows");
  GRANCORR_ASSERT(valid_clusters(n_grains, c, out.start, true), "the clusters share no grain");
}

bool valid_clusters(std::size_t n_grains, const Contacts& c, const std::vector<std::int32_t>& start, bool all_live) {
  if (start.empty() || !valid_offsets(start, static_cast<std::size_t>(start.back())) ||
      static_cast<std::size_t>(start.back()) > c.size())
    return false;
  std::vector<std::int32_t> owner(n_grains, -1);
  for (std::size_t q = 0; q + 1 < start.size(); ++q) {
    const auto first = static_cast<std::size_t>(start[q]), last = static_cast<std::size_t>(start[q + 1]);
    if (first == last) continue;
    const bool live = all_live || c.round[first] >= 0;
    if (!live) {
      if (last - first != 1) return false;  // a dormant row is a range of its own
      continue;
    }
    for (std::size_t k = first; k < last; ++k) {
      if (!all_live && c.round[k] < 0) return false;
      for (const std::int32_t gi : {c.i[k], c.j[k]}) {
        if (gi < 0 || static_cast<std::size_t>(gi) >= n_grains) return false;
        std::int32_t& o = owner[static_cast<std::size_t>(gi)];
        if (o >= 0 && o != static_cast<std::int32_t>(q)) return false;
        o = static_cast<std::int32_t>(q);
      }
    }
  }
  return true;
}

}  // namespace grancorr::sim
