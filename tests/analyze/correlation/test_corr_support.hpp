#pragma once
// Synthetic frames for the correlation tests and benchmarks.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "grancorr/analyze/correlation/correlation_result.hpp"

namespace grancorr::test {

// N grains uniformly in the box (wrapped), forces with independent Gaussian components.
inline analyze::ForceFrame random_frame(std::size_t n, double Lx, double Ly, double offset, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-0.5 * Lx, 0.5 * Lx), uy(-0.5 * Ly, 0.5 * Ly);
  std::normal_distribution<double> g(0.0, 1.0);
  analyze::ForceFrame f;
  f.box = {Lx, Ly, offset};
  for (std::size_t i = 0; i < n; ++i) {
    f.x.push_back(ux(rng));
    f.y.push_back(uy(rng));
    f.fx.push_back(g(rng));
    f.fy.push_back(g(rng));
  }
  return f;
}

// Isolated pairs: pair centres on a square lattice of spacing `spacing` (jittered by ±jitter),
// the two grains of a pair at distance d along a random (or fixed, if angle ≥ 0) direction, with
// equal and opposite forces of random magnitude and direction.
inline analyze::ForceFrame isolated_pairs(int per_side, double spacing, double d, double offset, double angle,
                                          double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  analyze::ForceFrame f;
  const double L = per_side * spacing;
  f.box = {L, L, offset};
  for (int a = 0; a < per_side; ++a) {
    for (int b = 0; b < per_side; ++b) {
      const double cx = -0.5 * L + (a + 0.5) * spacing + jitter * (2 * u(rng) - 1);
      const double cy = -0.5 * L + (b + 0.5) * spacing + jitter * (2 * u(rng) - 1);
      const double phi = angle >= 0.0 ? angle : 2 * std::numbers::pi * u(rng);
      const double F = 0.5 + u(rng);
      const double psi = 2 * std::numbers::pi * u(rng);
      double x0 = cx - 0.5 * d * std::cos(phi), y0 = cy - 0.5 * d * std::sin(phi);
      double x1 = cx + 0.5 * d * std::cos(phi), y1 = cy + 0.5 * d * std::sin(phi);
      f.box.wrap(x0, y0);
      f.box.wrap(x1, y1);
      f.x.push_back(x0);
      f.y.push_back(y0);
      f.fx.push_back(F * std::cos(psi));
      f.fy.push_back(F * std::sin(psi));
      f.x.push_back(x1);
      f.y.push_back(y1);
      f.fx.push_back(-F * std::cos(psi));
      f.fy.push_back(-F * std::sin(psi));
    }
  }
  return f;
}

}  // namespace grancorr::test

namespace grancorr::test {

// Uniform grains with forces that are a Gaussian-smoothed white noise (kernel width a, cut at
// 4a): a smooth, positive C(ℓ) of range ~2a, for comparing the FFT with the direct method.
inline analyze::ForceFrame smooth_field_frame(std::size_t n, double L, double offset, double a, std::uint64_t seed) {
  auto f = random_frame(n, L, L, offset, seed);
  std::vector<double> fx(n, 0.0), fy(n, 0.0);
  const double cut2 = 16 * a * a;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const auto d = f.box.minimum_image(f.x[j] - f.x[i], f.y[j] - f.y[i]);
      const double r2 = d.x * d.x + d.y * d.y;
      if (r2 > cut2) continue;
      const double k = std::exp(-0.5 * r2 / (a * a));
      fx[i] += k * f.fx[j];
      fy[i] += k * f.fy[j];
    }
  f.fx = fx;
  f.fy = fy;
  return f;
}

}  // namespace grancorr::test
