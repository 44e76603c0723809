#pragma once
// Helpers shared by the simulator tests: hand-made states and the sanitizer switch.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "grancorr/sim/stepper.hpp"
#include "solve/solve_stats.hpp"

namespace grancorr::sim::test {

// The solve figures of two solves that must be the same computation, bit for bit.
inline void check_same_solve_stats(const SolveStats& a, const SolveStats& b) {
  CHECK(a.iterations == b.iterations);
  CHECK(a.contact_updates == b.contact_updates);
  CHECK(a.capped_clusters == b.capped_clusters);
  CHECK(a.residual == b.residual);
  CHECK(a.overlap == b.overlap);
  CHECK(a.rounds == b.rounds);
  CHECK(a.largest_cluster == b.largest_cluster);
}

// Under ASan+UBSan (CI) the long physics runs are shortened: the checks stay, the statistics are
// looser there and the tolerances say so where it matters.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif

// Two grains of the given diameters in a large box, far from every boundary.
inline Grains two_grains(double d1, double d2) {
  Grains g;
  g.resize_from_diameters({d1, d2});
  return g;
}

inline double total_kinetic_energy(const Grains& g) {
  double e = 0.0;
  for (std::size_t a = 0; a < g.size(); ++a)
    e += 0.5 * g.mass[a] * (g.cx[a] * g.cx[a] + g.cy[a] * g.cy[a]) + 0.5 * g.omega[a] * g.omega[a] / g.inv_inertia[a];
  return e;
}

}  // namespace grancorr::sim::test
