#pragma once
// Contact-force statistics of the seed paper's section "The Effects of Correlations on Contact
// Forces", pooled over frames (and runs):
//  - P(f), f = F_n/⟨F_n⟩, on linear bins [0, range] (+ overflow) and log bins, normalised as a
//    density over all contacts, with block-jackknife errors over frames (support/block_statistics.hpp; block
//    length ≥ 2 τ_int of the per-frame mean force and contact count);
//  - f_max from a reflected KDE with a block bootstrap (kde.hpp);
//  - binary-collision forces F_bc (Eq. 4, binary_collision.hpp) of the approaching contacts,
//    P(f_bc) with f_bc = F_bc/⟨F_bc⟩, its own f_max, and the distance between the two: the
//    two-sample Kolmogorov–Smirnov statistic and the Hellinger and L1 distances of the two
//    binned densities (linear bins + overflow bin);
//  - the fraction of contacts whose F_n equals F_bc within a relative tolerance;
//  - friction (μ > 0): the distribution of the mobilisation |F_t|/(μ F_n) on [0, 1] and the
//    fraction of sliding contacts (|mobilisation − 1| ≤ tolerance; above 1 + tolerance the contact
//    violates Coulomb's law and is counted apart, as Histogram::above).
// Accumulator: add(frame) / merge(later) / finish(). The per-contact forces are kept (float32:
// 4 bytes per contact, 8 for approaching ones, +4 with friction) because the normalisation ⟨F⟩,
// the exact KS statistic and the KDE need the pooled sample.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "grancorr/analyze/forces/binary_collision.hpp"
#include "grancorr/support/block_statistics.hpp"
#include "grancorr/analyze/stats/kde.hpp"
#include "grancorr/formats/trajectory.hpp"

namespace grancorr::analyze {

struct ForceOptions {
  std::size_t bins = 50;      // linear bins of P(f) on [0, range]
  double range = 5.0;         // upper edge of the linear bins (f beyond: overflow)
  std::size_t log_bins = 30;  // log bins from log_min to the largest f (of f and f_bc)
  double log_min = 1e-3;
  double bc_tolerance = 1e-4;      // |F_n − F_bc| ≤ tol F_bc counts as "equals its binary force"
  bool friction = false;           // compute the mobilisation statistics (needs μ > 0 and F_t)
  std::size_t friction_bins = 20;  // bins of |F_t|/(μF_n) on [0, 1]
  double slip_tolerance = 1e-4;    // |mobilisation − 1| ≤ tol: sliding; > 1 + tol: Coulomb violation
  std::size_t curve_points = 201;  // KDE curves stored on [0, range]
  std::size_t max_blocks = 512;    // stored frame blocks (memory bound of the block errors)
  KdeOptions kde;
};

// What one run contributes besides its contacts.
struct RunForceParameters {
  CollisionParameters collision;  // e, dt
  double friction = 0.0;          // Coulomb μ (parameter "friction"); > 0 needed for friction stats
};

// A normalised histogram: density[b] = count[b] / (N (edges[b+1] − edges[b])), N all samples
// (including those outside the edges, whose fractions are below/above).
struct Histogram {
  std::vector<double> edges;
  std::vector<double> density;
  std::vector<double> error;  // block-jackknife standard error (NaN with < 2 blocks)
  std::vector<double> count;  // raw counts
  double below = 0.0;         // fraction of samples below edges.front()
  double above = 0.0;         // fraction above edges.back()
};

struct ForceStatisticsResult {
  std::size_t frames = 0;
  std::size_t contacts = 0;
  std::size_t approaching = 0;
  double mean_force = 0.0, mean_force_error = 0.0;        // ⟨F_n⟩ (block-jackknife error of the frame-pooled mean)
  double mean_force_bc = 0.0, mean_force_bc_error = 0.0;  // ⟨F_bc⟩ over approaching contacts
  double second_moment = 0.0;                             // ⟨f²⟩
  Histogram pdf, pdf_bc;                                  // linear bins
  Histogram log_pdf, log_pdf_bc;                          // log bins
  ModeEstimate fmax, fmax_bc;
  std::vector<double> curve_f, curve_density, curve_density_bc;  // KDE curves
  double ks = 0.0;                                               // sup |CDF_f − CDF_fbc|
  double hellinger = 0.0;                                        // sqrt(1 − Σ sqrt(p q)) over linear bins + overflow
  double l1 = 0.0;                                               // Σ |p − q|
  double approaching_fraction = 0.0;
  double match_fraction = 0.0, match_fraction_error = 0.0;  // over all contacts
  double match_fraction_approaching = 0.0;                  // over approaching contacts
  // Friction (has_friction only)
  bool has_friction = false;
  std::size_t frictional_contacts = 0;
  Histogram mobilisation;  // |F_t|/(μF_n) on [0, 1]; above = Coulomb violations
  double sliding_fraction = 0.0, sliding_fraction_error = 0.0;
  support::BlockErrorInfo blocks;
};

class ForceStatistics {
 public:
  explicit ForceStatistics(const ForceOptions& options = {});

  // One frame: its contacts (with pre-solve velocities), the grain masses of its run, the run's
  // parameters. Throws std::invalid_argument on inconsistent input (missing pre-solve velocities
  // or tangential forces when friction is asked, μ ≤ 0 with friction, negative forces).
  void add(const formats::FrameContacts& contacts, const std::vector<double>& mass, const RunForceParameters& run);
  // Appends the frames of `later` (frames that come after ours).
  void merge(const ForceStatistics& later);
  // Throws std::invalid_argument when no contact (or no approaching contact) was seen.
  [[nodiscard]] ForceStatisticsResult finish() const;

  [[nodiscard]] std::size_t frames() const noexcept { return frame_end_.size(); }
  [[nodiscard]] std::size_t contacts() const noexcept { return force_.size(); }

 private:
  ForceOptions options_;
  // Per contact (float32) and per frame exclusive ends.
  std::vector<float> force_, force_bc_, mobilisation_;
  std::vector<std::size_t> frame_end_, frame_end_bc_, frame_end_mob_;
  std::vector<std::uint32_t> matches_;  // per frame
};

// Two-sample Kolmogorov–Smirnov statistic sup_x |F_a(x) − F_b(x)| of two samples (ties handled:
// both empirical CDFs step together). Throws std::invalid_argument if a sample is empty.
[[nodiscard]] double ks_statistic(std::vector<double> a, std::vector<double> b);
// Distances between two discrete distributions given as counts on the same bins (each is
// normalised to probabilities first). Hellinger: sqrt(1 − Σ sqrt(p q)) ∈ [0, 1]; L1: Σ|p − q| ∈ [0, 2].
[[nodiscard]] double hellinger_distance(std::span<const double> counts_a, std::span<const double> counts_b);
[[nodiscard]] double l1_distance(std::span<const double> counts_a, std::span<const double> counts_b);

}  // namespace grancorr::analyze
