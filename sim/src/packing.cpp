#include "packing.hpp"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "detect/cell_list.hpp"

namespace grancorr::sim {

namespace {

struct RngDeleter {
  void operator()(gsl_rng* r) const noexcept { gsl_rng_free(r); }
};

// One Gauss–Seidel projection sweep at radius scale λ: returns the largest relative overlap
// before correction, max (target − |d|)/target.
double project(Grains& g, const formats::LeesEdwardsBox& box, const PairList& pairs, double lambda, double margin) {
  double worst = -1.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto a = static_cast<std::size_t>(pairs.i[k]), b = static_cast<std::size_t>(pairs.j[k]);
    const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
    const double target = lambda * (g.radius[a] + g.radius[b]) * (1.0 + margin);
    const double r2 = d.x * d.x + d.y * d.y;
    if (r2 >= target * target) continue;
    const double r = std::sqrt(r2);
    const double overlap = target - r;
    worst = std::max(worst, overlap / target);
    double nx = 1.0, ny = 0.0;
    if (r > 0.0) {
      nx = d.x / r;
      ny = d.y / r;
    }
    const double wa = g.inv_mass[a] / (g.inv_mass[a] + g.inv_mass[b]), wb = 1.0 - wa;
    g.x[a] -= overlap * wa * nx;
    g.y[a] -= overlap * wa * ny;
    g.x[b] += overlap * wb * nx;
    g.y[b] += overlap * wb * ny;
    g.px[a] -= overlap * wa * nx;
    g.py[a] -= overlap * wa * ny;
    g.px[b] += overlap * wb * nx;
    g.py[b] += overlap * wb * ny;
  }
  for (std::size_t a = 0; a < g.size(); ++a) box.wrap(g.x[a], g.y[a]);
  return worst;
}

}  // namespace

PackingStats make_initial_state(const Scene& scene, Grains& g, formats::LeesEdwardsBox& box) {
  std::unique_ptr<gsl_rng, RngDeleter> rng(gsl_rng_alloc(gsl_rng_mt19937));
  gsl_rng_set(rng.get(), static_cast<unsigned long>(scene.seed));
  const auto n = static_cast<std::size_t>(scene.grains);
  std::vector<double> diameter(n);
  for (auto& d : diameter)
    d = scene.diameter_mean + scene.diameter_halfwidth * (2.0 * gsl_rng_uniform(rng.get()) - 1.0);
  g.resize_from_diameters(diameter);
  double area = 0.0;
  for (std::size_t a = 0; a < n; ++a) area += g.mass[a];  // ρ = 1: mass is area
  const double L_final = std::sqrt(area / scene.packing_fraction);
  const double nu_p = scene.packing_fraction;
  const double L = L_final;
  box = formats::LeesEdwardsBox{L, L, 0.0};
  const double d_max = scene.diameter_mean + scene.diameter_halfwidth;
  if (L_final < 3.0 * (d_max + scene.skin.value_or(0.3 * scene.diameter_mean)))
    throw std::invalid_argument("grains = " + std::to_string(scene.grains) +
                                ": too few for this packing fraction (box side below 3 diameters)");
  for (std::size_t a = 0; a < n; ++a) {
    g.x[a] = (gsl_rng_uniform(rng.get()) - 0.5) * L;
    g.y[a] = (gsl_rng_uniform(rng.get()) - 0.5) * L;
    box.wrap(g.x[a], g.y[a]);
  }

  PackingStats st;
  double lambda = std::sqrt(std::min(nu_p, 0.3) / nu_p);
  double growth = 0.02;
  const double skin = 0.2 * scene.diameter_mean;
  PairList pairs;
  auto refresh = [&](double lam) {
    find_pairs(g, box, skin, pairs, 1, lam);
    std::fill(g.px.begin(), g.px.end(), 0.0);
    std::fill(g.py.begin(), g.py.end(), 0.0);
  };
  auto moved_too_far = [&] {
    double p2 = 0.0;
    for (std::size_t a = 0; a < n; ++a) p2 = std::max(p2, g.px[a] * g.px[a] + g.py[a] * g.py[a]);
    return 2.0 * std::sqrt(p2) >= skin;
  };
  // Relaxes at scale λ until the largest relative overlap is ≤ goal; returns the sweeps used or −1.
  auto relax = [&](double lam, double margin, double goal, std::int64_t cap) -> std::int64_t {
    refresh(lam);
    for (std::int64_t s = 1; s <= cap; ++s) {
      const double worst = project(g, box, pairs, lam, margin);
      ++st.sweeps;
      if (moved_too_far()) refresh(lam);
      if (worst <= goal) return s;
    }
    return -1;
  };
  // Growth stages up to a radius scale with λ²ν ≤ kLooseUpTo stop at a largest overlap of
  // loose_goal, above it at stage_goal. Why: the intermediate states are not the result, only the
  // last stages and the final projection are, and Gauss–Seidel projection converges more slowly
  // the larger the box: with 10⁻³ everywhere, 10⁴ grains at ν = 0.8 needed 111 growth stages
  // (most at the 400-sweep cap, each failure halving the growth) and 15.8 CPU s, with 10⁻² below
  // 0.83 18 stages and 5.3 s. Near jamming (the shaking regime above ~0.835) a loose stage left
  // deeper jams that the shaking could not always undo (measured at 0.84, loose everywhere: 2 of
  // 8 packings failed), so there the goal stays 10⁻³ (docs/physics.md, "Initial state").
  constexpr double stage_goal = 1e-3, loose_goal = 1e-2, kLooseUpTo = 0.83;
  if (relax(lambda, 0.0, stage_goal, 100000) < 0) throw std::runtime_error("packing: initial relaxation failed");
  while (lambda < 1.0) {
    const double next = std::min(1.0, lambda * (1.0 + growth));
    const Grains saved = g;
    const std::int64_t used = relax(next, 0.0, next * next * nu_p <= kLooseUpTo ? loose_goal : stage_goal, 400);
    if (used < 0) {
      g = saved;  // too large a step near jamming: retry smaller
      growth *= 0.5;
      if (growth < 1e-5) {
        // Jammed at this λ: shake. Random displacements of 0.05 σ, then relax slightly below the
        // current λ and grow again from there (an annealing that lets the packing rearrange).
        if (++st.shakes > 400)
          throw std::runtime_error("packing: cannot reach packing_fraction " + std::to_string(scene.packing_fraction) +
                                   " (too close to jamming for this protocol)");
        for (std::size_t a = 0; a < n; ++a) {
          g.x[a] += gsl_ran_gaussian(rng.get(), 0.05 * scene.diameter_mean);
          g.y[a] += gsl_ran_gaussian(rng.get(), 0.05 * scene.diameter_mean);
          box.wrap(g.x[a], g.y[a]);
        }
        lambda *= 0.999;
        if (relax(lambda, 0.0, stage_goal, 100000) < 0) throw std::runtime_error("packing: relaxation failed");
        growth = 1e-3;
      }
      continue;
    }
    lambda = next;
    ++st.growth_steps;
    if (used < 30) growth = std::min(0.05, growth * 1.5);
  }
  // Final: every pair strictly apart. The target distance carries a margin of 10⁻⁹ relative, and
  // the stop requires the remaining overlap against it below half that margin. Near jamming
  // (ν ≳ 0.835) Gauss–Seidel projection converges too slowly for that (the contact network is
  // nearly rigid); after a budget of sweeps the state is returned with overlaps ≤ 10⁻³ of the
  // pair distance, reported in PackingStats::max_overlap, which the contact law's gap term
  // (τ_n = −g/dt) removes within the first steps of the run.
  constexpr double margin = 1e-9;
  const std::int64_t budget = 20000;
  const bool strict = relax(1.0, margin, 0.4 * margin, budget) >= 0;
  // Independent check of the result with a fresh pair search.
  find_pairs(g, box, skin, pairs, 1, 1.0);
  double min_gap = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto a = static_cast<std::size_t>(pairs.i[k]), b = static_cast<std::size_t>(pairs.j[k]);
    const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
    min_gap = std::min(min_gap, std::sqrt(d.x * d.x + d.y * d.y) - g.radius[a] - g.radius[b]);
  }
  if (strict && !(min_gap > 0.0)) throw std::runtime_error("packing: overlap left after relaxation");
  if (!(min_gap > -1.01e-3 * d_max)) throw std::runtime_error("packing: overlap above 1e-3 left");
  st.min_gap = min_gap;
  st.max_overlap = std::max(0.0, -min_gap);
  std::fill(g.px.begin(), g.px.end(), 0.0);
  std::fill(g.py.begin(), g.py.end(), 0.0);

  // Maxwellian peculiar velocities at T0 (per unit mass), total momentum removed.
  const double T0 = scene.initial_temperature.value_or(0.0);
  double mx = 0.0, my = 0.0, mt = 0.0;
  for (std::size_t a = 0; a < n; ++a) {
    g.cx[a] = gsl_ran_gaussian(rng.get(), std::sqrt(T0));
    g.cy[a] = gsl_ran_gaussian(rng.get(), std::sqrt(T0));
    mx += g.mass[a] * g.cx[a];
    my += g.mass[a] * g.cy[a];
    mt += g.mass[a];
  }
  for (std::size_t a = 0; a < n; ++a) {
    g.cx[a] -= mx / mt;
    g.cy[a] -= my / mt;
  }
  return st;
}

}  // namespace grancorr::sim
