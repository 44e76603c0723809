#pragma once
// solve_step's first-round grouping (solve/solve_step.cpp) in one labelling: what group_clusters
// gives on the live rows (row order), and with the network rule what a second group_clusters
// gives on those rows as grouped followed by the near rows (row order). That second grouping
// keeps each first-pass cluster's rows together and in their order (they are contiguous there),
// puts a merged cluster where its first constituent was and clusters of near rows only after all
// others, by their first near row. So the live rows are united once, the near rows into the same
// forest, and each row is written once, into scratch kept in the work struct. Why: the two
// groupings united and labelled the live rows twice, sorted and copied them twice, and allocated
// their arrays (sized by the grains and the rows) on every call: ~7 % of a step at 10⁴ grains,
// ν = 0.8.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"

namespace grancorr::sim {

// The first round's working memory, kept across steps: the near rows of the network rule, a
// union–find over the grains, a cluster id per root (−1 between calls), and per live row /
// first-pass cluster / near row their labels; group_start the result's cluster offsets.
struct FirstRoundWork {
  std::vector<std::int32_t> near, uf, id_of_root, live_label, pass_root, pass_size, pass_label, pass_first, near_label,
      final_root, grouped;
  std::vector<std::int32_t> group_start;
};

class FirstRound {
 public:
  // rows: the live rows (row order) on input; the rows grouped after finish().
  FirstRound(std::size_t n_grains, const Contacts& c, FirstRoundWork& w, std::vector<std::int32_t>& rows)
      : c_(c), w_(w), rows_(rows), G_(n_grains) {}

  // Unites the live rows and numbers their clusters by first row; returns the largest one's size.
  std::int32_t live_clusters();

  // With with_near, unites the near rows w.near into the forest; then writes the rows grouped
  // and w.group_start (the clusters' boundaries).
  void finish(bool with_near);

 private:
  void unite_row(std::int32_t row);

  const Contacts& c_;
  FirstRoundWork& w_;
  std::vector<std::int32_t>& rows_;
  std::size_t G_;
};

}  // namespace grancorr::sim
