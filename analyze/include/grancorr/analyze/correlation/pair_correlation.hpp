#pragma once
// The direct method: all unordered pairs of contacting grains with |ℓ| < ℓ_max, by Lees–Edwards
// aware cell lists, into the (ℓ,θ) histogram of correlation_result.hpp.
//
// Cell lists. The configuration is periodic on the lattice h = [[Lx, Δ'],[0, Ly]] with Δ' the
// offset taken in [−Lx/2, Lx/2) (the same lattice as Δ ∈ [0, Lx), less skewed). Grains are
// binned in the fractional coordinates s = h⁻¹r ∈ [0,1)²: M2 rows (bands of s2, height ≈ ℓ_max/2)
// of M1 narrow columns (bands of s1, ≈ ℓ_max/8), sorted by cell, row-major. For grain i and each
// row o2 = 0, 1, ... above its own (unwrapped; every M2 rows one image shift (Δ', Ly)) the
// candidates are one contiguous run of cells: the columns meeting the chord of the ℓ_max circle
// at the row's nearest edge (unwrapped too; every M1 columns one shift Lx), in the own row only
// the grains after i. Each (i, j, image) is visited at most once and each unordered pair from
// one side only, so each is counted once; since ℓ_max ≤ box.max_unique_separation(), at most one
// image of a pair lies within ℓ_max, so no de-duplication is needed even when the runs wrap
// around a small box.
//
// Kernel. Per run, eight candidates at a time (AVX-512; a scalar branch-free loop otherwise) the
// pairs with |ℓ| < ℓ_max are packed into a per-thread batch (separation, F^i·F^j); a full batch
// is binned in one vectorised loop (distance; the folded angle by octant reflection for nθ a
// multiple of 4, by counting boundary directions, or for nθ > 32 by a rational arctangent
// accurate to ~1e-15 rad) and scattered into a thread-local histogram. Threads (kept between
// frames) take equal ranges of the sorted grains; their histograms are summed in thread order
// (deterministic for a given thread count).
#include <cstdint>
#include <memory>
#include <vector>

#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/support/worker_team.hpp"

namespace grancorr::analyze {

// Angle bins up to this many are found by counting boundary directions (no arctangent).
inline constexpr int kMaxCountedAngles = 32;

// Constants of the per-pair binning, shared by the kernel and the brute-force reference.
struct PairBinning {
  double R2 = 0.0;  // ℓ_max²
  double inv_dl = 0.0;
  double nl1 = 0.0;          // n_l − 1
  double theta_scale = 0.0;  // nθ/π
  double nt1 = 0.0;          // nθ − 1
  int nt = 1;
  int nb = 0;                // bins; indices ≥ nb are the out-of-range sinks
  bool count_angle = false;  // 1 < nθ ≤ kMaxCountedAngles: bin θ by counting boundaries
  bool octant = false;       // nθ a multiple of 4 (≤ kMaxCountedAngles): count only one octant's boundaries
  double octant_tan[kMaxCountedAngles / 4] = {};  // tan(jπ/nθ), j = 1..nθ/4 (the last exactly 1)
  double bound_cos[kMaxCountedAngles] = {};       // cos, sin of the boundaries θ_k = kπ/nθ, k = 1..nθ−1
  double bound_sin[kMaxCountedAngles] = {};
  explicit PairBinning(const CorrelationBinning& b);
};

// Angle of ±(dx, dy) folded into [0, π) (the upper half plane), by a branch-free rational
// arctangent; 0 for (0, 0).
double folded_angle(double dx, double dy) noexcept;
// The (ℓ,θ) bin of separation (dx, dy), or −1 when |ℓ| ≥ ℓ_max.
int pair_bin(double dx, double dy, const PairBinning& k) noexcept;
// The θ bin alone: floor(θ nθ/π) of the folded angle, found without an arctangent for
// nθ ≤ kMaxCountedAngles (by the side of each bin boundary direction the vector lies on; for nθ
// a multiple of 4 the direction is first reflected into the octant 0 ≤ ψ ≤ π/4, which needs
// only nθ/4 comparisons, and the bin reflected back; the axes and diagonals are exact).
int angle_bin(double dx, double dy, const PairBinning& k) noexcept;

// Throws std::invalid_argument (one line) when ℓ_max exceeds box.max_unique_separation().
void check_l_max(const CorrelationBinning& b, const formats::LeesEdwardsBox& box);

struct DirectStats {
  std::uint64_t candidates = 0;  // pair distances evaluated
  std::uint64_t in_range = 0;    // unordered pairs with |ℓ| < ℓ_max
  int cells_x = 0, cells_y = 0, stencil_x = 0, stencil_y = 0;
  int threads = 0;  // threads used (fewer than asked for small frames)
  // Wall seconds of the last compute(), for the two-thread scaling analysis (bench_corr): the
  // serial set-up (binning, sort), the parallel pair pass (start to join), the serial reduction,
  // and the longest and shortest time a thread spent in its pair pass.
  double setup_seconds = 0, pass_seconds = 0, reduce_seconds = 0, busy_max = 0, busy_min = 0;
};

class DirectCorrelator {
 public:
  // threads ≤ 0: std::thread::hardware_concurrency().
  explicit DirectCorrelator(const CorrelationBinning& binning, int threads = 0);
  ~DirectCorrelator();
  DirectCorrelator(const DirectCorrelator&) = delete;
  DirectCorrelator& operator=(const DirectCorrelator&) = delete;
  // One frame's histogram (h is resized and overwritten).
  void compute(const ForceFrame& frame, FrameHistogram& h);
  [[nodiscard]] const DirectStats& last_stats() const noexcept { return stats_; }
  [[nodiscard]] int threads() const noexcept { return threads_; }
  [[nodiscard]] const CorrelationBinning& binning() const noexcept { return binning_; }

 private:
  CorrelationBinning binning_;
  PairBinning pb_;
  int threads_ = 1;
  DirectStats stats_;
  // Sorted structure of arrays, cells and scratch, reused between frames (fresh large vectors
  // per frame cost page faults: ~10 % at 10⁵ grains).
  std::vector<double> X_, Y_, FX_, FY_, s1_, s2_, row_dlo_, row_dhi_;
  std::vector<std::int32_t> cell_start_, cell_of_, row_of_, col_of_, fill_;
  std::vector<std::vector<double>> hist_;         // per thread, interleaved {sum, count}, nb + 8 bins
  std::unique_ptr<support::WorkerTeam> helpers_;  // made at the first frame that uses more than one thread
};

// The O(N²) reference: every unordered pair at its box.shortest_image() separation.
void brute_force_histogram(const ForceFrame& frame, const CorrelationBinning& binning, FrameHistogram& h);

}  // namespace grancorr::analyze
