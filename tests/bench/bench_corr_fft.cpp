// FFT against direct: relative L2 error of C(ℓ) and of ξ (Eq. 3 over [0, ℓ_max)) against run time,
// per assignment scheme and grid size, on one frame of N grains (default 10⁴) over the full ℓ range
// (the box limit). Two synthetic frames: "smooth" (Gaussian-smoothed random forces, width σ, on
// uniform grains: a smooth positive C) and "pairs" (isolated equal-and-opposite pairs at
// distance σ: a δ-shell, the hardest case for a grid).
// Usage: bench_corr_fft [--n N] [--dl DL] [--quick]
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "../analyze/test_corr_support.hpp"
#include "grancorr/analyze/fft_correlation.hpp"
#include "grancorr/analyze/pair_correlation.hpp"

using namespace grancorr::analyze;

namespace {
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
// Mean CPU seconds (all threads) per call: robust to other load on a shared machine.
template <class F>
double time_it(F&& f) {
  f();
  int reps = 0;
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0.0;
  do {
    f();
    ++reps;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < 0.3 && reps < 20);
  return (cpu_seconds() - c0) / reps;
}
CorrelationResult one(const CorrelationBinning& b, const FrameHistogram& h) {
  CorrelationAccumulator a(b);
  a.add(h);
  return a.finish();
}
}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 10000;
  double sigma = 1.4;
  double dl = 0.25 * sigma;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--n") && i + 1 < argc) n = static_cast<std::size_t>(std::atol(argv[++i]));
    if (!std::strcmp(argv[i], "--dl") && i + 1 < argc) dl = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--quick")) quick = true;
  }
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  const double density = 0.8 / (std::numbers::pi * sigma * sigma / 4.0);
  const double L = std::sqrt(static_cast<double>(n) / density);
  std::printf("# %s\n# N = %zu, L = %.1f, offset 0.3 L, l_max = box limit, dl = %.3g, ntheta = 1, 2 threads; times are CPU seconds per frame (both threads)\n", cmd.c_str(), n, L, dl);
  struct Case {
    const char* name;
    ForceFrame f;
  };
  std::vector<Case> cases;
  cases.push_back({"smooth", grancorr::test::smooth_field_frame(n, L, 0.3 * L, sigma, 3)});
  {
    const int side = static_cast<int>(std::sqrt(static_cast<double>(n) / 2.0));
    auto p = grancorr::test::isolated_pairs(side, L / side, sigma, 0.3 * L, -1.0, 0.2 * L / side, 4);
    cases.push_back({"pairs", p});
  }
  for (auto& c : cases) {
    const auto b = CorrelationBinning::make(c.f.box.max_unique_separation(), dl, 1);
    DirectCorrelator d(b, 2);
    FrameHistogram hd;
    const double td = time_it([&] { d.compute(c.f, hd); });
    const auto rd = one(b, hd);
    const double xid = integral_ratio(b, rd.C.value, b.n_l);
    std::printf("\n## frame '%s': direct %.4f s, xi(Eq. 3) = %.5g\n", c.name, td, xid);
    std::printf("# %-4s %4s %5s %10s %10s %10s %9s %8s %6s\n", "win", "il", "M", "err C", "err C_pair", "err xi", "cpu_s",
                "speedup", "nan");
    const std::vector<int> grids = quick ? std::vector<int>{128, 512} : std::vector<int>{128, 256, 512, 1024};
    for (int p = 1; p <= 4; ++p)
      for (bool il : {false, true})
        for (int M : grids) {
          FftOptions o;
          o.grid = M;
          o.assignment = static_cast<Assignment>(p);
          o.interlace = il;
          o.threads = 2;
          FftCorrelator fc(b, o);
          FrameHistogram hf;
          // Each frame of a sheared run has a new offset: time with the lag map rebuilt.
          double off = c.f.box.offset;
          auto g = c.f;
          const double tf = time_it([&] {
            off = std::fmod(off + 1e-3, g.box.Lx);
            g.box.offset = off;
            fc.compute(g, hf);
          });
          fc.compute(c.f, hf);
          const auto rf = one(b, hf);
          double e = 0, nn = 0, ep = 0, np = 0;
          int nan = 0;
          for (int k = 0; k < b.n_l; ++k) {
            const auto kk = static_cast<std::size_t>(k);
            if (std::isnan(rf.C.value[kk])) {
              ++nan;
              continue;
            }
            e += std::pow(rf.C.value[kk] - rd.C.value[kk], 2);
            nn += std::pow(rd.C.value[kk], 2);
            if (!std::isnan(rd.C_pair.value[kk]) && !std::isnan(rf.C_pair.value[kk])) {
              ep += std::pow(rf.C_pair.value[kk] - rd.C_pair.value[kk], 2);
              np += std::pow(rd.C_pair.value[kk], 2);
            }
          }
          const double xif = integral_ratio(b, rf.C.value, b.n_l);
          std::printf("  %-4s %4d %5d %10.3e %10.3e %10.3e %9.4f %8.1f %6d\n", assignment_name(o.assignment), il ? 1 : 0, M,
                      std::sqrt(e / nn), std::sqrt(ep / np), std::fabs(xif - xid) / std::fabs(xid), tf, td / tf, nan);
        }
  }
  return 0;
}
