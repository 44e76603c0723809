#pragma once
// The solver's figures of one step (reported in the Observables): maxima and integer sums over
// the clusters, so that they do not depend on the order in which clusters are solved.
#include <algorithm>
#include <cstdint>

namespace grancorr::sim {

struct SolveStats {
  std::int64_t iterations = 0;       // largest sweep count over the clusters of the step
  std::int64_t contact_updates = 0;  // local solves performed (all clusters)
  std::int64_t capped_clusters = 0;  // clusters that hit max_iterations
  double residual = 0.0;             // largest final residual over clusters (relative to P̄)
  double overlap = 0.0;              // largest predicted end-of-step overlap −(g + dt u_n) left (length)
  std::int64_t rounds = 0;           // active-set rounds of the step (solve/solve_step.hpp)
  std::int64_t largest_cluster = 0;  // contacts in the largest cluster
  void merge(const SolveStats& o) noexcept {
    iterations = std::max(iterations, o.iterations);
    contact_updates += o.contact_updates;
    capped_clusters += o.capped_clusters;
    residual = std::max(residual, o.residual);
    overlap = std::max(overlap, o.overlap);
    rounds = std::max(rounds, o.rounds);
    largest_cluster = std::max(largest_cluster, o.largest_cluster);
  }
};

}  // namespace grancorr::sim
