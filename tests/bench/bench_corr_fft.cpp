// FFT and hybrid (direct below ℓ_s, FFT beyond) against direct: the error of C(ℓ) and of ξ (Eq. 3
// over [0, ℓ_max)) against run time, per assignment scheme, grid size and split, over the full ℓ
// range (the box limit).
// Frames: "smooth" (Gaussian-smoothed random forces, width σ, on N uniform grains: a smooth
// positive C), "pairs" (isolated equal-and-opposite pairs at distance σ: a δ-shell, the hardest
// case for a grid) and, with --trajectory, the first K frames of a simulated run (C averaged over
// the K frames, as corr does).
// Error metrics, over the n_l isotropic bins (NaN FFT bins are counted, not included):
//   L2  = sqrt(Σ (C_m − C_direct)² / Σ C_direct²)
//   max = max |C_m − C_direct| / max |C_direct|
//   xi  = |ξ_m − ξ_direct| / |ξ_direct|, ξ by Eq. 3 over the full range;
//   z   = rms over bins of (C_m − C_direct)/C_err, C_err the direct block error (several frames
//         only): below ~0.3 the method's deviation is small against the statistical error of C.
// Times are CPU seconds per frame (all threads: robust to other load on a shared machine).
// Usage: bench_corr_fft --help (options: synthetic size, binning, trajectory and frames, windows,
// grids, splits, tiling, threads).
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
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/correlation/hybrid_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"

using namespace grancorr::analyze;

namespace {
using grancorr::bench::cpu_seconds;
// Mean CPU seconds (all threads) per call of f (which handles `frames` frames), per frame.
template <class F>
double time_it(F&& f, std::size_t frames) {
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
  return (cpu_seconds() - c0) / reps / static_cast<double>(frames);
}

struct Case {
  std::string name;
  std::vector<ForceFrame> frames;
  double sigma = 1.4;
};

struct Errors {
  double l2 = 0, max = 0, xi = 0, z = std::nan("");
  int nan = 0;
};

// The frame repeated K × K on its own Lees–Edwards lattice: copies at a (Lx, 0) + b (Δ, Ly), box
// K Lx × K Ly with offset K Δ (wrapped), so (KΔ, K Ly) = K (Δ, Ly) is a lattice vector of both.
ForceFrame tiled(const ForceFrame& f, int K) {
  if (K <= 1) return f;
  ForceFrame t;
  t.box = {K * f.box.Lx, K * f.box.Ly, 0.0};
  t.box.offset = t.box.wrap_offset(K * f.box.offset);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b)
      for (std::size_t i = 0; i < f.size(); ++i) {
        double x = f.x[i] + a * f.box.Lx + b * f.box.offset, y = f.y[i] + b * f.box.Ly;
        t.box.wrap(x, y);
        t.x.push_back(x);
        t.y.push_back(y);
        t.fx.push_back(f.fx[i]);
        t.fy.push_back(f.fy[i]);
      }
  return t;
}

Errors compare(const CorrelationBinning& b, const CorrelationResult& rf, const CorrelationResult& rd) {
  Errors e;
  double s2 = 0, n2 = 0, dmax = 0, cmax = 0, z2 = 0;
  int nz = 0;
  for (int k = 0; k < b.n_l; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    cmax = std::max(cmax, std::fabs(rd.C.value[kk]));
    if (std::isnan(rf.C.value[kk])) {
      ++e.nan;
      continue;
    }
    const double d = rf.C.value[kk] - rd.C.value[kk];
    s2 += d * d;
    n2 += rd.C.value[kk] * rd.C.value[kk];
    dmax = std::max(dmax, std::fabs(d));
    if (rd.C.error[kk] > 0) {
      z2 += d * d / (rd.C.error[kk] * rd.C.error[kk]);
      ++nz;
    }
  }
  if (nz > 0) e.z = std::sqrt(z2 / nz);
  e.l2 = std::sqrt(s2 / n2);
  e.max = dmax / cmax;
  const double xid = integral_ratio(b, rd.C.value, b.n_l), xif = integral_ratio(b, rf.C.value, b.n_l);
  e.xi = std::fabs(xif - xid) / std::fabs(xid);
  return e;
}

// Runs a correlator over the case's frames. A single synthetic frame is re-offset by a tiny
// amount per call, because each frame of a sheared run has a new offset (the lag map is rebuilt).
template <class C>
CorrelationResult run(C& corr, const CorrelationBinning& b, std::vector<ForceFrame>& frames, bool shift) {
  CorrelationAccumulator a(b);
  FrameHistogram h;
  for (auto& f : frames) {
    if (shift) f.box.offset = std::fmod(f.box.offset + 1e-3, f.box.Lx);
    corr.compute(f, h);
    a.add(h);
  }
  return a.finish();
}
}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 10000;
  double sigma = 1.4;
  double dl = 0.25 * sigma;
  int ntheta = 1;
  bool quick = false;
  std::string trajectory;
  int traj_frames = 20;
  int tile = 1;
  bool hybrid_only = false, fft_only = false, compensate = true;
  int only_window = 0;  // 0: all four
  std::vector<int> grid_list;
  std::vector<double> split_list;
  int threads = 2;
  std::string window;
  CLI::App app{"FFT and hybrid against direct: error of C(l) and of xi against CPU time (docs/analyses/corr.md)",
               "bench_corr_fft"};
  app.add_option("--n", n, "synthetic grains")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--dl", dl, "bin width in |l| (scaled by the run's mean diameter / 1.4 for --trajectory)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--ntheta", ntheta, "angle bins")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--quick", quick, "fewer grids, windows and splits");
  app.add_option("--trajectory", trajectory, "a grancorr-sim run: its first --frames frames instead of synthetic ones")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", traj_frames, "frames of --trajectory")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--hybrid-only", hybrid_only, "only the hybrid rows");
  app.add_flag("--fft-only", fft_only, "only the plain FFT rows");
  app.add_flag("!--no-compensate", compensate, "no window compensation");
  app.add_option("--window", window, "only this assignment window")->check(CLI::IsMember({"ngp", "cic", "tsc", "pcs"}));
  app.add_option("--grids", grid_list, "grid sizes M (comma-separated)")->delimiter(',');
  app.add_option("--splits", split_list, "hybrid splits in mean diameters (comma-separated)")->delimiter(',');
  app.add_option("--tile", tile,
                 "each trajectory frame tiled K x K on its sheared lattice (cost at K^2 times the grains)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "threads of every method (times are CPU seconds of all threads)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  if (auto code = grancorr::bench::parse(app, argc, argv)) return *code;
  for (int p = 1; p <= 4; ++p)
    if (window == assignment_name(static_cast<Assignment>(p))) only_window = p;
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  const double density = 0.8 / (std::numbers::pi * sigma * sigma / 4.0);
  const double L = std::sqrt(static_cast<double>(n) / density);
  std::printf("# %s\n# l_max = box limit, dl = %.3g, ntheta = %d, %d thread(s); CPU seconds per frame (all threads)\n",
              cmd.c_str(), dl, ntheta, threads);
  std::vector<Case> cases;
  if (trajectory.empty()) {
    cases.push_back({"smooth", {grancorr::test::smooth_field_frame(n, L, 0.3 * L, sigma, 3)}, sigma});
    const int side = static_cast<int>(std::sqrt(static_cast<double>(n) / 2.0));
    cases.push_back(
        {"pairs", {grancorr::test::isolated_pairs(side, L / side, sigma, 0.3 * L, -1.0, 0.2 * L / side, 4)}, sigma});
  } else {
    FrameNeeds needs;
    needs.force = true;
    needs.contacts = true;
    FrameSource src({trajectory}, FrameSelection::parse("0:" + std::to_string(traj_frames)), needs);
    Case c{"trajectory " + trajectory, {}, 0.0};
    for (std::size_t k = 0; k < src.size(); ++k) {
      const Frame fr = src.load(k);
      c.frames.push_back(tiled(make_force_frame(fr.box, fr.position, fr.force, fr.contacts.pair), tile));
    }
    const auto& d = src.run(0).diameter();
    for (double x : d) c.sigma += x;
    c.sigma /= static_cast<double>(d.size());
    cases.push_back(std::move(c));
  }
  for (auto& c : cases) {
    double limit = 1e300, grains = 0;
    for (const auto& f : c.frames) {
      limit = std::min(limit, f.box.max_unique_separation());
      grains += static_cast<double>(f.size()) / static_cast<double>(c.frames.size());
    }
    const bool shift = c.frames.size() == 1;
    const auto b = CorrelationBinning::make(limit, trajectory.empty() ? dl : dl * c.sigma / sigma, ntheta);
    DirectCorrelator d(b, threads);
    auto timing = c.frames;  // re-offset copy for timing; the comparisons use the frames as they are
    const auto rd = run(d, b, c.frames, false);
    const double td = time_it([&] { run(d, b, timing, shift); }, c.frames.size());
    std::printf("\n## frame(s) '%s': %zu frame(s), %.0f contacting grains, box %.1f x %.1f, l_max %.4g, dl %.4g\n",
                c.name.c_str(), c.frames.size(), grains, c.frames[0].box.Lx, c.frames[0].box.Ly, b.l_max(), b.dl);
    std::printf("## direct %.4g s per frame, xi(Eq. 3) = %.5g\n", td, integral_ratio(b, rd.C.value, b.n_l));
    std::printf("# %-6s %-4s %2s %5s %6s %10s %10s %10s %7s %9s %8s %4s\n", "method", "win", "il", "M", "split/sigma",
                "err L2", "err max", "err xi", "z", "cpu_s", "speedup", "nan");
    auto row = [&](const char* method, const FftOptions& o, double split, const CorrelationResult& rf, double tf) {
      const auto e = compare(b, rf, rd);
      std::printf("  %-6s %-4s %2d %5d %6.2f %10.3e %10.3e %10.3e %7.3f %9.4g %8.1f %4d\n", method,
                  assignment_name(o.assignment), o.interlace ? 1 : 0, o.grid, split / c.sigma, e.l2, e.max, e.xi, e.z,
                  tf, td / tf, e.nan);
      std::fflush(stdout);
    };
    // FFT over the whole range.
    const std::vector<int> grids = !grid_list.empty() ? grid_list
                                   : quick            ? std::vector<int>{256, 1024}
                                                      : std::vector<int>{128, 256, 512, 1024};
    for (int p = 1; p <= (hybrid_only ? 0 : 4); ++p)
      for (bool il : {false, true})
        for (int M : grids) {
          if (only_window && p != only_window) continue;
          if (quick && il && p != 3) continue;
          FftOptions o;
          o.grid = M;
          o.assignment = static_cast<Assignment>(p);
          o.interlace = il;
          o.compensate = compensate;
          o.threads = threads;
          FftCorrelator fc(b, o);
          const auto rf = run(fc, b, c.frames, false);
          row("fft", o, 0.0, rf, time_it([&] { run(fc, b, timing, shift); }, c.frames.size()));
        }
    // Hybrid: direct below the split (in σ), FFT beyond, at the default grid for the split
    // (hybrid_grid) and at half and twice that.
    const std::vector<double> splits = !split_list.empty() ? split_list
                                       : quick             ? std::vector<double>{3.0, 5.0}
                                                           : std::vector<double>{2.0, 3.0, 5.0, 8.0};
    for (int p = 1; p <= (fft_only ? 0 : 4); ++p)
      for (bool il : {false, true})
        for (double s : splits) {
          if (il && p != 3) continue;
          if (only_window && p != only_window) continue;
          const double split = s * c.sigma;
          const int M0 = hybrid_grid(b, c.frames[0].box, split);
          const std::vector<int> hgrids = !grid_list.empty() ? grid_list : std::vector<int>{M0 / 2, M0, 2 * M0};
          for (int M : hgrids) {
            if (quick && grid_list.empty() && M != M0) continue;
            FftOptions o;
            o.grid = M;
            o.assignment = static_cast<Assignment>(p);
            o.interlace = il;
            o.compensate = compensate;
            o.threads = threads;
            HybridCorrelator hc(b, split, o, 2);
            const auto rf = run(hc, b, c.frames, false);
            row(M == M0 ? "hybrid" : "hyb", o, split, rf, time_it([&] { run(hc, b, timing, shift); }, c.frames.size()));
          }
        }
  }
  return 0;
}
