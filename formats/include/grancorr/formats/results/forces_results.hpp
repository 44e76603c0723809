#pragma once
// The /forces group of a results file (FORMAT.md, "Results files"): the contact-force statistics
// of `grancorr-analyze forces`: P(f) of f = F_n/⟨F_n⟩ and of the binary-collision forces, f_max,
// their distance, coordination, force-network clusters and, for frictional runs, mobilisation.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::formats {

// A normalised histogram: density = count / (N · width) over all N samples.
struct ForceHistogram {
  std::vector<double> edges;    // [nb + 1]
  std::vector<double> centers;  // [nb]: midpoints (linear bins) or geometric means (log bins)
  std::vector<double> density;  // [nb]; 0 in an empty bin
  std::vector<double> error;    // [nb] block-jackknife standard error; NaN with fewer than 2 blocks
  std::vector<double> count;    // [nb] raw counts
  double fraction_below = 0.0;  // of the samples below edges.front()
  double fraction_above = 0.0;  // above edges.back()
  friend bool operator==(const ForceHistogram&, const ForceHistogram&) = default;
};

// The maximum of P(f) from a reflected kernel density estimate, with its block bootstrap.
struct ForceMode {
  double f_max = 0.0;
  double ci_low = 0.0, ci_high = 0.0;  // NaN without bootstrap replicates
  double confidence = 0.0;
  double bootstrap_sd = 0.0;
  bool at_zero = false;  // f_max ≤ bandwidth: the maximum is at 0 within resolution
  std::string verdict;
  double p_zero = 0.0;  // fraction of replicates at zero
  double bandwidth = 0.0, grid_step = 0.0;
  double density_at_max = 0.0, density_at_zero = 0.0;
  std::int64_t replicates = 0, blocks = 0;
  bool blocks_were_chunks = false;
  std::string method;
  friend bool operator==(const ForceMode&, const ForceMode&) = default;
};

struct ForceComparison {
  double ks = 0.0, hellinger = 0.0, l1 = 0.0;
  double match_fraction = 0.0, match_fraction_error = 0.0, match_fraction_approaching = 0.0;
  double match_tolerance = 0.0;
  double approaching_fraction = 0.0;
  friend bool operator==(const ForceComparison&, const ForceComparison&) = default;
};

struct ForceCoordination {
  double z = 0.0, z_error = 0.0, contacting_fraction = 0.0;
  std::vector<std::int64_t> contacts_per_grain;  // [K] k = 0, 1, ...
  std::vector<double> fraction;                  // [K] fraction of all grains with k contacts
  friend bool operator==(const ForceCoordination&, const ForceCoordination&) = default;
};

struct ForceClusters {
  std::vector<std::int64_t> size;       // [S] the cluster sizes present, ascending
  std::vector<double> count_per_frame;  // [S]
  std::vector<double> rg_mean;          // [S] mean R_g of non-wrapping clusters; NaN if all wrap
  double per_frame = 0.0;
  double mean_size = 0.0, mean_size_error = 0.0;
  double weighted_size = 0.0, weighted_size_error = 0.0;
  double mean_rg = 0.0, mean_rg_error = 0.0;
  double largest_mean = 0.0;
  double wrapping_frame_fraction = 0.0;
  std::int64_t wrapping_clusters = 0;
  friend bool operator==(const ForceClusters&, const ForceClusters&) = default;
};

struct ForceFriction {
  ForceHistogram mobilisation;  // |F_t|/(μ F_n) on [0, 1]; fraction_above: Coulomb violations
  std::int64_t contacts = 0;
  double sliding_fraction = 0.0, sliding_fraction_error = 0.0;
  double slip_tolerance = 0.0;
  double coulomb_violation_fraction = 0.0;
  friend bool operator==(const ForceFriction&, const ForceFriction&) = default;
};

struct ForcesResults {
  std::int64_t frames = 0, contacts = 0, approaching = 0;
  double mean_force = 0.0, mean_force_error = 0.0;        // ⟨F_n⟩, force
  double mean_force_bc = 0.0, mean_force_bc_error = 0.0;  // ⟨F_bc⟩ over approaching contacts
  double second_moment_f = 0.0;                           // ⟨f²⟩
  double block_tau_int = 0.0, block_length = 0.0;         // frames
  std::int64_t blocks = 0;
  ForceHistogram pdf_linear, pdf_log, pdf_bc_linear, pdf_bc_log;
  std::vector<double> kde_f, kde_density, kde_density_bc;  // [P] KDE curves
  ForceMode fmax, fmax_bc;
  ForceComparison comparison;
  ForceCoordination coordination;
  ForceClusters clusters;
  std::optional<ForceFriction> friction;  // frictional runs
  friend bool operator==(const ForcesResults&, const ForcesResults&) = default;
};

void write(ResultsWriter& w, const Provenance& provenance, const ForcesResults& r);
ForcesResults read_forces(const ResultsReader& r);

}  // namespace grancorr::formats
