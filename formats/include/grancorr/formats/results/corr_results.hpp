#pragma once
// The /corr group of a results file (FORMAT.md, "Results files"): the force–force correlation
// C(ℓ), C(ℓ,θ) that `grancorr-analyze corr` computes, with its binning, block samples, per-frame
// scalars and, for the FFT and hybrid methods, the structure factor S(k). Arrays are flat,
// row-major in the shapes given (ℓ-major for (ℓ,θ) arrays).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grancorr/formats/results_file.hpp"

namespace grancorr::formats {

// A binned estimate and its standard error, of the same shape.
struct BinnedEstimate {
  std::vector<double> value;
  std::vector<double> error;
  friend bool operator==(const BinnedEstimate&, const BinnedEstimate&) = default;
};

// Block means of the estimates over G blocks of consecutive frames (/corr/blocks).
struct CorrBlocks {
  std::vector<double> frames;                 // [G] frames in each block
  std::vector<double> C, C_pair;              // [G][n_l]
  std::vector<double> C_theta, C_pair_theta;  // [G][n_l][n_theta]
  // [G] the weight of each block's C and C_theta rows (their weighted mean is C): the frames for
  // time_average per-frame, the block's Σ_t Σ_i F·F for pooled. A file without it reads as the
  // frames. The C_pair rows are re-averaged with the frames (a ratio estimator: not exact).
  std::vector<double> weight;
  friend bool operator==(const CorrBlocks&, const CorrBlocks&) = default;
};

// The structure factor of the force field (/corr/sk; FFT and hybrid methods only).
struct CorrStructureFactor {
  std::int64_t n_theta = 1;       // angle bins of S_theta
  std::vector<double> k_edges;    // [n_k + 1]
  std::vector<double> k_centers;  // [n_k]
  std::vector<double> S, S_err;   // [n_k]
  std::vector<double> S_theta;    // [n_k][n_theta]
  std::vector<double> modes;      // [n_k] modes per frame
  std::vector<double> block_S;    // [G][n_k] (/corr/blocks/S); empty when not stored
  friend bool operator==(const CorrStructureFactor&, const CorrStructureFactor&) = default;
};

// Settings of the FFT grid (methods fft and hybrid).
struct CorrFftSettings {
  std::int64_t grid = 0;
  std::string assignment;  // ngp, cic, tsc or pcs
  bool interlace = false;
  bool compensate = true;
  friend bool operator==(const CorrFftSettings&, const CorrFftSettings&) = default;
};

// The split of the hybrid method: direct pair sums below `split`.
struct CorrHybridSettings {
  double split = 0.0;
  std::int64_t split_bins = 0;
  friend bool operator==(const CorrHybridSettings&, const CorrHybridSettings&) = default;
};

struct CorrResults {
  // Attributes of /corr.
  std::string method;         // direct, fft or hybrid
  std::string method_reason;  // "requested" or the cost model's reason
  double l_max = 0.0;         // n_l · dl
  double dl = 0.0;
  std::int64_t n_l = 0;
  std::int64_t n_theta = 0;
  double box_limit = 0.0;           // the largest separation the sheared box allows
  std::int64_t frames = 0;          // frames accumulated
  std::int64_t skipped_frames = 0;  // frames without contacting grains
  std::int64_t runs = 0;
  double mean_grains = 0.0;          // contacting grains per frame
  double mean_norm = 0.0;            // Σ F·F per frame
  double mean_FF = 0.0;              // ⟨F·F⟩ per contacting grain
  double tau_int = 0.0;              // frames
  double block_length = 0.0;         // mean frames per block
  double block_target_length = 0.0;  // frames
  std::int64_t n_blocks = 0;
  std::string forces;  // grain or contacts: where the forces came from
  std::string normalisation_C, normalisation_C_pair;
  // "per-frame" or "pooled" (corr --time-average): how C and C_pair average over frames. A file
  // without the attribute (written before it existed) reads as per-frame; its C_pair was pooled.
  std::string time_average = "per-frame";
  std::optional<double> force_check_max_relative_deviation;  // corr --check-forces
  std::optional<std::int64_t> mpi_ranks;                     // runs under mpirun
  std::optional<CorrHybridSettings> hybrid;                  // method hybrid
  std::optional<CorrFftSettings> fft;                        // methods fft and hybrid

  // Datasets.
  std::vector<double> l_edges;                           // [n_l + 1]
  std::vector<double> l_centers;                         // [n_l]
  std::vector<double> theta_edges;                       // [n_theta + 1]
  std::vector<double> theta_centers;                     // [n_theta]
  BinnedEstimate C, C_pair;                              // [n_l]
  BinnedEstimate C_theta, C_pair_theta;                  // [n_l][n_theta]
  BinnedEstimate pair_count, pair_sum;                   // [n_l], per frame
  std::vector<double> pair_count_theta, pair_sum_theta;  // [n_l][n_theta], per frame (no errors)
  std::optional<CorrBlocks> blocks;                      // always written by corr; absent in a file without blocks
  std::vector<double> frame_norm, frame_grains, frame_I0, frame_I1;  // [F] per accumulated frame
  std::optional<CorrStructureFactor> sk;

  friend bool operator==(const CorrResults&, const CorrResults&) = default;
};

// Creates (replacing) /corr with its provenance. Throws FormatError when a size does not match
// n_l, n_theta, the block count or n_k.
void write(ResultsWriter& w, const Provenance& provenance, const CorrResults& r);
// Reads and checks /corr: presence, dtype class and shape of every dataset and attribute.
CorrResults read_corr(const ResultsReader& r);

// The path of an estimate in /corr, for messages and the `source` of /xi and /aniso.
enum class CorrQuantity { C, C_pair, C_theta, C_pair_theta, S };
[[nodiscard]] std::string dataset_path(CorrQuantity q);

}  // namespace grancorr::formats
