#pragma once
// Deterministic random trajectories for the format tests: frame t's content is a function of
// (seed, t) only, so a reader can check any frame without keeping the written data.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "grancorr/formats/trajectory_writer.hpp"

namespace grancorr::test {

inline formats::RunDescription random_run(int n, double L = 20.0) {
  formats::RunDescription run;
  run.Lx = L;
  run.Ly = L;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> d(1.036, 1.764);
  for (int i = 0; i < n; ++i) {
    run.diameter.push_back(d(rng));
    run.mass.push_back(run.diameter.back() * run.diameter.back());
  }
  run.parameters["grain_count"] = std::int64_t{n};
  run.parameters["packing_fraction"] = 0.5;
  run.parameters["restitution_normal"] = 0.5;
  run.parameters["friction"] = 0.3;
  run.parameters["shear_rate"] = 1.0;
  run.parameters["time_step"] = 1e-3;
  run.parameters["command_line"] = std::string("test");
  return run;
}

inline formats::FrameData random_frame(int n, std::int64_t t, double L = 20.0, bool frictional = true) {
  std::mt19937_64 rng(1000003ULL * static_cast<std::uint64_t>(t) + 17);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  formats::FrameData f;
  f.step = 10 * t + 3;
  f.time = 1e-3 * static_cast<double>(f.step);
  f.offset = std::fmod(0.37 * static_cast<double>(t + 1), L);
  for (int i = 0; i < n; ++i) {
    f.position.push_back(L * u(rng));
    f.position.push_back(L * u(rng));
    f.velocity.push_back(u(rng));
    f.velocity.push_back(u(rng));
    f.force.push_back(100 * u(rng));
    f.force.push_back(100 * u(rng));
    if (frictional) f.angular_velocity.push_back(u(rng));
  }
  const int k = static_cast<int>(t % 5) * 3 + 1;  // varying contact count, including small ones
  for (int c = 0; c < k; ++c) {
    const auto i = static_cast<std::int32_t>(rng() % static_cast<std::uint64_t>(n));
    auto j = static_cast<std::int32_t>(rng() % static_cast<std::uint64_t>(n));
    if (j == i) j = (i + 1) % n;
    f.pair.push_back(i);
    f.pair.push_back(j);
    const double a = 6.283185307179586 * (u(rng) + 0.5);
    f.normal.push_back(std::cos(a));
    f.normal.push_back(std::sin(a));
    f.force_normal.push_back(50 * (u(rng) + 0.5));
    if (frictional) f.force_tangential.push_back(10 * u(rng));
    f.velocity_normal_pre.push_back(u(rng));
    f.velocity_tangential_pre.push_back(u(rng));
  }
  for (auto& row : f.stress)
    for (auto& s : row) s = u(rng);
  for (int s = 0; s < formats::n_scalar_observables; ++s) f.scalars[s] = std::abs(u(rng));
  f.scalars[2] = k;  // contact_count is an integer series
  f.scalars[4] = 7;  // solver_iterations
  return f;
}

// Writer options of a frictional run (the random frames' default).
inline formats::WriterOptions frictional_writer() {
  formats::WriterOptions opt;
  opt.frictional = true;
  return opt;
}

// A whole random run at `path`: n grains, frames 0 .. frames − 1, closed.
inline void write_random_run(const std::string& path, int n, int frames,
                             const formats::WriterOptions& opt = frictional_writer()) {
  formats::TrajectoryWriter w(path, random_run(n), opt);
  for (int t = 0; t < frames; ++t) w.append(random_frame(n, t, 20.0, opt.frictional));
  w.close();
}

}  // namespace grancorr::test
