// End-to-end input for `grancorr-analyze corr`: writes a synthetic trajectory of N grains and T
// frames through formats::TrajectoryWriter (uniform positions at the density of ν = 0.80 discs of
// σ = 1.4, Gaussian forces, every grain in one contact; positions, forces and contacts only), then
// prints the command to time. Usage: bench_corr_e2e FILE [N=10000] [T=500]; --help or no argument:
// the usage (FILE must not start with '-': `--help` was once taken for a file name).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <random>
#include <string>

#include "bench_cli.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Writes a synthetic trajectory (N grains, T frames; positions, forces, contacts) for timing "
      "`grancorr-analyze corr` end to end",
      "bench_corr_e2e"};
  std::string file;
  int n = 10000, frames = 500;
  app.add_option("FILE", file, "trajectory to write (HDF5)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& v) { return v.empty() || v[0] == '-' ? std::string("FILE must not start with '-'") : ""; },
          "FILE"));
  app.add_option("N", n, "grains")->capture_default_str()->check(CLI::Range(1, 100000000));
  app.add_option("T", frames, "frames")->capture_default_str()->check(CLI::Range(1, 100000000));
  if (auto code = grancorr::bench::parse(app, argc, argv, true)) return *code;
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
    f::TrajectoryWriter w(file, run, opt);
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
    std::printf("# wrote %s: %d grains, %d frames, L = %.1f, in %.1f s\n", file.c_str(), n, frames, L, s);
    std::printf("# time it: time grancorr-analyze corr %s --method direct -o RESULTS.h5 --json\n", file.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_corr_e2e: %s\n", e.what());
    return 2;
  }
  return 0;
}
