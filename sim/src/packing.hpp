#pragma once
// Initial state: a random non-overlapping configuration at exactly ν, and a Maxwellian of
// peculiar velocities with zero total momentum.
//
// Protocol (documented in docs/physics.md): diameters uniform in [σ − Δ, σ + Δ]; square
// box with L² = Σ π d²/4 / ν (so ν is exact to rounding); uniform random positions; the radii
// are scaled by λ with λ²ν = min(ν, 0.3) and grown step by step to λ = 1. After each growth the
// overlaps are removed without events by Gauss–Seidel position projection (each overlapping
// pair is pushed apart along its normal by its overlap, shared in inverse proportion to the
// masses) until the largest overlap is below 10⁻² d while λ²ν ≤ 0.83 and 10⁻³ d above (the
// intermediate states are not the result; a loose goal saves most of the sweeps in large boxes);
// the growth factor adapts to the sweep count.
// Near jamming the growth stalls (projection alone jams at ν ≈ 0.837 for Δ = 0.26σ): when the
// growth factor falls below 10⁻⁵ the grains are shaken (Gaussian displacements of 0.05 σ), relaxed
// at λ·0.999 and grown again — an annealing that lets the packing reach ν = 0.84. Finally
// projection continues towards a strictly positive gap for every pair (target (r_i + r_j)(1 + 10⁻⁹));
// see packing.cpp for the budget and the residual overlap (≤ 10⁻³ d) allowed very near jamming.
// All randomness comes from a GSL mt19937 generator seeded with the scene seed, so a seed gives
// the same state on every machine.
#include <cstdint>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/scene.hpp"

namespace grancorr::sim {

struct PackingStats {
  std::int64_t growth_steps = 0;
  std::int64_t sweeps = 0;
  std::int64_t shakes = 0;
  double min_gap = 0.0;      // smallest gap of the final state (> 0 unless near jamming, below)
  double max_overlap = 0.0;  // max(0, −min_gap): 0 except near jamming, then ≤ 10⁻³ d
};

// Fills grains (radii, masses, positions, velocities) and the box for a validated, resolved scene.
// Throws std::runtime_error if the packing protocol cannot reach ν (ν too close to jamming).
PackingStats make_initial_state(const Scene& scene, Grains& g, formats::LeesEdwardsBox& box);

}  // namespace grancorr::sim
