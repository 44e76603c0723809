#include "grancorr/analyze/pair_correlation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include <fmt/format.h>

namespace grancorr::analyze {

PairBinning::PairBinning(const CorrelationBinning& b)
    : R2(b.l_max() * b.l_max()),
      inv_dl(1.0 / b.dl),
      nl1(b.n_l - 1),
      theta_scale(b.n_theta / std::numbers::pi),
      nt1(b.n_theta - 1),
      nt(b.n_theta),
      nb(static_cast<int>(b.bins())),
      count_angle(b.n_theta > 1 && b.n_theta <= kMaxCountedAngles) {
  // Boundary directions θ_k = kπ/nθ, k = 1..nθ−1 (unit vectors; exact at π/2 by construction).
  for (int k = 0; k < kMaxCountedAngles; ++k) bound_cos[k] = bound_sin[k] = std::numeric_limits<double>::quiet_NaN();
  for (int k = 1; k < nt && k <= kMaxCountedAngles; ++k) {
    const double t = std::numbers::pi * k / nt;
    bound_cos[k - 1] = 2 * k == nt ? 0.0 : std::cos(t);
    bound_sin[k - 1] = 2 * k == nt ? 1.0 : std::sin(t);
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
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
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

// Bin index (without the range test) of a separation with squared length r2.
template <bool Angle>
inline int bin_of(double dx, double dy, double r2, const PairBinning& k) noexcept {
  const double q = std::min(std::sqrt(r2) * k.inv_dl, k.nl1);
  int b = static_cast<int>(q) * k.nt;
  if constexpr (Angle) {
    if (k.count_angle) {
      b += counted_angle_bin(dx, dy, k);
    } else {
      const double qt = std::min(folded_angle_inline(dx, dy) * k.theta_scale, k.nt1);
      b += static_cast<int>(qt);
    }
  }
  return b;
}

// One grain (at xi, yi, already shifted by minus the image shift) against grains [0, n).
// K = 0: no angle; K > 0: the angle bin by counting K boundary directions (nθ − 1 real ones, the
// rest NaN, which never count), a compile-time count so that the inner loop unrolls and the j
// loop vectorises; K < 0: the arctangent (nθ > kMaxCountedAngles). The loop runs to n rounded up
// to a multiple of kLanes (the inputs are padded; lanes ≥ n go to the sinks), so the vector loop
// never falls into a scalar remainder: at ℓ_max = 5σ the runs are ~10–30 grains and the scalar
// remainder took half of the kernel's time (perf).
template <int K>
void kernel(const double* __restrict X, const double* __restrict Y, const double* __restrict FX,
            const double* __restrict FY, std::size_t n, double xi, double yi, double fxi, double fyi,
            const PairBinning& k, std::int32_t* __restrict idx, double* __restrict w) {
  const double R2 = k.R2, inv_dl = k.inv_dl, nl1 = k.nl1;
  const int nb = k.nb, nt = k.nt;
  double bc[K > 0 ? K : 1], bs[K > 0 ? K : 1];
  for (int b = 0; b < K; ++b) {
    bc[b] = k.bound_cos[b];
    bs[b] = k.bound_sin[b];
  }
  const std::size_t n8 = (n + kLanes - 1) / kLanes * kLanes;
  for (std::size_t j = 0; j < n8; ++j) {
    const double dx = X[j] - xi;
    const double dy = Y[j] - yi;
    const double r2 = dx * dx + dy * dy;
    int b;
    if constexpr (K > 0) {
      const bool flip = dy < 0.0 || (dy == 0.0 && dx < 0.0);
      const double ux = flip ? -dx : dx;
      const double uy = flip ? -dy : dy;
      double cnt = 0.0;  // in double: one vector type (compare + masked add)
      for (int t = 0; t < K; ++t) cnt += (bc[t] * uy - bs[t] * ux >= 0.0) ? 1.0 : 0.0;
      b = static_cast<int>(std::min(std::sqrt(r2) * inv_dl, nl1)) * nt + static_cast<int>(cnt);
    } else if constexpr (K < 0) {
      b = static_cast<int>(std::min(std::sqrt(r2) * inv_dl, nl1)) * nt +
          static_cast<int>(std::min(folded_angle_inline(dx, dy) * k.theta_scale, k.nt1));
    } else {
      b = static_cast<int>(std::min(std::sqrt(r2) * inv_dl, nl1)) * nt;
    }
    idx[j] = (r2 < R2 && j < n) ? b : nb + static_cast<int>(j & 7u);
    w[j] = fxi * FX[j] + fyi * FY[j];
  }
}

// Each bin holds kCopies interleaved {sum, count} accumulators (one cache line for 4) and
// consecutive pairs go to different copies: neighbouring grains j usually fall in the same bin,
// and a single accumulator made every add wait for the previous store (bench_corr: ~1.3× at
// ℓ_max = 5σ and at the box limit).
constexpr std::size_t kCopies = 4;

inline void scatter(const std::int32_t* idx, const double* w, std::size_t n, double* hist) {
  for (std::size_t j = 0; j < n; ++j) {
    double* h = hist + 2 * (kCopies * static_cast<std::size_t>(idx[j]) + (j & (kCopies - 1)));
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

DirectCorrelator::DirectCorrelator(const CorrelationBinning& binning, int threads)
    : binning_(binning), pb_(binning) {
  threads_ = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  hist_.resize(static_cast<std::size_t>(threads_));
}

void DirectCorrelator::compute(const ForceFrame& f, FrameHistogram& h) {
  const std::size_t nb = binning_.bins();
  h.reset(nb);
  stats_ = DirectStats{};
  const std::size_t N = f.size();
  if (f.y.size() != N || f.fx.size() != N || f.fy.size() != N) throw std::invalid_argument("ForceFrame: ragged arrays");
  check_l_max(binning_, f.box);
  for (std::size_t i = 0; i < N; ++i) h.norm += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
  h.grains = static_cast<double>(N);
  if (N < 2) return;

  // The lattice h = [[Lx, D],[0, Ly]], D = offset in [−Lx/2, Lx/2).
  const double Lx = f.box.Lx, Ly = f.box.Ly;
  const double D = f.box.offset >= 0.5 * Lx ? f.box.offset - Lx : f.box.offset;
  const double R = binning_.l_max();
  const double d1 = Lx * Ly / std::hypot(D, Ly);  // spacing of the planes s1 = const
  const double d2 = Ly;                          // spacing of the planes s2 = const
  const double area = Lx * Ly;
  // Cell width: ~25 grains per cell on average (long inner loops; the stencil rows are clipped to
  // the chord of the circle per grain, so wide cells cost little), within [R/4, R/2] (bench_corr:
  // 1.3–1.5× faster at ℓ_max = 5σ–10σ than R/4 alone, the same at 20σ).
  const double w = std::clamp(std::sqrt(25.0 * area / static_cast<double>(N)), 0.25 * R, 0.5 * R);
  const double R2 = R * R;
  const int M1 = static_cast<int>(std::clamp(std::floor(d1 / w), 1.0, 4096.0));
  const int M2 = static_cast<int>(std::clamp(std::floor(d2 / w), 1.0, 4096.0));
  const int n1 = static_cast<int>(std::ceil(M1 * R / d1 * (1.0 + 1e-12)));
  const int n2 = static_cast<int>(std::ceil(M2 * R / d2 * (1.0 + 1e-12)));
  stats_.cells_x = M1;
  stats_.cells_y = M2;
  stats_.stencil_x = n1;
  stats_.stencil_y = n2;
  const std::size_t ncell = static_cast<std::size_t>(M1) * static_cast<std::size_t>(M2);

  // Fractional coordinates, cells, counting sort.
  cell_of_.resize(N);
  std::vector<double> s1(N), s2(N);
  for (std::size_t i = 0; i < N; ++i) {
    double b2 = f.y[i] / Ly;
    double b1 = (f.x[i] - D * b2) / Lx;
    b1 -= std::floor(b1);
    b2 -= std::floor(b2);
    if (b1 >= 1.0) b1 = 0.0;
    if (b2 >= 1.0) b2 = 0.0;
    s1[i] = b1;
    s2[i] = b2;
    const int c1 = std::min(M1 - 1, static_cast<int>(b1 * M1));
    const int c2 = std::min(M2 - 1, static_cast<int>(b2 * M2));
    cell_of_[i] = c2 * M1 + c1;
  }
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < N; ++i) ++cell_start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(N);
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < N; ++i) order_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] = static_cast<std::int32_t>(i);
  }
  // Padded by kLanes zeros: the kernel reads up to kLanes − 1 grains past a run's end.
  X_.assign(N + kLanes, 0.0);
  Y_.assign(N + kLanes, 0.0);
  FX_.assign(N + kLanes, 0.0);
  FY_.assign(N + kLanes, 0.0);
  for (std::size_t k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(order_[k]);
    X_[k] = Lx * s1[i] + D * s2[i];
    Y_[k] = Ly * s2[i];
    FX_[k] = f.fx[i];
    FY_[k] = f.fy[i];
  }

  // Partition the cells among threads by grain count.
  const int T = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), std::max<std::size_t>(1, N / 256)));
  std::vector<std::size_t> cell_split(static_cast<std::size_t>(T) + 1, 0);
  {
    std::size_t c = 0;
    for (int t = 1; t < T; ++t) {
      const auto target = static_cast<std::int32_t>(N * static_cast<std::size_t>(t) / static_cast<std::size_t>(T));
      while (c < ncell && cell_start_[c + 1] <= target) ++c;
      cell_split[static_cast<std::size_t>(t)] = c;
    }
    cell_split[static_cast<std::size_t>(T)] = ncell;
  }

  std::vector<std::uint64_t> cand(static_cast<std::size_t>(T), 0);
  auto work = [&](int t) {
    auto& hist = hist_[static_cast<std::size_t>(t)];
    hist.assign(2 * kCopies * (nb + 8), 0.0);
    std::vector<std::int32_t> idx(N + kLanes);
    std::vector<double> wt(N + kLanes);
    std::uint64_t evaluated = 0;
    const int nt = binning_.n_theta;
    auto* kern = nt <= 1 ? &kernel<0> : nt <= 8 ? &kernel<7> : nt <= 16 ? &kernel<15> : nt <= 32 ? &kernel<31> : &kernel<-1>;
    for (std::size_t c = cell_split[static_cast<std::size_t>(t)]; c < cell_split[static_cast<std::size_t>(t) + 1]; ++c) {
      const auto a = static_cast<std::size_t>(cell_start_[c]);
      const auto b = static_cast<std::size_t>(cell_start_[c + 1]);
      if (a == b) continue;
      const int c1 = static_cast<int>(c % static_cast<std::size_t>(M1));
      const int c2 = static_cast<int>(c / static_cast<std::size_t>(M1));
      for (int o2 = 0; o2 <= n2; ++o2) {
        const std::int64_t row = c2 + o2;
        const std::int64_t m2 = floor_div(row, M2);
        const std::int64_t rr = row - m2 * M2;
        // The target row, unwrapped: s2 ∈ [row/M2, (row+1)/M2); its cells' x extent depends on s2.
        const double s2lo = static_cast<double>(row) / M2, s2hi = static_cast<double>(row + 1) / M2;
        const double dlo = std::min(D * s2lo, D * s2hi), dhi = std::max(D * s2lo, D * s2hi);
        const double sx2 = static_cast<double>(m2) * D;
        const double sy = static_cast<double>(m2) * Ly;
        const std::int64_t lo_st = c1 + (o2 == 0 ? 0 : -n1);
        const std::int64_t hi_st = c1 + n1;
        for (std::size_t i = a; i < b; ++i) {
          // Clip the stencil row to the chord of the ℓ_max circle: a grain of the row is at least
          // dy_min above grain i, so |dx| ≤ sqrt(R² − dy_min²). Only shrinks the visited set, and
          // keeps every pair within R (the test suite compares with the O(N²) reference).
          const double dy_min = o2 == 0 ? 0.0 : std::max(0.0, Ly * s2lo - Y_[i]);
          const double c2sq = R2 - dy_min * dy_min;
          if (c2sq < 0.0) continue;
          const double chord = std::sqrt(c2sq) * (1.0 + 1e-12) + 1e-12 * Lx;
          const auto col_lo = std::max<std::int64_t>(
              lo_st, static_cast<std::int64_t>(std::ceil((X_[i] - chord - dhi) * M1 / Lx)) - 1);
          const auto col_hi =
              std::min<std::int64_t>(hi_st, static_cast<std::int64_t>(std::floor((X_[i] + chord - dlo) * M1 / Lx)));
          // Row 0 always starts at the own cell (pairs j > i in it), whatever rounding says.
          std::int64_t col = o2 == 0 ? c1 : col_lo;
          while (col <= col_hi) {
            const std::int64_t m1 = floor_div(col, M1);
            const std::int64_t rc0 = col - m1 * M1;
            const std::int64_t last = std::min<std::int64_t>(col_hi, (m1 + 1) * M1 - 1);
            const std::int64_t rc1 = last - m1 * M1;
            const bool own = (o2 == 0 && col == c1);  // the segment that starts with the own cell
            const auto ja0 = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(rr * M1 + rc0)]);
            const auto jb = static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(rr * M1 + rc1 + 1)]);
            const double sx = static_cast<double>(m1) * Lx + sx2;
            col = last + 1;
            const std::size_t ja = own ? i + 1 : ja0;
            if (ja >= jb) continue;
            const std::size_t n = jb - ja;
            kern(X_.data() + ja, Y_.data() + ja, FX_.data() + ja, FY_.data() + ja, n, X_[i] - sx, Y_[i] - sy, FX_[i],
                 FY_[i], pb_, idx.data(), wt.data());
            scatter(idx.data(), wt.data(), n, hist.data());
            evaluated += n;
          }
        }
      }
    }
    cand[static_cast<std::size_t>(t)] = evaluated;
  };
  if (T == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < T; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
  }
  for (int t = 0; t < T; ++t) {
    const auto& hist = hist_[static_cast<std::size_t>(t)];
    for (std::size_t k = 0; k < nb; ++k) {
      for (std::size_t c = 0; c < kCopies; ++c) {
        h.pair_sum[k] += hist[2 * (kCopies * k + c)];
        h.pair_count[k] += hist[2 * (kCopies * k + c) + 1];
      }
    }
    stats_.candidates += cand[static_cast<std::size_t>(t)];
  }
  double inr = 0.0;
  for (double c : h.pair_count) inr += c;
  stats_.in_range = static_cast<std::uint64_t>(inr);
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
