#pragma once
// Helpers shared by the simulator tests: scenes, hand-made states, state comparisons and the
// sanitizer switch.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "grancorr/sim/contacts.hpp"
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

// A sheared flow of `grains` at packing fraction nu with friction mu; every other value of the
// scene at its default.
inline Scene flow(std::int64_t grains, double nu, double mu, std::uint64_t seed) {
  Scene s;
  s.grains = grains;
  s.packing_fraction = nu;
  s.friction = mu;
  s.seed = seed;
  return s;
}

// An unsheared frictionless gas of normal restitution e, started at T0 = 1.
inline Scene gas(std::int64_t grains, double nu, double e, std::uint64_t seed) {
  Scene s = flow(grains, nu, 0.0, seed);
  s.restitution_normal = e;
  s.shear_rate = 0.0;
  s.initial_temperature = 1.0;
  return s;
}

// Two runs that must be the same computation are at the same state, bit for bit.
inline void check_same_state(const Simulation& a, const Simulation& b) {
  CHECK(a.step_count() == b.step_count());
  CHECK(a.grains().x == b.grains().x);
  CHECK(a.grains().y == b.grains().y);
  CHECK(a.grains().cx == b.grains().cx);
  CHECK(a.grains().cy == b.grains().cy);
  CHECK(a.grains().omega == b.grains().omega);
  CHECK(a.box().offset == b.box().offset);
  CHECK(a.contacts().pn == b.contacts().pn);
  CHECK(a.observables().solver_iterations == b.observables().solver_iterations);
  CHECK(a.observables().solver_residual == b.observables().solver_residual);
  CHECK(a.observables().pressure() == b.observables().pressure());
}

// Contacts on the given grain pairs, all dormant, every other column holding the contact's number.
inline Contacts dormant_contacts(const std::vector<std::pair<int, int>>& edges) {
  Contacts c;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    c.i.push_back(edges[k].first);
    c.j.push_back(edges[k].second);
    c.slot.push_back(static_cast<int>(k));
    c.round.push_back(-1);
    for (auto* v : {&c.nx, &c.ny, &c.dist, &c.gap, &c.dy, &c.un_pre, &c.ut_pre, &c.target_n, &c.target_t, &c.arm_i,
                    &c.arm_j, &c.wnn, &c.wtt, &c.pn, &c.pt})
      v->push_back(static_cast<double>(k));
  }
  return c;
}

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
