#include "grancorr/analyze/correlation/correlation_method.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "grancorr/analyze/correlation/hybrid_correlation.hpp"
#include "grancorr/formats/names.hpp"

namespace grancorr::analyze {

namespace {
constexpr formats::Named<CorrelationMethod> method_names[] = {
    {"direct", CorrelationMethod::direct}, {"fft", CorrelationMethod::fft}, {"hybrid", CorrelationMethod::hybrid}};
}  // namespace

const char* method_name(CorrelationMethod m) noexcept { return formats::name_of(method_names, m).data(); }

namespace {
// CPU-second model of one FFT pass (see choose_method) on an M × M grid.
double fft_cost(double grains, int grid, const FftOptions& fft, double T) {
  // 3 (6 interlaced) forward + 2 inverse transforms at ~0.5 ns × M² log2 M² each, the k-space
  // pass with the self-pair stencils ~ (2p+1) × 4 ns per mode (× 2 interlaced), the lag map ~ 10 ns
  // per lag, deposits ~ 15 ns × p² per grain and grid; transforms and k-space pass on ≤ 2 threads.
  const double M2 = static_cast<double>(grid) * grid;
  const int p = static_cast<int>(fft.assignment);
  const double nfft = (fft.interlace ? 6.0 : 3.0) + 2.0;
  return (nfft * 0.5e-9 * M2 * std::log2(M2) + (2 * p + 1) * 4e-9 * M2 * (fft.interlace ? 2 : 1)) / std::min(T, 2.0) +
         10e-9 * M2 + grains * p * p * 15e-9 * (fft.interlace ? 2 : 1);
}
// Direct: ≈ 1.55 distance evaluations per pair within R (rows of R/2, runs clipped to the circle)
// at ~2 ns each — 2–3.5·10⁸ pairs per CPU s in bench_corr at the default binning — plus ~0.5 µs
// per grain (sorting, stencil rows); parallel over the threads.
double direct_cost(double grains, double R, const formats::LeesEdwardsBox& box, double T) {
  const double pairs = 0.5 * grains * grains * std::numbers::pi * R * R / box.area();
  return (1.55 * pairs * 2.0e-9 + 0.5e-6 * grains) / T;
}
}  // namespace

MethodChoice choose_method(double grains, const CorrelationBinning& b, const formats::LeesEdwardsBox& box,
                           const FftOptions& fft, int requested_grid, int threads, double l_split) {
  MethodChoice c;
  c.grid = requested_grid > 0 ? requested_grid : default_grid(b, box);
  const double T = std::max(1, threads);
  // CPU-second models calibrated with tests/bench (bench_corr, bench_corr_fft, AVX-512 EPYC).
  const double R = b.l_max();
  const double pairs = 0.5 * grains * grains * std::numbers::pi * R * R / box.area();
  c.direct_seconds = direct_cost(grains, R, box, T);
  c.fft_seconds = fft_cost(grains, c.grid, fft, T);
  std::string hybrid_note;
  bool hybrid_ok = false;
  if (l_split > 0.0 && hybrid_split_bins(b, l_split) < b.n_l) {
    c.split = b.dl * hybrid_split_bins(b, l_split);
    c.hybrid_grid = requested_grid > 0 ? requested_grid : hybrid_grid(b, box, l_split);
    c.hybrid_seconds = direct_cost(grains, c.split, box, T) + fft_cost(grains, c.hybrid_grid, fft, T);
    hybrid_ok = c.hybrid_seconds * kHybridMinSpeedup <= c.direct_seconds;
    hybrid_note = fmt::format(
        "; hybrid {:.3g} s/frame (direct below {:.3g}, grid {} beyond; chosen only if >= {:g}x "
        "faster than direct)",
        c.hybrid_seconds, c.split, c.hybrid_grid, kHybridMinSpeedup);
  }
  const double spacing = std::max(box.Lx, box.Ly) / c.grid;
  const bool fft_ok = spacing <= b.dl;  // bins narrower than a grid cell would hold no lag (NaN)
  c.fft = fft_ok && c.fft_seconds < c.direct_seconds && !(hybrid_ok && c.hybrid_seconds < c.fft_seconds);
  c.hybrid = hybrid_ok && !c.fft;
  if (!fft_ok) {
    c.reason = fmt::format(
        "estimated {:.3g} s/frame direct vs {:.3g} s/frame fft, but the fft grid spacing {:.3g} (grid {}) exceeds dl = "
        "{:.3g}{}: {}",
        c.direct_seconds, c.fft_seconds, spacing, c.grid, b.dl, hybrid_note, c.method());
    return c;
  }
  c.reason = fmt::format(
      "estimated {:.3g} s/frame direct ({:.3g} pairs within l_max) vs {:.3g} s/frame fft (grid {}, {}{}, grid spacing "
      "{:.3g}, dl {:.3g}){}: {} is faster",
      c.direct_seconds, pairs, c.fft_seconds, c.grid, assignment_name(fft.assignment),
      fft.interlace ? "+interlace" : "", spacing, b.dl, hybrid_note, c.method());
  return c;
}

MethodPlan plan_method(const std::string& requested, double grains, const CorrelationBinning& b,
                       const formats::LeesEdwardsBox& box, const FftOptions& fft, int requested_grid, int threads,
                       double l_split) {
  const bool is_auto = requested == "auto";
  if (requested != "direct" && requested != "fft" && requested != "hybrid" && !is_auto)
    throw std::invalid_argument("--method '" + requested + "': expected direct, fft, hybrid or auto");
  const MethodChoice choice = choose_method(grains, b, box, fft, requested_grid, threads, l_split);
  const std::string name = is_auto ? choice.method() : requested;
  MethodPlan plan;
  plan.method = name == "hybrid" ? CorrelationMethod::hybrid
                : name == "fft"  ? CorrelationMethod::fft
                                 : CorrelationMethod::direct;
  plan.reason = is_auto ? "auto: " + choice.reason : "requested";
  plan.grid = plan.method == CorrelationMethod::hybrid
                  ? (requested_grid > 0 ? requested_grid : hybrid_grid(b, box, l_split))
                  : choice.grid;
  return plan;
}

}  // namespace grancorr::analyze
