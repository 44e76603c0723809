// Kinetic-theory checks of the whole simulator (docs/references.md#kinetic-theory-of-inelastic-hard-discs),
// monodisperse discs.
#include <catch2/catch.hpp>
#include <cmath>

#include "grancorr/sim/stepper.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

namespace {
double g0(double nu) { return (1.0 - 7.0 * nu / 16.0) / ((1.0 - nu) * (1.0 - nu)); }  // Henderson
double number_density(double nu, double sigma) { return 4.0 * nu / (M_PI * sigma * sigma); }
}  // namespace

TEST_CASE("Haff's law for an unsheared gas with e close to 1", "[sim][kinetic]") {
  Scene s = test::gas(test::sanitized ? 300 : 1000, 0.1, 0.95, 31);
  s.diameter_halfwidth = 0.0;
  s.time_step = 2.5e-3;  // dt √T0 = 1.8·10⁻³ σ: the early-impact error is negligible
  Simulation sim(s);
  const double sigma = s.diameter_mean, nu = s.packing_fraction;
  const double T0 = sim.observables().temperature > 0 ? sim.observables().temperature : [&] {
    double m = 0, mc2 = 0;
    for (std::size_t a = 0; a < sim.grains().size(); ++a) {
      m += sim.grains().mass[a];
      mc2 += sim.grains().mass[a] * (sim.grains().cx[a] * sim.grains().cx[a] + sim.grains().cy[a] * sim.grains().cy[a]);
    }
    return 0.5 * mc2 / m;
  }();
  const double omega0 = 2.0 * std::sqrt(M_PI) * number_density(nu, sigma) * sigma * g0(nu) * std::sqrt(T0);
  const double t0 = 4.0 / ((1.0 - 0.95 * 0.95) * omega0);
  // Haff: 1/√T = (1 + t/t0)/√T0 is linear in t. Fit its slope over t ∈ [0.2 t0, t0] (the first
  // collisions relax the random initial positions towards the gas's own pair correlation).
  const double t_end = (test::sanitized ? 0.5 : 1.0) * t0;
  const auto steps = static_cast<std::int64_t>(t_end / *sim.scene().time_step);
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (std::int64_t k = 1; k <= steps; ++k) {
    sim.step();
    const double t = sim.time();
    if (t < 0.2 * t_end) continue;
    const double y = 1.0 / std::sqrt(sim.observables().temperature);
    sx += t;
    sy += y;
    sxx += t * t;
    sxy += t * y;
    n += 1;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double t0_measured = 1.0 / (slope * std::sqrt(T0));
  INFO("t0 theory " << t0 << ", measured " << t0_measured << ", T(end)/T0 " << sim.observables().temperature / T0);
  // Tolerance 12 %: the Enskog frequency with Henderson's g0 is good to ~2 % at ν = 0.1, the
  // Sonine correction to the cooling rate at e = 0.95 is ~1 %, and a single run of 1000 grains
  // over ~4 collisions per grain per t0 fluctuates by a few per cent.
  CHECK(t0_measured == Approx(t0).epsilon(test::sanitized ? 0.25 : 0.12));
  CHECK(sim.observables().temperature < T0);
}

TEST_CASE("dilute sheared gas: steady temperature against kinetic theory", "[sim][kinetic]") {
  for (const double nu : {0.1, 0.25}) {
    Scene s = test::flow(test::sanitized ? 200 : 600, nu, 0.0, 41);
    s.diameter_halfwidth = 0.0;
    s.restitution_normal = 0.9;
    const double sigma = s.diameter_mean, e = s.restitution_normal;
    const double g = g0(nu);
    const double B = 1.0 / g + 2.0 * nu + (1.0 + 8.0 / M_PI) * nu * nu * g;
    const double T_theory = (M_PI / 32.0) * B / ((1.0 - e * e) * nu * nu * g) * sigma * sigma;
    s.initial_temperature = T_theory;  // start near the steady state: a short warm-up suffices
    Simulation sim(s);
    const double dt = *sim.scene().time_step;
    const double warm = 4.0, window = test::sanitized ? 4.0 : 16.0;  // strain units
    sim.run(static_cast<std::int64_t>(warm / dt));
    double sumT = 0;
    const auto steps = static_cast<std::int64_t>(window / dt);
    for (std::int64_t k = 0; k < steps; ++k) {
      sim.step();
      sumT += sim.observables().temperature;
    }
    const double T = sumT / static_cast<double>(steps);
    INFO("nu " << nu << ": T " << T << ", leading-order theory " << T_theory << ", ratio " << T / T_theory << ", dt "
               << dt);
    // docs/references.md#kinetic-theory-of-inelastic-hard-discs: the leading-order formula OVERESTIMATES T; exact
    // event-driven runs at e = 0.9 came out 12–15 % below it. Accepting [0.75, 0.97] × theory admits that offset plus
    // ~±8 % for this run's statistics (600 grains over 16 strain units) and the discretisation (dt √T ≈ 3·10⁻³ σ).
    CHECK(T / T_theory > (test::sanitized ? 0.6 : 0.75));
    CHECK(T / T_theory < (test::sanitized ? 1.1 : 0.97));
  }
}
