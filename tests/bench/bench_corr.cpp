// Direct C(ℓ,θ): pair evaluations per second on 1 and 2 threads, N = 10³..10⁵, ℓ_max from 5σ to the
// box limit. Grains uniform at the number density of ν = 0.80 discs of diameter σ = 1.4, a sheared
// box (Δ = 0.3 Lx), nθ = 16, dℓ = σ/20. "pairs/s" counts unordered pairs within ℓ_max (what
// Corrfunc reports); "evals" counts distance evaluations (the kernel's work, including the
// cell-list overhead). Rates per wall-clock second and per CPU-second (all threads): the latter
// is the per-core figure, robust to other load on the machine.
// Usage: bench_corr [--quick] [--max-seconds S] [--n N] [--lmax-sigma X] [--ntheta K]
// (--n and --lmax-sigma run that one configuration; the box limit if X exceeds it).
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "../analyze/test_corr_support.hpp"
#include "grancorr/analyze/pair_correlation.hpp"

using namespace grancorr::analyze;

namespace {
// CPU seconds of the whole process (all threads): on a shared machine the wall clock includes
// time the benchmark was not running; pairs per CPU-second is the per-core rate.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  double max_seconds = 20.0;  // skip configurations whose estimated time exceeds this
  int only_n = 0, ntheta = 16;
  double only_lmax = 0.0;  // in units of sigma
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    if (!std::strcmp(argv[i], "--max-seconds") && i + 1 < argc) max_seconds = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--n") && i + 1 < argc) only_n = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--lmax-sigma") && i + 1 < argc) only_lmax = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--ntheta") && i + 1 < argc) ntheta = std::atoi(argv[++i]);
  }
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  const double sigma = 1.4, nu = 0.80;
  const double density = nu / (std::numbers::pi * sigma * sigma / 4.0);
  std::printf("# %s\n", cmd.c_str());
  std::fflush(stdout);
  std::printf("# direct C(l,theta): uniform grains, density %.4f (nu = %.2f, sigma = %.1f), offset 0.3 Lx, ntheta %d, dl = sigma/20\n",
              density, nu, sigma, ntheta);
  std::printf("# %7s %8s %7s %2s %10s %10s %8s %8s %10s %12s %12s\n", "N", "L", "lmax", "T", "pairs", "evals", "wall_s",
              "cpu_s", "pairs/s", "pairs/cpu_s", "evals/cpu_s");
  std::vector<int> sizes = quick ? std::vector<int>{1000, 10000} : std::vector<int>{1000, 10000, 100000};
  if (only_n > 0) sizes = {only_n};
  double rate_guess = 2e8;  // updated from measurements, for skipping
  for (int n : sizes) {
    const double L = std::sqrt(n / density);
    auto f = grancorr::test::random_frame(static_cast<std::size_t>(n), L, L, 0.3 * L, 42);
    const double limit = f.box.max_unique_separation();
    std::vector<double> lmaxes = {5 * sigma, 20 * sigma, limit};
    if (only_lmax > 0.0) lmaxes = {std::min(only_lmax * sigma, limit)};
    for (double lm : lmaxes) {
      if (lm > limit) continue;
      const auto b = CorrelationBinning::make(lm, sigma / 20, ntheta);
      for (int T : {1, 2}) {
        const double est_pairs = 0.5 * n * static_cast<double>(n) * std::numbers::pi * lm * lm / (L * L);
        if (est_pairs / rate_guess > max_seconds * T) {
          std::printf("  %7d %9.1f %8.2f %3d   skipped (estimated %.0f s > --max-seconds %.0f)\n", n, L, lm, T,
                      est_pairs / (rate_guess * T), max_seconds);
          continue;
        }
        DirectCorrelator d(b, T);
        FrameHistogram h;
        d.compute(f, h);  // warm-up (allocations)
        int reps = 0;
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        double el = 0.0;
        do {
          d.compute(f, h);
          ++reps;
          el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        } while (el < 0.5 && reps < 50);
        const double s = el / reps;
        const double cs = (cpu_seconds() - c0) / reps;
        const auto& st = d.last_stats();
        const double pr = static_cast<double>(st.in_range) / s;
        if (T == 1) rate_guess = static_cast<double>(st.in_range) / cs;
        std::printf("  %7d %8.1f %7.2f %2d %10.4g %10.4g %8.4f %8.4f %10.4g %12.4g %12.4g\n", n, L, lm, T,
                    static_cast<double>(st.in_range), static_cast<double>(st.candidates), s, cs, pr,
                    static_cast<double>(st.in_range) / cs, static_cast<double>(st.candidates) / cs);
      }
    }
  }
  return 0;
}
