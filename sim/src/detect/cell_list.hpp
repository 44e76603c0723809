#pragma once
// Lees–Edwards-aware cell lists and the Verlet (neighbour) list built from them.
//
// Cells tile the wrapped cell [−Lx/2, Lx/2) × [−Ly/2, Ly/2) with sides ≥ the pair cutoff. Each
// pair of cells is visited once with a half stencil: the cell itself, its right neighbour, and
// three cells of the row above. For the top row, the row above is row 0 shifted by the offset Δ
// (its image sits at x + Δ, y + Ly), so the neighbours are the FOUR row-0 columns whose shifted
// images overlap [x_lo − w, x_hi + w): with ≥ 4 columns and ≥ 3 rows every pair of cells is
// distinct, so no pair is found twice and none is missed (tests/sim/test_cell_list.cpp checks
// against brute force at offsets 0, Lx/2 and just below Lx). Smaller boxes fall back to all pairs.
#include <cmath>
#include <cstdint>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

// box.minimum_image(dx, dy) bit for bit, without its two divisions when |dx| < Lx/4 and |dy| < Ly/4.
// There its image indices round to ±0, and subtracting those zeros leaves a nonzero value as it
// is and makes a zero +0: exactly what + 0.0 does. Most pairs of the cell and Verlet lists are
// such (only pairs across the box's edges are not), and the divisions were the bulk of their cost.
[[nodiscard]] inline formats::Vec2 near_image(const formats::LeesEdwardsBox& box, double dx, double dy) noexcept {
  if (std::abs(dx) < 0.25 * box.Lx && std::abs(dy) < 0.25 * box.Ly) return {dx + 0.0, dy + 0.0};
  return box.minimum_image(dx, dy);
}

// max over a of x_a² + y_a², 0 for none (the largest speed or displacement, squared), as
// max(0, x_0² + y_0², x_1² + y_1², …) in index order gives it: max is exact in any order, so four
// interleaved running maxima give the same bits without one chain of dependent max instructions.
[[nodiscard]] double max_norm2(const std::vector<double>& x, const std::vector<double>& y) noexcept;

struct PairList {
  std::vector<std::int32_t> i, j;  // i < j, sorted by (i, j): independent of threads and cells
  [[nodiscard]] std::size_t size() const noexcept { return i.size(); }
};

// All pairs whose minimum-image distance is < r_i + r_j + extra (radii optionally scaled by
// `scale`, used by the packing protocol). `threads` splits the cell rows; the result is sorted.
void find_pairs(const Grains& g, const formats::LeesEdwardsBox& box, double extra, PairList& out, int threads = 1,
                double scale = 1.0);

// Verlet list: pairs within r_i + r_j + skin, with the last step's impulses of each pair (the warm
// start), and the bookkeeping that says when it must be rebuilt.
struct NeighbourList {
  PairList pairs;
  std::vector<double> warm_n, warm_t;  // impulses of the last step, per pair (0 if not in contact)
  double skin = 0.0;                   // skin of the next build
  double built_skin = 0.0;             // skin the current list was built with
  double strain_since_build = 0.0;     // γ̇ t accumulated since the build
  std::int64_t builds = 0;

  // True when some pair that was not listed might now be within r_i + r_j + alert: the relative
  // displacement of a pair is bounded by 2 max|p| (peculiar part) plus the affine part
  // strain·(|d_y| now + 2 max|p|) with |d_y| ≤ d_max + alert.
  [[nodiscard]] bool needs_rebuild(const Grains& g, double d_max, double alert) const;

  // Rebuilds the list, carrying the warm-start impulses of pairs present before and after, and
  // resets the peculiar displacements of the grains.
  void rebuild(Grains& g, const formats::LeesEdwardsBox& box, int threads);
};

}  // namespace grancorr::sim
