// The default time step (sim/src/scene.cpp, default_time_step): the rule's values, and its
// accuracy at a cheap dilute, nearly elastic state (docs/physics.md#defaults-and-why; the
// measurements that chose it: docs/measurements/sim-accuracy.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "grancorr/sim/scene.hpp"
#include "grancorr/sim/stepper.hpp"
#include "grancorr/support/block_statistics.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

namespace {
Scene state(double nu, double e, double mu) {
  Scene s;
  s.packing_fraction = nu;
  s.restitution_normal = e;
  s.friction = mu;
  return s;
}
}  // namespace

TEST_CASE("default_time_step: the rule's values", "[sim][scene]") {
  // dt = 10⁻³/γ̇ · min(1, ν/0.5) · √min(q, 1) · min(1, q/0.5) · D(ν, q) · J(ν, μ),
  // q = max(1 − e², 0.05)/0.75, D = max(0.25, min(1, q/0.5)^(2 w)) with w = clamp((ν − 0.7)/0.1, 0, 1),
  // J = 1 up to ν₀ = 0.80 − 0.04 min(1, μ/0.5), then 1 − (ν − ν₀)/0.04, floored at 0.25.
  // The demo state: half the former 2·10⁻³.
  CHECK(default_time_step(state(0.8, 0.5, 0.0)) == 1e-3);
  // e < 0.5 gets the dt of e = 0.5 (the former rule gave e = 0 a 15 % larger one).
  CHECK(default_time_step(state(0.6, 0.0, 0.0)) == 1e-3);
  CHECK(default_time_step(state(0.8, 0.25, 0.0)) == 1e-3);
  CHECK(default_time_step(state(0.25, 0.0, 0.0)) == Approx(0.5e-3).epsilon(1e-12));
  // Dilute and elastic: q = 0.19/0.75 at e = 0.9, so dt ∝ q^{3/2}.
  const double q9 = 0.19 / 0.75;
  CHECK(default_time_step(state(0.3, 0.9, 0.0)) == Approx(1e-3 * 0.6 * std::sqrt(q9) * q9 / 0.5).epsilon(1e-12));
  const double q95 = (1.0 - 0.95 * 0.95) / 0.75;
  CHECK(default_time_step(state(0.05, 0.95, 0.0)) == Approx(1e-3 * 0.1 * std::sqrt(q95) * q95 / 0.5).epsilon(1e-12));
  CHECK(default_time_step(state(0.05, 1.0, 0.0)) ==
        Approx(1e-3 * 0.1 * std::sqrt(0.05 / 0.75) * (0.05 / 0.75) / 0.5).epsilon(1e-12));
  // Dense and nearly elastic: D = 1 up to ν = 0.7, (q/0.5)¹ at 0.75, (q/0.5)² at 0.8 (e = 0.9: a
  // quarter of the former 2.55·10⁻⁴, whose T was 5–9 % low), floored at 0.25 (e = 0.95).
  const double k9 = q9 / 0.5;
  CHECK(default_time_step(state(0.7, 0.9, 0.0)) == Approx(1e-3 * std::sqrt(q9) * k9).epsilon(1e-12));
  CHECK(default_time_step(state(0.75, 0.9, 0.0)) == Approx(1e-3 * std::sqrt(q9) * k9 * k9).epsilon(1e-12));
  CHECK(default_time_step(state(0.8, 0.9, 0.0)) == Approx(1e-3 * std::sqrt(q9) * k9 * k9 * k9).epsilon(1e-12));
  CHECK(default_time_step(state(0.8, 0.9, 0.0)) == Approx(6.55e-5).epsilon(2e-3));
  CHECK(default_time_step(state(0.8, 0.95, 0.0)) == Approx(1e-3 * std::sqrt(q95) * (q95 / 0.5) * 0.25).epsilon(1e-12));
  // e ≤ 0.79 (q ≥ 0.5): D = 1 at any ν.
  CHECK(default_time_step(state(0.8, 0.75, 0.0)) == Approx(1e-3 * std::sqrt(0.4375 / 0.75)).epsilon(1e-12));
  // e = 0.75 (q = 0.583 > 0.5): only √q.
  CHECK(default_time_step(state(0.7, 0.75, 0.0)) == Approx(1e-3 * std::sqrt(0.4375 / 0.75)).epsilon(1e-12));
  // Near shear jamming, frictionless: half at 0.82, the floor from 0.83.
  CHECK(default_time_step(state(0.82, 0.5, 0.0)) == Approx(0.5e-3).epsilon(1e-9));
  CHECK(default_time_step(state(0.83, 0.5, 0.0)) == Approx(0.25e-3).epsilon(1e-9));
  CHECK(default_time_step(state(0.84, 0.5, 0.0)) == Approx(0.25e-3).epsilon(1e-9));
  // Frictional (μ ≥ 0.5): the decrease starts at 0.76.
  CHECK(default_time_step(state(0.76, 0.0, 0.5)) == 1e-3);
  CHECK(default_time_step(state(0.78, 0.0, 0.5)) == Approx(0.5e-3).epsilon(1e-9));
  CHECK(default_time_step(state(0.78, 0.5, 1.0)) == Approx(0.5e-3).epsilon(1e-9));
  // Between: μ = 0.25 starts at 0.78.
  CHECK(default_time_step(state(0.79, 0.5, 0.25)) == Approx(0.75e-3).epsilon(1e-9));
  // dt scales as 1/γ̇ (Bagnold scaling of every trajectory).
  Scene fast = state(0.3, 0.9, 0.0);
  fast.shear_rate = 4.0;
  CHECK(default_time_step(fast) == Approx(default_time_step(state(0.3, 0.9, 0.0)) / 4.0).epsilon(1e-15));
}

TEST_CASE("dilute elastic flow: the default dt's pressure is within the 2 % rule of dt/4", "[sim][scene][accuracy]") {
  // ν = 0.3, e = 0.9, N = 400 (polydisperse, the default grains): measured at the former default
  // (4× the present dt), p was −0.7 ± 0.9 % off its dt → 0 limit; linear in dt, so ≈ −0.2 % now
  // and between dt and dt/4 (docs/measurements/sim-accuracy.md). Per seed a common
  // state warmed at dt, then one window at each dt; the paired difference of the seeds' means
  // has the error of their scatter.
  using grancorr::support::MeanWithError;
  const int seeds = test::sanitized ? 2 : 8;
  const double warm = 1.0, window = test::sanitized ? 1.0 : 6.0;  // strains
  std::vector<MeanWithError> diff;
  double p_ref = 0.0;
  for (int k = 0; k < seeds; ++k) {
    Scene s = state(0.3, 0.9, 0.0);
    s.grains = 400;
    s.seed = 100 + static_cast<std::uint64_t>(k);
    s.solver.tolerance = 1e-4;
    s.initial_temperature = 9.5;  // the steady T (measured): no long heating from (γ̇σ)²/10
    Simulation pre(s);
    const double dt = *pre.scene().time_step;
    pre.run(std::llround(2.0 / dt));
    double p[2] = {0.0, 0.0};
    for (int c = 0; c < 2; ++c) {
      Scene sc = s;
      sc.time_step = c == 0 ? dt : 0.25 * dt;
      Simulation sim(sc, pre.grains(), pre.box());
      sim.run(std::llround(warm / *sc.time_step));
      const auto steps = std::llround(window / *sc.time_step);
      for (long long q = 0; q < steps; ++q) {
        sim.step();
        p[c] += sim.observables().pressure();
      }
      p[c] /= static_cast<double>(steps);
    }
    p_ref += p[1] / seeds;
    diff.push_back({p[0] - p[1], 0.0, 0});
  }
  const MeanWithError d = grancorr::support::pooled_mean(diff);
  const double err = grancorr::support::scatter_error(diff);
  INFO("p(dt) - p(dt/4) = " << d.mean << " ± " << err << " (" << 100.0 * d.mean / p_ref << " %), p(dt/4) " << p_ref);
  // 6 %: the rule's 2 % plus 3× the scatter error of this paired difference (1.4 % measured with
  // these 8 seeds × 6 strains: +0.02 ± 1.44 %; bench_sim's independent windows give −0.2 ± 0.3 %
  // expected here, docs/measurements/sim-accuracy.md). The first check keeps the second
  // meaningful: it fails if the statistics (another CPU kind gives other trajectories) cannot
  // resolve a few per cent.
  CHECK(err / p_ref < 0.03);
  CHECK(std::abs(d.mean) / p_ref < 0.06);
}
