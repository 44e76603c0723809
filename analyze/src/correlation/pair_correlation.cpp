#include "grancorr/analyze/correlation/pair_correlation.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include <fmt/format.h>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace grancorr::analyze {

PairBinning::PairBinning(const CorrelationBinning& b)
    : R2(b.l_max() * b.l_max()),
      inv_dl(1.0 / b.dl),
      nl1(b.n_l - 1),
      theta_scale(b.n_theta / std::numbers::pi),
      nt1(b.n_theta - 1),
      nt(b.n_theta),
      nb(static_cast<int>(b.bins())),
      count_angle(b.n_theta > 1 && b.n_theta <= kMaxCountedAngles),
      octant(b.n_theta % 4 == 0 && b.n_theta <= kMaxCountedAngles) {
  // Boundary directions θ_k = kπ/nθ, k = 1..nθ−1 (unit vectors; exact at π/2 by construction).
  for (int k = 0; k < kMaxCountedAngles; ++k) bound_cos[k] = bound_sin[k] = std::numeric_limits<double>::quiet_NaN();
  for (int k = 1; k < nt && k <= kMaxCountedAngles; ++k) {
    const double t = std::numbers::pi * k / nt;
    bound_cos[k - 1] = 2 * k == nt ? 0.0 : std::cos(t);
    bound_sin[k - 1] = 2 * k == nt ? 1.0 : std::sin(t);
  }
  // Octant thresholds tan(jπ/nθ), j = 1..nθ/4; the last is the diagonal, exactly 1.
  if (octant) {
    for (int j = 1; j <= nt / 4; ++j) octant_tan[j - 1] = 4 * j == nt ? 1.0 : std::tan(std::numbers::pi * j / nt);
  }
}

namespace {

constexpr std::size_t kLanes = 8;  // doubles per AVX-512 vector: the kernel's padding

// atan(t) for t ∈ [0, 1]: Cephes' rational approximation (double precision) after reducing
// t > 0.66 by atan(t) = π/4 + atan((t − 1)/(t + 1)). Branch-free so that loops vectorise.
inline double atan01(double t) noexcept {
  const bool red = t > 0.66;
  const double x = red ? (t - 1.0) / (t + 1.0) : t;
  const double z = x * x;
  const double p =
      (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
       1.228866684490136173410e2) *
          z -
      6.485021904942025371773e1;
  const double q =
      ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
       4.853903996359136964868e2) *
          z +
      1.945506571482613964425e2;
  const double a = x + x * z * p / q;
  return red ? a + 0.25 * std::numbers::pi : a;
}

inline double folded_angle_inline(double dx, double dy) noexcept {
  const bool flip = dy < 0.0 || (dy == 0.0 && dx < 0.0);
  const double ux = flip ? -dx : dx;
  const double uy = flip ? -dy : dy;  // ≥ 0
  const double ax = std::fabs(ux);
  const bool swap = uy > ax;
  const double num = swap ? ax : uy;
  const double den = swap ? uy : ax;
  const double t = den > 0.0 ? num / den : 0.0;
  double a = atan01(t);
  a = swap ? 0.5 * std::numbers::pi - a : a;
  a = ux < 0.0 ? std::numbers::pi - a : a;
  return a;
}

// Angular bin of ±(dx, dy) by counting the boundary directions θ_k it has passed: with u = ±(dx, dy)
// folded into the upper half plane, θ(u) ≥ θ_k ⇔ cos θ_k u_y − sin θ_k u_x ≥ 0 (both angles in
// [0, π)). nθ − 1 multiply-adds and compares, no division or arctangent (bench_corr: the
// rational arctangent's three divisions per pair were the costliest part of the kernel).
inline int counted_angle_bin(double dx, double dy, const PairBinning& k) noexcept {
  const bool flip = dy < 0.0 || (dy == 0.0 && dx < 0.0);
  const double ux = flip ? -dx : dx;
  const double uy = flip ? -dy : dy;
  int c = 0;
  for (int b = 0; b < k.nt - 1; ++b) c += (k.bound_cos[b] * uy - k.bound_sin[b] * ux >= 0.0) ? 1 : 0;
  return c;
}

// Angle bin for nθ = 4Q by reflection into the octant ψ ∈ [0, π/4]: with a = |dx|, c = |dy| the
// angle φ = atan2(c, a) ∈ [0, π/2] of the quadrant, ψ = φ (a ≥ c) or π/2 − φ (c > a), and
// q = #{j : tan ψ ≥ tan(jπ/nθ)} = floor(ψ nθ/π) counted on num ≥ t_j·den (no division). The bin
// of φ is q, or 2Q − 1 − q for the reflected case; the folded θ is φ when ±(dx, dy) lies in the
// right quadrant, else π − φ, bin 4Q − 1 − bin(φ). Where ψ nθ/π is an integer (ψ = 0: an axis;
// q = Q: the diagonal, t_Q = 1 exactly) a reflection maps the bin's closed left edge onto a right
// edge, hence the + z corrections; every other boundary has an irrational tangent, so no double
// lies on it and the rounded t_j decide, in the kernel and the reference alike.
template <int Q>
inline double octant_angle_bin(double dx, double dy, const double* t) noexcept {
  const double a = std::fabs(dx), c = std::fabs(dy);
  const bool swap = c > a;
  const double num = swap ? a : c, den = swap ? c : a;
  double q = 0.0;
  for (int j = 0; j < Q; ++j) q += (num >= t[j] * den) ? 1.0 : 0.0;
  q = den > 0.0 ? q : 0.0;  // (0, 0): bin 0
  // Exclusive (q = Q needs num ≥ den > 0); a sum, since GCC 12 does not vectorise (a | b) ? 1 : 0.
  const double z = (num == 0.0 ? 1.0 : 0.0) + (q == Q ? 1.0 : 0.0);
  const double bphi = swap ? (2 * Q - 1) - q + z : q;
  // ±(dx, dy) in the left quadrant of the upper half plane (x < 0 after the fold): signs strictly opposite.
  const bool left = ((dx < 0.0) & (dy > 0.0)) | ((dx > 0.0) & (dy < 0.0));
  return left ? (4 * Q - 1) - bphi + z : bphi;
}

int octant_dispatch(double dx, double dy, const PairBinning& k) noexcept {
  const double* t = k.octant_tan;
  switch (k.nt / 4) {
    case 1:
      return static_cast<int>(octant_angle_bin<1>(dx, dy, t));
    case 2:
      return static_cast<int>(octant_angle_bin<2>(dx, dy, t));
    case 3:
      return static_cast<int>(octant_angle_bin<3>(dx, dy, t));
    case 4:
      return static_cast<int>(octant_angle_bin<4>(dx, dy, t));
    case 5:
      return static_cast<int>(octant_angle_bin<5>(dx, dy, t));
    case 6:
      return static_cast<int>(octant_angle_bin<6>(dx, dy, t));
    case 7:
      return static_cast<int>(octant_angle_bin<7>(dx, dy, t));
    default:
      return static_cast<int>(octant_angle_bin<8>(dx, dy, t));
  }
}

// Bin index (without the range test) of a separation with squared length r2.
template <bool Angle>
inline int bin_of(double dx, double dy, double r2, const PairBinning& k) noexcept {
  const double q = std::min(std::sqrt(r2) * k.inv_dl, k.nl1);
  int b = static_cast<int>(q) * k.nt;
  if constexpr (Angle) {
    if (k.octant) {
      b += octant_dispatch(dx, dy, k);
    } else if (k.count_angle) {
      b += counted_angle_bin(dx, dy, k);
    } else {
      const double qt = std::min(folded_angle_inline(dx, dy) * k.theta_scale, k.nt1);
      b += static_cast<int>(qt);
    }
  }
  return b;
}

// The angle rules as small value types, so that the kernel is instantiated (and inlined into the
// grain loop, its constants kept in registers) once per rule.
struct NoAngle {
  explicit NoAngle(const PairBinning&) {}
  double operator()(double, double) const noexcept { return 0.0; }
};
template <int Q>
struct OctantAngle {
  double t[Q];
  explicit OctantAngle(const PairBinning& k) {
    for (int j = 0; j < Q; ++j) t[j] = k.octant_tan[j];
  }
  double operator()(double dx, double dy) const noexcept { return octant_angle_bin<Q>(dx, dy, t); }
};
// K boundary directions counted (nθ − 1 real ones, the rest NaN, which never count).
template <int K>
struct CountedAngle {
  double bc[K], bs[K];
  explicit CountedAngle(const PairBinning& k) {
    for (int b = 0; b < K; ++b) {
      bc[b] = k.bound_cos[b];
      bs[b] = k.bound_sin[b];
    }
  }
  double operator()(double dx, double dy) const noexcept {
    const bool flip = dy < 0.0 || (dy == 0.0 && dx < 0.0);
    const double ux = flip ? -dx : dx;
    const double uy = flip ? -dy : dy;
    double cnt = 0.0;  // in double: one vector type (compare + masked add)
    for (int t = 0; t < K; ++t) cnt += (bc[t] * uy - bs[t] * ux >= 0.0) ? 1.0 : 0.0;
    return cnt;
  }
};
struct AtanAngle {
  double scale, nt1;
  explicit AtanAngle(const PairBinning& k) : scale(k.theta_scale), nt1(k.nt1) {}
  double operator()(double dx, double dy) const noexcept { return std::min(folded_angle_inline(dx, dy) * scale, nt1); }
};

// Pairs within ℓ_max waiting to be binned, per thread: separations and F^i·F^j. Filling it
// first and binning a whole batch afterwards keeps the square root, the angle and the scatter to
// the pairs in range (at ℓ_max = 5σ a grain's runs are ~10–20 candidates, a quarter of them out
// of range, and a fixed vector length wasted a third of the lanes on padding). 256 pairs (7 KB):
// the batch stays in L1 next to the histogram (bench_corr at 5σ: 1024 pairs up to 20 % slower).
constexpr std::size_t kBatch = 256;

struct PairBatch {
  alignas(64) double dx[kBatch + kLanes] = {};
  alignas(64) double dy[kBatch + kLanes] = {};
  alignas(64) double w[kBatch + kLanes] = {};
  alignas(64) std::int32_t idx[kBatch + kLanes] = {};
  std::size_t m = 0;
};

// Appends the grains j ∈ [0, n) with |ℓ| < ℓ_max (ℓ = r_j − (xi, yi); the caller has shifted
// grain i by minus the image shift) to the batch, calling flush() whenever it might overflow.
// With AVX-512: eight candidates at a time, the in-range lanes packed by vcompresspd (register
// form; the memory form is slow on Zen 4) and stored contiguously. The inputs are padded by
// kLanes, so whole vectors can be loaded past n; the tail lanes are masked off.
template <class Flush>
inline void collect(const double* __restrict X, const double* __restrict Y, const double* __restrict FX,
                    const double* __restrict FY, std::size_t n, double xi, double yi, double fxi, double fyi, double R2,
                    PairBatch& B, Flush&& flush) {
#if defined(__AVX512F__)
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi);
  const __m512d vfx = _mm512_set1_pd(fxi), vfy = _mm512_set1_pd(fyi), vR2 = _mm512_set1_pd(R2);
  // The fill level in a register: the intrinsic stores may alias B.m, which kept it in memory.
  std::size_t m = B.m;
  for (std::size_t j = 0; j < n; j += kLanes) {
    if (m > kBatch - kLanes) {
      B.m = m;
      flush();
      m = B.m;
    }
    const std::size_t left = n - j;
    const auto tail = static_cast<__mmask8>(left >= kLanes ? 0xFFu : (1u << left) - 1u);
    const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(X + j), vxi);
    const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(Y + j), vyi);
    const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __mmask8 in = _mm512_mask_cmp_pd_mask(tail, r2, vR2, _CMP_LT_OQ);
    const __m512d w =
        _mm512_add_pd(_mm512_mul_pd(vfx, _mm512_loadu_pd(FX + j)), _mm512_mul_pd(vfy, _mm512_loadu_pd(FY + j)));
    _mm512_storeu_pd(B.dx + m, _mm512_maskz_compress_pd(in, dx));
    _mm512_storeu_pd(B.dy + m, _mm512_maskz_compress_pd(in, dy));
    _mm512_storeu_pd(B.w + m, _mm512_maskz_compress_pd(in, w));
    m += static_cast<std::size_t>(__builtin_popcount(in));
  }
  B.m = m;
#else
  // Branch-free packing: every candidate is written, the fill level advances only when in range
  // (a branch on |ℓ| < ℓ_max is taken at random 30 % of the time).
  std::size_t m = B.m;
  for (std::size_t j = 0; j < n; ++j) {
    if (m == kBatch) {
      B.m = m;
      flush();
      m = B.m;
    }
    const double dx = X[j] - xi, dy = Y[j] - yi;
    B.dx[m] = dx;
    B.dy[m] = dy;
    B.w[m] = fxi * FX[j] + fyi * FY[j];
    m += dx * dx + dy * dy < R2 ? 1 : 0;
  }
  B.m = m;
#endif
}

// The (ℓ,θ) bin of every pair of the batch (a vectorised loop run to a whole number of vectors;
// the padding lanes hold finite stale values and are not scattered).
template <class Angle>
void bin_batch(PairBatch& B, double inv_dl, double nl1, int nt, const Angle& angle) {
  const std::size_t m8 = (B.m + kLanes - 1) / kLanes * kLanes;
  const double* __restrict DX = B.dx;
  const double* __restrict DY = B.dy;
  std::int32_t* __restrict idx = B.idx;
  for (std::size_t j = 0; j < m8; ++j) {
    const double dx = DX[j], dy = DY[j];
    idx[j] =
        static_cast<int>(std::min(std::sqrt(dx * dx + dy * dy) * inv_dl, nl1)) * nt + static_cast<int>(angle(dx, dy));
  }
}

// One {sum, count} accumulator pair per bin. Interleaved copies (consecutive pairs to different
// copies, against store-to-load waits) measured no faster: with the cell runs sorted by column,
// consecutive pairs of a batch rarely share a bin, and one copy keeps the histogram 4× smaller
// (25 KB at ℓ_max = 5σ, in L1 next to the batch).
inline void scatter(const std::int32_t* idx, const double* w, std::size_t n, double* hist) {
  for (std::size_t j = 0; j < n; ++j) {
    double* h = hist + 2 * static_cast<std::size_t>(idx[j]);
    h[0] += w[j];
    h[1] += 1.0;
  }
}

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

double folded_angle(double dx, double dy) noexcept { return folded_angle_inline(dx, dy); }

int pair_bin(double dx, double dy, const PairBinning& k) noexcept {
  const double r2 = dx * dx + dy * dy;
  if (!(r2 < k.R2)) return -1;
  return k.nt > 1 ? bin_of<true>(dx, dy, r2, k) : bin_of<false>(dx, dy, r2, k);
}

int angle_bin(double dx, double dy, const PairBinning& k) noexcept {
  if (k.nt <= 1) return 0;
  if (k.octant) return octant_dispatch(dx, dy, k);
  if (k.count_angle) return counted_angle_bin(dx, dy, k);
  return static_cast<int>(std::min(folded_angle_inline(dx, dy) * k.theta_scale, k.nt1));
}

void check_l_max(const CorrelationBinning& b, const formats::LeesEdwardsBox& box) {
  const double lim = box.max_unique_separation();
  if (b.l_max() > lim * (1.0 + 1e-12)) {
    throw std::invalid_argument(fmt::format(
        "--lmax {:.6g} exceeds the largest separation this sheared box allows without double counting, {:.6g} "
        "(half the smallest lattice-plane spacing; Lx = {:.6g}, Ly = {:.6g}, offset = {:.6g})",
        b.l_max(), lim, box.Lx, box.Ly, box.offset));
  }
}

namespace {

// Cell geometry: rows of height ≈ ℓ_max/2 in y, narrow columns ≈ ℓ_max/8 along the rows. Per
// grain and row the candidates are the one contiguous run of cells that meets the chord of the
// ℓ_max circle at the row's nearest edge, so the searched area exceeds the half disc only by a
// staircase (≈ 1.5× at ℓ_max/2 rows instead of the 9/π of a 3 × 3 cell stencil), and the per-run
// overhead is paid once per grain and row (3 rows). bench_corr at 5σ, 10⁴ grains: rows of ℓ_max/2
// 2.4·10⁸ pairs/s, ℓ_max/3 2.2·10⁸, ℓ_max/4 1.7·10⁸ (fewer candidates, more runs); columns of
// ℓ_max/4, /8, /16 within 3 %.
constexpr double kRowsPerLmax = 2.0;
constexpr double kColumnsPerLmax = 8.0;

// The sorted grains and their cells, as the pair pass sees them.
struct Layout {
  const double *X, *Y, *FX, *FY;        // sorted by cell, padded by kLanes
  const std::int32_t* cell_start;       // M1·M2 + 1, row-major (row = s2 band, column = s1 band)
  const std::int32_t *row_of, *col_of;  // per sorted grain
  int M1 = 1, M2 = 1, n2 = 0;           // columns, rows, rows above searched
  double Lx = 0, Ly = 0, D = 0, R = 0;  // lattice [[Lx, D], [0, Ly]], ℓ_max
  double row_h = 0, cols_per_u = 0;     // Ly/M2, M1/Lx
  const double *row_dlo, *row_dhi;      // per row: the range of D·s2 over it
};

// Grains [i0, i1) against their half stencil, into hist; returns the distances evaluated.
// Row o2 above grain i's row (unwrapped: o2 = 0 is its own row, where only grains after i in
// memory order count, so each unordered pair of a row is met once): the row is at least
// dy = (its lower edge − y_i) away, so only |dx| < c = sqrt(ℓ_max² − dy²) can be within
// ℓ_max; in the fractional frame x = u + D·s2 (u = Lx·s1 the position along the row), so the
// cells to search are those whose u band meets [x_i − c − (D s2)_max, x_i + c − (D s2)_min] of
// the row, in unwrapped columns: each period of M1 columns is one image shift Lx, each period
// of M2 rows one shift (D, Ly). The margins (1e-10 Lx in u, 1e-9 Ly in dy) only add candidates,
// which the kernel's |ℓ| < ℓ_max test rejects; they absorb the rounding of the cell assignment.
template <class Angle>
std::uint64_t pair_pass(const Layout& L, const PairBinning& pb, std::size_t i0, std::size_t i1, double* hist,
                        PairBatch& B) {
  const Angle angle(pb);
  const double R2 = pb.R2, inv_dl = pb.inv_dl, nl1 = pb.nl1;
  const int nt = pb.nt;
  const double eps_u = 1e-10 * L.Lx, eps_y = 1e-9 * L.Ly;
  const std::int64_t M1 = L.M1;
  auto flush = [&] {
    bin_batch(B, inv_dl, nl1, nt, angle);
    scatter(B.idx, B.w, B.m, hist);
    B.m = 0;
  };
  std::uint64_t evaluated = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double xi = L.X[i], yi = L.Y[i], fxi = L.FX[i], fyi = L.FY[i];
    const int r = L.row_of[i];
    const std::int64_t ci = L.col_of[i];
    int rr = r, m2 = 0;  // target row (wrapped) and its image count
    for (int o2 = 0; o2 <= L.n2; ++o2, ++rr) {
      if (rr == L.M2) {
        rr = 0;
        ++m2;
      }
      const double dy_min = o2 == 0 ? 0.0 : std::max(0.0, (r + o2) * L.row_h - yi - eps_y);
      const double c2 = R2 - dy_min * dy_min;
      if (c2 <= 0.0) break;  // this row and all above are out of reach
      const double c = std::sqrt(c2) + eps_u;
      const double sxr = m2 * L.D, sy = m2 * L.Ly;
      const auto rs = static_cast<std::size_t>(rr);
      std::int64_t col_hi = static_cast<std::int64_t>(std::floor((xi + c - sxr - L.row_dlo[rs]) * L.cols_per_u));
      std::int64_t col = static_cast<std::int64_t>(std::floor((xi - c - sxr - L.row_dhi[rs]) * L.cols_per_u));
      if (o2 == 0) {
        col = ci;  // the own row starts at the own cell, after grain i
        col_hi = std::max(col_hi, ci);
      }
      bool own = o2 == 0;
      const std::size_t base = rs * static_cast<std::size_t>(M1);
      while (col <= col_hi) {
        // Columns wrap with period M1, one image shift Lx per period (usually m1 = 0 or ±1).
        const std::int64_t m1 = col >= 0 && col < M1 ? 0 : floor_div(col, M1);
        const std::int64_t last = std::min<std::int64_t>(col_hi, (m1 + 1) * M1 - 1);
        const auto ja0 = static_cast<std::size_t>(L.cell_start[base + static_cast<std::size_t>(col - m1 * M1)]);
        const auto jb = static_cast<std::size_t>(L.cell_start[base + static_cast<std::size_t>(last - m1 * M1) + 1]);
        const std::size_t ja = own ? i + 1 : ja0;
        own = false;
        col = last + 1;
        if (ja >= jb) continue;
        const std::size_t n = jb - ja;
        const double sx = static_cast<double>(m1) * L.Lx + sxr;
        collect(L.X + ja, L.Y + ja, L.FX + ja, L.FY + ja, n, xi - sx, yi - sy, fxi, fyi, R2, B, flush);
        evaluated += n;
      }
    }
  }
  flush();
  return evaluated;
}

using PassFn = std::uint64_t (*)(const Layout&, const PairBinning&, std::size_t, std::size_t, double*, PairBatch&);

PassFn choose_pass(const PairBinning& k) {
  if (k.nt <= 1) return &pair_pass<NoAngle>;
  if (k.octant) {
    switch (k.nt / 4) {
      case 1:
        return &pair_pass<OctantAngle<1>>;
      case 2:
        return &pair_pass<OctantAngle<2>>;
      case 3:
        return &pair_pass<OctantAngle<3>>;
      case 4:
        return &pair_pass<OctantAngle<4>>;
      case 5:
        return &pair_pass<OctantAngle<5>>;
      case 6:
        return &pair_pass<OctantAngle<6>>;
      case 7:
        return &pair_pass<OctantAngle<7>>;
      default:
        return &pair_pass<OctantAngle<8>>;
    }
  }
  if (k.nt <= 8) return &pair_pass<CountedAngle<7>>;
  if (k.nt <= 16) return &pair_pass<CountedAngle<15>>;
  if (k.nt <= 32) return &pair_pass<CountedAngle<31>>;
  return &pair_pass<AtanAngle>;
}

}  // namespace

DirectCorrelator::DirectCorrelator(const CorrelationBinning& binning, int threads) : binning_(binning), pb_(binning) {
  threads_ = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  hist_.resize(static_cast<std::size_t>(threads_));
}

DirectCorrelator::~DirectCorrelator() = default;

void DirectCorrelator::compute(const ForceFrame& f, FrameHistogram& h) {
  const std::size_t nb = binning_.bins();
  h.reset(nb);
  stats_ = DirectStats{};
  const std::size_t N = f.size();
  if (f.y.size() != N || f.fx.size() != N || f.fy.size() != N) throw std::invalid_argument("ForceFrame: ragged arrays");
  check_l_max(binning_, f.box);
  const auto t_start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < N; ++i) h.norm += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
  h.grains = static_cast<double>(N);
  if (N < 2) return;

  // The lattice h = [[Lx, D],[0, Ly]], D = offset in [−Lx/2, Lx/2).
  Layout L;
  L.Lx = f.box.Lx;
  L.Ly = f.box.Ly;
  L.D = f.box.offset >= 0.5 * L.Lx ? f.box.offset - L.Lx : f.box.offset;
  L.R = binning_.l_max();
  // At most ~4 cells per grain (memory and cell_start traffic), at least one row and column.
  const double max_cells = std::max(64.0, 4.0 * static_cast<double>(N));
  L.M2 = static_cast<int>(std::clamp(std::floor(L.Ly * kRowsPerLmax / L.R), 1.0, 4096.0));
  L.M1 = static_cast<int>(
      std::clamp(std::floor(L.Lx * kColumnsPerLmax / L.R), 1.0, std::max(1.0, std::floor(max_cells / L.M2))));
  L.row_h = L.Ly / L.M2;
  L.cols_per_u = L.M1 / L.Lx;
  // Rows above whose lower edge can be within ℓ_max (the pass stops earlier when out of reach).
  L.n2 = static_cast<int>(std::ceil(L.R / L.row_h)) + 1;
  stats_.cells_x = L.M1;
  stats_.cells_y = L.M2;
  stats_.stencil_x = static_cast<int>(std::ceil(L.R * L.cols_per_u));
  stats_.stencil_y = L.n2;
  const auto M1 = static_cast<std::size_t>(L.M1);
  const std::size_t ncell = M1 * static_cast<std::size_t>(L.M2);

  // Fractional coordinates, cells, counting sort.
  cell_of_.resize(N);
  s1_.resize(N);
  s2_.resize(N);
  double* s1 = s1_.data();
  double* s2 = s2_.data();
  for (std::size_t i = 0; i < N; ++i) {
    double b2 = f.y[i] / L.Ly;
    double b1 = (f.x[i] - L.D * b2) / L.Lx;
    b1 -= std::floor(b1);
    b2 -= std::floor(b2);
    if (b1 >= 1.0) b1 = 0.0;
    if (b2 >= 1.0) b2 = 0.0;
    s1[i] = b1;
    s2[i] = b2;
    const int c1 = std::min(L.M1 - 1, static_cast<int>(b1 * L.M1));
    const int c2 = std::min(L.M2 - 1, static_cast<int>(b2 * L.M2));
    cell_of_[i] = c2 * L.M1 + c1;
  }
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < N; ++i) ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  // Grains into their cells' slots, in input order within a cell (sequential reads, scattered
  // writes: at 10⁵ grains a gather through a permutation missed the cache on every read).
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  // Padded by kLanes zeros: the kernel reads up to kLanes − 1 grains past a run's end.
  for (auto* v : {&X_, &Y_, &FX_, &FY_}) {
    v->resize(N + kLanes);
    std::fill(v->begin() + static_cast<std::ptrdiff_t>(N), v->end(), 0.0);
  }
  row_of_.resize(N);
  col_of_.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(fill_[static_cast<std::size_t>(cell_of_[i])]++);
    X_[k] = L.Lx * s1[i] + L.D * s2[i];
    Y_[k] = L.Ly * s2[i];
    FX_[k] = f.fx[i];
    FY_[k] = f.fy[i];
    row_of_[k] = cell_of_[i] / L.M1;
    col_of_[k] = cell_of_[i] % L.M1;
  }
  L.X = X_.data();
  L.Y = Y_.data();
  L.FX = FX_.data();
  L.FY = FY_.data();
  L.cell_start = cell_start_.data();
  row_dlo_.resize(static_cast<std::size_t>(L.M2));
  row_dhi_.resize(static_cast<std::size_t>(L.M2));
  for (int r = 0; r < L.M2; ++r) {
    const double d0 = L.D * r / L.M2, d1 = L.D * (r + 1) / L.M2;
    row_dlo_[static_cast<std::size_t>(r)] = std::min(d0, d1);
    row_dhi_[static_cast<std::size_t>(r)] = std::max(d0, d1);
  }
  L.row_dlo = row_dlo_.data();
  L.row_dhi = row_dhi_.data();
  L.row_of = row_of_.data();
  L.col_of = col_of_.data();

  // Threads take equal contiguous ranges of the sorted grains (the work per grain is its
  // neighbourhood's, nearly uniform; whole rows per thread would leave a thread idle when the
  // box has only a few rows). Each thread gets ≥ 5·10⁴ expected pairs (~0.2 ms): handing work
  // to a helper and waiting for it costs tens of µs, and 10³ grains at 5σ (4·10⁴ pairs, 0.15 ms)
  // were slower on two threads than on one; a simulated 6171-grain frame at 5σ (1.5·10⁵ pairs)
  // gained up to 1.5× (bench_corr). The count depends on the frame alone, so results stay
  // deterministic for a given --threads.
  const double expected_pairs =
      0.5 * static_cast<double>(N) * static_cast<double>(N) * std::numbers::pi * L.R * L.R / (L.Lx * L.Ly);
  const int T = static_cast<int>(std::clamp(std::floor(expected_pairs / 5e4), 1.0, static_cast<double>(threads_)));
  stats_.threads = T;
  const PassFn pass = choose_pass(pb_);
  std::vector<std::uint64_t> cand(static_cast<std::size_t>(T), 0);
  std::vector<double> busy(static_cast<std::size_t>(T), 0.0);
  const auto t_setup = std::chrono::steady_clock::now();
  const std::function<void(int)> work = [&](int t) {
    if (t >= T) return;
    const auto t0 = std::chrono::steady_clock::now();
    auto& hist = hist_[static_cast<std::size_t>(t)];
    hist.assign(2 * (nb + 8), 0.0);
    auto batch = std::make_unique<PairBatch>();
    const std::size_t i0 = N * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
    const std::size_t i1 = N * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
    cand[static_cast<std::size_t>(t)] = pass(L, pb_, i0, i1, hist.data(), *batch);
    busy[static_cast<std::size_t>(t)] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (T == 1) {
    work(0);
  } else {
    if (!helpers_) helpers_ = std::make_unique<support::WorkerTeam>(threads_);
    helpers_->run(work);
  }
  const auto t_joined = std::chrono::steady_clock::now();
  for (int t = 0; t < T; ++t) {
    const auto& hist = hist_[static_cast<std::size_t>(t)];
    for (std::size_t k = 0; k < nb; ++k) {
      h.pair_sum[k] += hist[2 * k];
      h.pair_count[k] += hist[2 * k + 1];
    }
    stats_.candidates += cand[static_cast<std::size_t>(t)];
  }
  double inr = 0.0;
  for (double c : h.pair_count) inr += c;
  stats_.in_range = static_cast<std::uint64_t>(inr);
  const auto t_end = std::chrono::steady_clock::now();
  stats_.setup_seconds = std::chrono::duration<double>(t_setup - t_start).count();
  stats_.pass_seconds = std::chrono::duration<double>(t_joined - t_setup).count();
  stats_.reduce_seconds = std::chrono::duration<double>(t_end - t_joined).count();
  stats_.busy_max = *std::max_element(busy.begin(), busy.end());
  stats_.busy_min = *std::min_element(busy.begin(), busy.end());
}

void brute_force_histogram(const ForceFrame& f, const CorrelationBinning& binning, FrameHistogram& h) {
  const PairBinning k(binning);
  h.reset(binning.bins());
  check_l_max(binning, f.box);
  const std::size_t N = f.size();
  for (std::size_t i = 0; i < N; ++i) h.norm += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
  h.grains = static_cast<double>(N);
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = i + 1; j < N; ++j) {
      const auto d = f.box.shortest_image(f.x[j] - f.x[i], f.y[j] - f.y[i]);
      const int b = pair_bin(d.x, d.y, k);
      if (b < 0) continue;
      h.pair_sum[static_cast<std::size_t>(b)] += f.fx[i] * f.fx[j] + f.fy[i] * f.fy[j];
      h.pair_count[static_cast<std::size_t>(b)] += 1.0;
    }
  }
}

}  // namespace grancorr::analyze
