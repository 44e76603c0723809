#pragma once
// The curves the ξ estimators read, built from a stored /corr group (formats/FORMAT.md): the
// isotropic C(ℓ) or C_pair(ℓ), and S(k), each with its block samples for the block bootstrap.
// The one place that decides how the blocks are weighted, for the xi command and the tests.
#include <optional>

#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "grancorr/formats/results/corr_results.hpp"

namespace grancorr::analyze {

// C(ℓ) (pair false) or C_pair(ℓ) (pair true) of /corr, without its empty bins. Block samples
// (/corr/blocks) when stored, weighted so that their weighted mean is the stored curve:
//   C       /corr/blocks/weight: the frames for time_average per-frame, the block's Σ_t Σ_i F·F
//           for pooled (a frame with large forces counts more); reads as the frames in older files
//   C_pair  /corr/blocks/frames: C_pair is a ratio estimator, no weight re-averages it exactly
// Throws std::invalid_argument naming the dataset when the curve is inconsistent.
[[nodiscard]] Curve curve_from_corr(const formats::CorrResults& corr, bool pair);

// S(k) of /corr/sk without its empty bins (no modes), or nullopt when not stored (direct method).
// Block samples /corr/blocks/S weighted by the frames per block (S is a mean over frames).
// Throws std::invalid_argument naming the dataset when the curve is inconsistent.
[[nodiscard]] std::optional<Curve> structure_factor_from_corr(const formats::CorrResults& corr);

}  // namespace grancorr::analyze
