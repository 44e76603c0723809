// Direct C(ℓ,θ): pair rates on 1 and 2 threads, N = 10³..10⁵, ℓ_max = 5σ, 20σ and the box limit.
// Grains uniform at the number density of ν = 0.80 discs of diameter σ = 1.4, a sheared box
// (Δ = 0.3 Lx), or one frame of a simulated run (--trajectory: its contacting grains, σ = the mean
// diameter); nθ = 16, dℓ = σ/20 by default. "pairs" counts unordered pairs within ℓ_max (what
// Corrfunc reports); "evals" counts distances evaluated (the candidates of the cell lists).
// Each configuration is repeated for ≥ 0.5 s: pairs/cpu_s = pairs over the mean CPU time per frame
// of the whole process (all threads; the per-core figure, less sensitive to other load), best/s =
// pairs over the fastest single frame's wall time, speedup = best wall time on 1 thread over that
// on 2 (a shared machine spreads the mean wall time, the best rep shows what the code does). The
// bracket splits the best rep's wall time: serial set-up, pair pass (of which the longest thread;
// min/max its balance), reduction.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "../analyze/correlation/test_corr_support.hpp"
#include "bench_clock.hpp"
#include "bench_cli.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"

using namespace grancorr::analyze;

namespace {

using grancorr::bench::cpu_seconds;  // of the whole process (all threads)

struct Timing {
  double pairs = 0, evals = 0, cpu = 0, wall_mean = 0, wall_best = 1e300;
  int reps = 0, threads_used = 0;
  DirectStats best;  // of the fastest rep
};

Timing time_direct(const ForceFrame& f, const CorrelationBinning& b, int threads) {
  DirectCorrelator d(b, threads);
  FrameHistogram h;
  d.compute(f, h);  // warm-up (allocations)
  Timing t;
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0.0;
  do {
    const auto s = std::chrono::steady_clock::now();
    d.compute(f, h);
    const auto e = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(e - s).count();
    if (wall < t.wall_best) {
      t.wall_best = wall;
      t.best = d.last_stats();
    }
    ++t.reps;
    el = std::chrono::duration<double>(e - t0).count();
  } while ((el < 0.5 || t.reps < 3) && t.reps < 200);
  t.cpu = (cpu_seconds() - c0) / t.reps;
  t.wall_mean = el / t.reps;
  t.pairs = static_cast<double>(d.last_stats().in_range);
  t.evals = static_cast<double>(d.last_stats().candidates);
  t.threads_used = d.last_stats().threads;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Direct C(l,theta) pair rates on 1 and 2 threads (table in docs/analyses/corr.md)", "bench_corr"};
  bool quick = false;
  double max_seconds = 20.0;
  int only_n = 0, ntheta = 16, frame = 0;
  double only_lmax = 0.0;
  std::string trajectory;
  app.add_flag("--quick", quick, "N = 10^3 and 10^4 only");
  app.add_option("--max-seconds", max_seconds, "skip configurations estimated to take longer per frame (s)")
      ->capture_default_str();
  app.add_option("--n", only_n, "run this number of synthetic grains only");
  app.add_option("--lmax-sigma", only_lmax, "run this l_max only, in units of sigma (the box limit if larger)");
  app.add_option("--ntheta", ntheta, "angle bins")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--trajectory", trajectory, "a grancorr-sim run: time one of its frames instead")
      ->check(CLI::ExistingFile);
  app.add_option("--frame", frame, "frame index of --trajectory")->capture_default_str()->check(CLI::NonNegativeNumber);
  if (auto code = grancorr::bench::parse(app, argc, argv)) return *code;

  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  std::printf("# %s\n", cmd.c_str());
  struct Case {
    std::string name;
    ForceFrame f;
    double sigma;
  };
  std::vector<Case> cases;
  double sigma = 1.4;
  if (!trajectory.empty()) {
    FrameNeeds needs;
    needs.force = true;
    needs.contacts = true;
    FrameSource src({trajectory}, FrameSelection::parse(std::to_string(frame) + ":" + std::to_string(frame + 1)),
                    needs);
    const Frame fr = src.load(0);
    const auto& d = src.run(0).diameter();
    sigma = 0.0;
    for (double x : d) sigma += x;
    sigma /= static_cast<double>(d.size());
    cases.push_back({"simulated", make_force_frame(fr.box, fr.position, fr.force, fr.contacts.pair), sigma});
    std::printf("# frame %d of %s: %zu contacting grains, box %.1f x %.1f, offset %.2f, mean diameter %.3f\n", frame,
                trajectory.c_str(), cases.back().f.size(), fr.box.Lx, fr.box.Ly, fr.box.offset, sigma);
  } else {
    const double nu = 0.80;
    const double density = nu / (std::numbers::pi * sigma * sigma / 4.0);
    std::vector<int> sizes = quick ? std::vector<int>{1000, 10000} : std::vector<int>{1000, 10000, 100000};
    if (only_n > 0) sizes = {only_n};
    for (int n : sizes) {
      const double L = std::sqrt(n / density);
      cases.push_back({"uniform", grancorr::test::random_frame(static_cast<std::size_t>(n), L, L, 0.3 * L, 42), sigma});
    }
    std::printf("# uniform grains, density %.4f (nu = %.2f, sigma = %.1f), offset 0.3 Lx\n", density, nu, sigma);
  }
  std::printf("# ntheta %d, dl = sigma/20\n", ntheta);
  std::printf("# T = threads asked for (used: fewer below 5e4 expected pairs per thread)\n");
  std::printf("# %7s %7s %7s %4s %10s %10s %9s %9s %11s %11s %7s\n", "N", "L", "lmax", "T", "pairs", "evals", "cpu_s",
              "best_s", "pairs/cpu_s", "best/s", "speedup");
  double rate_guess = 2e8;  // pairs per second on one thread, for skipping
  for (const auto& c : cases) {
    const double limit = c.f.box.max_unique_separation();
    std::vector<double> lmaxes = {5 * c.sigma, 20 * c.sigma, limit};
    if (only_lmax > 0.0) lmaxes = {std::min(only_lmax * c.sigma, limit)};
    const auto n = static_cast<double>(c.f.size());
    for (double lm : lmaxes) {
      if (lm > limit) continue;
      const auto b = CorrelationBinning::make(lm, c.sigma / 20, ntheta);
      const double est_pairs = 0.5 * n * n * std::numbers::pi * b.l_max() * b.l_max() / (c.f.box.Lx * c.f.box.Ly);
      if (est_pairs / rate_guess > max_seconds) {
        std::printf("  %7.0f %7.1f %7.2f    skipped (estimated %.0f s per frame > --max-seconds %.0f)\n", n, c.f.box.Lx,
                    b.l_max(), est_pairs / rate_guess, max_seconds);
        continue;
      }
      double best1 = 0.0;
      for (int T : {1, 2}) {
        const Timing t = time_direct(c.f, b, T);
        if (T == 1) {
          best1 = t.wall_best;
          rate_guess = t.pairs / t.cpu;
        }
        std::printf("  %7.0f %7.1f %7.2f %2d(%d) %10.4g %10.4g %9.5f %9.5f %11.4g %11.4g", n, c.f.box.Lx, b.l_max(), T,
                    t.threads_used, t.pairs, t.evals, t.cpu, t.wall_best, t.pairs / t.cpu, t.pairs / t.wall_best);
        if (T == 2) std::printf(" %7.2f", best1 / t.wall_best);
        // Where the fastest rep's wall time went: serial set-up, threads' pair pass (the longest
        // thread; min/max = balance), start/join overhead (pass − longest thread), reduction.
        const auto& st = t.best;
        std::printf("   [setup %.0f%% pass %.0f%% (threads %.0f%%, min/max %.2f) reduce %.1f%%]",
                    100 * st.setup_seconds / t.wall_best, 100 * st.pass_seconds / t.wall_best,
                    100 * st.busy_max / t.wall_best, st.busy_min / st.busy_max, 100 * st.reduce_seconds / t.wall_best);
        std::printf("\n");
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
