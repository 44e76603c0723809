// End-to-end input for `grancorr-analyze corr`: writes a synthetic trajectory of N grains and T
// frames through formats::TrajectoryWriter (uniform positions at the density of ν = 0.80 discs of
// σ = 1.4, Gaussian forces, every grain in one contact; positions, forces and contacts only), then
// prints the command to time. Usage: bench_corr_e2e FILE [N=10000] [T=500]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <random>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_corr_e2e FILE [N] [T]\n");
    return 2;
  }
  const int n = argc > 2 ? std::atoi(argv[2]) : 10000;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 500;
  try {
    namespace f = grancorr::formats;
    const double sigma = 1.4;
    const double L = std::sqrt(n / (0.8 / (std::numbers::pi * sigma * sigma / 4.0)));
    f::RunDescription run;
    run.Lx = run.Ly = L;
    run.diameter.assign(static_cast<std::size_t>(n), sigma);
    run.mass.assign(static_cast<std::size_t>(n), 1.0);
    run.parameters["grain_count"] = std::int64_t{n};
    f::WriterOptions opt;
    opt.elements = static_cast<unsigned>(f::Element::force) | static_cast<unsigned>(f::Element::contacts);
    const auto t0 = std::chrono::steady_clock::now();
    f::TrajectoryWriter w(argv[1], run, opt);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-0.5 * L, 0.5 * L);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int t = 0; t < frames; ++t) {
      f::FrameData fr;
      fr.step = t;
      fr.time = 0.01 * t;
      fr.offset = std::fmod(0.01 * L * t, L);
      for (int i = 0; i < n; ++i) {
        fr.position.push_back(u(rng));
        fr.position.push_back(u(rng));
        fr.force.push_back(g(rng));
        fr.force.push_back(g(rng));
      }
      for (int i = 0; i + 1 < n; i += 2) {
        fr.pair.push_back(i);
        fr.pair.push_back(i + 1);
        fr.normal.push_back(1.0);
        fr.normal.push_back(0.0);
        fr.force_normal.push_back(1.0);
      }
      w.append(fr);
    }
    w.close();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("# wrote %s: %d grains, %d frames, L = %.1f, in %.1f s\n", argv[1], n, frames, L, s);
    std::printf("# time it: time grancorr-analyze corr %s --method direct -o RESULTS.h5 --json\n", argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_corr_e2e: %s\n", e.what());
    return 2;
  }
  return 0;
}
