#include "solve/first_round.hpp"

#include <algorithm>
#include <numeric>

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"
#include "solve/union_find.hpp"

namespace grancorr::sim {

namespace {
std::size_t u(std::int32_t k) { return static_cast<std::size_t>(k); }
}  // namespace

void FirstRound::unite_row(std::int32_t row) { unite(w_.uf, c_.i[u(row)], c_.j[u(row)]); }

std::int32_t FirstRound::live_clusters() {
  auto& uf = w_.uf;
  uf.resize(G_);
  std::iota(uf.begin(), uf.end(), 0);
  if (w_.id_of_root.size() < G_) w_.id_of_root.assign(G_, -1);  // −1 between calls
  const auto& live = rows_;
  for (const std::int32_t row : live) unite_row(row);
  auto& label = w_.live_label;
  label.resize(live.size());
  w_.pass_root.clear();
  w_.pass_size.clear();
  for (std::size_t q = 0; q < live.size(); ++q) {
    const std::int32_t r = find_root(uf, c_.i[u(live[q])]);
    std::int32_t id = w_.id_of_root[u(r)];
    if (id < 0) {
      id = static_cast<std::int32_t>(w_.pass_root.size());
      w_.id_of_root[u(r)] = id;
      w_.pass_root.push_back(r);
      w_.pass_size.push_back(0);
    }
    label[q] = id;
    ++w_.pass_size[u(id)];
  }
  for (const std::int32_t r : w_.pass_root) w_.id_of_root[u(r)] = -1;
  std::int32_t largest = 0;
  for (const std::int32_t size : w_.pass_size) largest = std::max(largest, size);
  return largest;
}

void FirstRound::finish(bool with_near) {
  auto& uf = w_.uf;
  auto& start = w_.group_start;
  auto& roots = w_.final_root;
  start.assign(1, 0);
  roots.clear();
  auto cluster_of_root = [&](std::int32_t r) {
    std::int32_t id = w_.id_of_root[u(r)];
    if (id < 0) {
      id = static_cast<std::int32_t>(roots.size());
      w_.id_of_root[u(r)] = id;
      roots.push_back(r);
      start.push_back(0);
    }
    return id;
  };
  const auto& near = w_.near;
  if (with_near)
    for (const std::int32_t row : near) unite_row(row);
  const std::size_t n_pass = w_.pass_root.size();
  auto& pass_label = w_.pass_label;
  pass_label.resize(n_pass);
  for (std::size_t t = 0; t < n_pass; ++t) {  // the first-pass clusters in order: a merged one at its first
    pass_label[t] = cluster_of_root(find_root(uf, w_.pass_root[t]));
    start[u(pass_label[t]) + 1] += w_.pass_size[t];
  }
  auto& near_label = w_.near_label;
  near_label.resize(with_near ? near.size() : 0);
  for (std::size_t q = 0; q < near_label.size(); ++q) {
    near_label[q] = cluster_of_root(find_root(uf, c_.i[u(near[q])]));
    ++start[u(near_label[q]) + 1];
  }
  for (const std::int32_t r : roots) w_.id_of_root[u(r)] = -1;
  std::partial_sum(start.begin(), start.end(), start.begin());
  // Each first-pass cluster's first row within its cluster, constituents in order; the near
  // rows then follow the constituents (roots becomes the fill of each cluster).
  auto& fill = roots;
  fill.assign(start.begin(), start.end() - 1);
  auto& pass_first = w_.pass_first;
  pass_first.resize(n_pass);
  for (std::size_t t = 0; t < n_pass; ++t) {
    pass_first[t] = fill[u(pass_label[t])];
    fill[u(pass_label[t])] += w_.pass_size[t];
  }
  const auto& live = rows_;
  auto& out = w_.grouped;
  out.resize(live.size() + near_label.size());
  for (std::size_t q = 0; q < live.size(); ++q) out[u(pass_first[u(w_.live_label[q])]++)] = live[q];
  for (std::size_t q = 0; q < near_label.size(); ++q) out[u(fill[u(near_label[q])]++)] = near[q];
  rows_.swap(out);
  GRANCORR_ASSERT(valid_offsets(start, rows_.size()), "the first round's cluster offsets tile its rows");
}

}  // namespace grancorr::sim
