#pragma once
// Synthetic binned curves with known correlation length for the ξ-estimator tests: a true curve
// sampled at bin centres, K block samples with independent Gaussian noise (GSL, through Rng), the
// mean and the block standard errors exactly as the correlation analysis would store them.
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "grancorr/analyze/stats/bootstrap.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"

namespace xi_test {

using grancorr::analyze::Curve;

struct Spec {
  double dx = 0.05;         // bin width
  double x_max = 12.0;      // last edge
  double x_first = 0.0;     // first edge
  std::size_t blocks = 16;  // K
  double noise = 0.0;       // standard deviation of the MEAN per bin (blocks get noise·sqrt(K))
  std::uint64_t seed = 1;
  double smooth = 0.0;  // > 0: block noise correlated between bins (exponential filter, in x units)
};

// x = bin centres of [x_first, x_max] in steps dx; y = mean over blocks of truth + noise.
inline Curve make_curve(const Spec& s, const std::function<double(double)>& truth) {
  Curve c;
  const auto n = static_cast<std::size_t>(std::llround((s.x_max - s.x_first) / s.dx));
  c.edges.resize(n + 1);
  for (std::size_t b = 0; b <= n; ++b) c.edges[b] = s.x_first + s.dx * static_cast<double>(b);
  c.x.resize(n);
  for (std::size_t b = 0; b < n; ++b) c.x[b] = s.x_first + s.dx * (static_cast<double>(b) + 0.5);
  grancorr::analyze::Rng rng(s.seed);
  const double block_sigma = s.noise * std::sqrt(static_cast<double>(s.blocks));
  c.blocks.assign(s.blocks, std::vector<double>(n));
  for (auto& row : c.blocks) {
    if (s.smooth > 0) {
      // AR(1) along x with unit stationary variance: correlated noise between neighbouring bins.
      const double r = std::exp(-s.dx / s.smooth);
      double z = rng.gaussian(1.0);
      for (std::size_t b = 0; b < n; ++b) {
        if (b) z = r * z + std::sqrt(1 - r * r) * rng.gaussian(1.0);
        row[b] = truth(c.x[b]) + block_sigma * z;
      }
    } else {
      for (std::size_t b = 0; b < n; ++b) row[b] = truth(c.x[b]) + (block_sigma > 0 ? rng.gaussian(block_sigma) : 0.0);
    }
  }
  c.y.assign(n, 0.0);
  for (const auto& row : c.blocks)
    for (std::size_t b = 0; b < n; ++b) c.y[b] += row[b] / static_cast<double>(s.blocks);
  if (s.noise > 0) {
    c.se = grancorr::analyze::block_standard_errors(c.blocks);
  } else {
    c.se.assign(n, 1e-9);  // noise-free: tiny errors keep every bin "significant" and usable
    c.blocks.clear();
  }
  return c;
}

inline auto exponential(double xi, double a = 1.0) {
  return [=](double l) { return a * std::exp(-l / xi); };
}
inline auto damped(double xi, double lambda, double phi, double a = 1.0) {
  return [=](double l) { return a * std::exp(-l / xi) * std::cos(2 * std::numbers::pi * l / lambda + phi); };
}
inline auto lorentzian(double xi, double s0, double bg) {
  return [=](double k) { return s0 / (1 + k * k * xi * xi) + bg; };
}

}  // namespace xi_test
