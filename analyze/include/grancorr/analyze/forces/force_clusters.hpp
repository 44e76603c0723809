#pragma once
// Force networks and coordination from the contact graph of each frame.
//
// Clusters are the connected components of the graph whose vertices are grains and whose edges
// are the contacts active during the step (the "clusters of simultaneously contacting grains" of
// the seed paper). Connectivity is topological (contacts name grain pairs); geometry enters only
// through the radius of gyration, for which the cluster is unwrapped across the periodic
// Lees–Edwards boundaries by walking a breadth-first spanning tree and adding, along each tree
// edge, the minimum image of the contact separation (LeesEdwardsBox::minimum_image). An edge
// outside the tree whose minimum image disagrees with the unwrapped positions (by a lattice
// vector) means the cluster winds around the periodic cell: it percolates, and has no finite
// radius of gyration (flagged `wraps`, R_g = NaN, left out of the R_g averages).
//
// Coordination: z = 2K / (number of grains with at least one contact), and the distribution of
// contacts per grain.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "grancorr/support/block_statistics.hpp"
#include "grancorr/formats/lees_edwards.hpp"

namespace grancorr::analyze {

struct Cluster {
  std::size_t size = 0;       // grains
  std::size_t contacts = 0;   // edges (contacts) inside
  double rg = 0.0;            // radius of gyration of the unwrapped centres (NaN if wraps)
  double cx = 0.0, cy = 0.0;  // centre of the unwrapped cluster (not wrapped back into the cell)
  bool wraps = false;         // winds around the periodic cell (percolates)
};

struct FrameNetwork {
  std::vector<std::int32_t> label;   // per grain: cluster index, −1 for grains without contacts
  std::vector<std::int32_t> degree;  // contacts per grain
  std::vector<Cluster> clusters;     // in order of their smallest grain index
  std::size_t contacting = 0;        // grains with ≥ 1 contact
  std::size_t contacts = 0;          // K
};

// The network of one frame. `pair` is 2K grain indices, `position` 2N (x, y interleaved, wrapped
// positions). Throws std::invalid_argument on an index out of [0, grains), a self-contact, or a
// position array of the wrong size.
[[nodiscard]] FrameNetwork find_clusters(std::span<const std::int32_t> pair, std::size_t grains,
                                         std::span<const double> position, const formats::LeesEdwardsBox& box);

struct NetworkOptions {
  std::size_t max_blocks = 512;  // stored frame blocks for the block errors
};

struct NetworkResult {
  std::size_t frames = 0;
  // Coordination
  double z = 0.0, z_error = 0.0;        // 2K / contacting, pooled over frames
  double contacting_fraction = 0.0;     // grains with ≥ 1 contact / all grains
  std::vector<double> degree_fraction;  // k = 0..kmax: fraction of all grains with k contacts
  // Clusters (components with ≥ 2 grains)
  std::vector<std::int64_t> sizes;                // distinct sizes s present, ascending
  std::vector<double> clusters_per_frame;         // mean number of clusters of size s per frame
  std::vector<double> rg_by_size;                 // mean R_g of non-wrapping clusters of size s (NaN if all wrap)
  double clusters_mean = 0.0;                     // clusters per frame
  double mean_size = 0.0, mean_size_error = 0.0;  // number average Σ s / Σ 1
  double weighted_size = 0.0, weighted_size_error = 0.0;  // grain average Σ s² / Σ s
  double mean_rg = 0.0, mean_rg_error = 0.0;              // over non-wrapping clusters
  double largest_mean = 0.0;                              // mean over frames of the largest cluster
  double wrapping_frame_fraction = 0.0;                   // frames with a percolating cluster
  std::size_t wrapping_clusters = 0;
  support::BlockErrorInfo blocks;
};

class ForceNetworkStatistics {
 public:
  explicit ForceNetworkStatistics(const NetworkOptions& options = {});
  void add(std::span<const std::int32_t> pair, std::size_t grains, std::span<const double> position,
           const formats::LeesEdwardsBox& box);
  void add(const FrameNetwork& network);
  void merge(const ForceNetworkStatistics& later);
  // Throws std::invalid_argument when no frame was added or no grain ever had a contact.
  [[nodiscard]] NetworkResult finish() const;
  [[nodiscard]] std::size_t frames() const noexcept { return rows_.size() / row_width; }

  static constexpr std::size_t row_width = 10;

 private:
  NetworkOptions options_;
  std::vector<double> rows_;          // per frame: see force_clusters.cpp
  std::vector<double> degree_count_;  // grains with k contacts, pooled
  std::vector<double> size_count_;    // clusters of size s (index s), pooled
  std::vector<double> rg_sum_by_size_, rg_n_by_size_;
};

}  // namespace grancorr::analyze
