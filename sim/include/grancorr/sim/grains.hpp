#pragma once
// The grains, as a structure of arrays. Velocities are PECULIAR velocities c (SLLOD, docs/references.md,
// "Simple shear"): the lab velocity is c + γ̇ y x̂. Storing c rather than the lab velocity means a grain that
// crosses the Lees–Edwards boundary keeps its velocity unchanged, so Σ m c is untouched by wrapping.
#include <cstddef>
#include <vector>

namespace grancorr::sim {

struct Grains {
  std::vector<double> x, y;    // positions, wrapped into [−Lx/2, Lx/2) × [−Ly/2, Ly/2)
  std::vector<double> cx, cy;  // peculiar velocities
  std::vector<double> omega;   // angular velocities (stay 0 when μ = 0)
  std::vector<double> radius;
  std::vector<double> mass, inv_mass, inv_inertia;  // m = ρ π r² with ρ = 1; I = m r²/2
  std::vector<double> px, py;                       // peculiar displacement ∫c dt since the last neighbour-list build

  [[nodiscard]] std::size_t size() const noexcept { return x.size(); }

  // Sets radii and the mass properties derived from them; positions and velocities to zero.
  void resize_from_diameters(const std::vector<double>& diameter) {
    const std::size_t n = diameter.size();
    x.assign(n, 0.0);
    y.assign(n, 0.0);
    cx.assign(n, 0.0);
    cy.assign(n, 0.0);
    omega.assign(n, 0.0);
    px.assign(n, 0.0);
    py.assign(n, 0.0);
    radius.resize(n);
    mass.resize(n);
    inv_mass.resize(n);
    inv_inertia.resize(n);
    constexpr double pi = 3.14159265358979323846;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = 0.5 * diameter[i];
      radius[i] = r;
      mass[i] = pi * r * r;
      inv_mass[i] = 1.0 / mass[i];
      inv_inertia[i] = 2.0 / (mass[i] * r * r);
    }
  }
};

}  // namespace grancorr::sim
