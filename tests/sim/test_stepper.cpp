#include <catch2/catch.hpp>
#include <cmath>
#include <utility>

#include "grancorr/sim/stepper.hpp"
#include "solve/clusters.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

TEST_CASE("total peculiar momentum stays zero to rounding over a long sheared run with boundary crossings",
          "[sim][stepper]") {
  Scene s = test::flow(test::sanitized ? 150 : 500, 0.6, 0.3, 21);
  s.restitution_normal = 0.8;
  Simulation sim(s);
  const std::int64_t steps = test::sanitized ? 1500 : 6000;  // strain 3 (12 with the full size)
  std::int64_t crossings = 0;
  double worst = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    const std::vector<double> y0 = sim.grains().y;
    sim.step();
    for (std::size_t a = 0; a < y0.size(); ++a) crossings += std::abs(sim.grains().y[a] - y0[a]) > 0.5 * sim.box().Ly;
    const Grains& g = sim.grains();
    double scale = 0.0;
    for (std::size_t a = 0; a < g.size(); ++a) scale += g.mass[a] * (std::abs(g.cx[a]) + std::abs(g.cy[a]));
    const auto& o = sim.observables();
    worst = std::max(worst, std::hypot(o.momentum[0], o.momentum[1]) / scale);
  }
  INFO("boundary crossings: " << crossings << ", worst |Σmc|/Σm|c| = " << worst);
  CHECK(crossings > (test::sanitized ? 2 : 20));  // the shortened sanitizer run has fewer
  // Rounding: each impulse pair and each SLLOD update cancels to an ulp; the sum over N grains
  // of ±ulp terms grows like √(steps) at most. 1e-12 relative to Σm|c| is far below any kick
  // (a boundary kick of γ̇Ly on one grain would be ~1e-2 here).
  CHECK(worst < 1e-12);
}

TEST_CASE("unsheared dilute gas with e = 1, mu = 0 conserves kinetic energy per collision", "[sim][stepper]") {
  const Scene s = test::gas(test::sanitized ? 100 : 400, 0.1, 1.0, 4);
  Simulation sim(s);
  std::int64_t binary_steps = 0, multi_steps = 0, collisions = 0;
  double worst = 0.0;
  const std::int64_t steps = test::sanitized ? 3000 : 10000;
  for (std::int64_t k = 0; k < steps; ++k) {
    const double e0 = test::total_kinetic_energy(sim.grains());
    sim.step();
    const double e1 = test::total_kinetic_energy(sim.grains());
    // Clusters with more than one active contact are simultaneous multi-body impacts, where the
    // discrete law is not an energy-conserving sequence of binary collisions: counted, not tested.
    const auto& c = sim.contacts();
    const auto& cl = sim.clusters();
    bool multi = false;
    std::int64_t active = 0;
    for (std::size_t q = 0; q < cl.count(); ++q) {
      int in = 0;
      for (auto kk = cl.start[q]; kk < cl.start[q + 1]; ++kk) in += c.pn[static_cast<std::size_t>(kk)] > 0.0;
      multi |= in > 1;
      active += in;
    }
    if (multi) {
      ++multi_steps;
      continue;
    }
    if (active > 0) ++binary_steps;
    collisions += active;
    worst = std::max(worst, std::abs(e1 - e0) / e0);
  }
  INFO("binary-collision steps " << binary_steps << ", collisions " << collisions << ", multi-contact steps "
                                 << multi_steps << ", worst relative energy change " << worst);
  CHECK(collisions > (test::sanitized ? 20 : 100));
  CHECK(multi_steps <= binary_steps / 20);
  // To rounding: a collision changes two grains' velocities by O(1) terms summed in double;
  // the total energy of N grains is then exact to ~N ulp.
  CHECK(worst < 1e-13);
}

TEST_CASE("Bagnold invariance: 2 gamma-dot with dt/2 is the same trajectory in strain, bit for bit", "[sim][stepper]") {
  // With compliance too: η is dimensionless and the allowed overlap η W dt P is a length.
  const double eta = GENERATE(0.0, 0.01);
  for (const double mu : {0.0, 0.4}) {
    Scene s = test::flow(test::sanitized ? 120 : 400, 0.75, mu, 9);
    s.solver.compliance = eta;
    s.restitution_normal = 0.6;
    s.restitution_tangential = 0.2;
    s.time_step = 2e-3;
    Simulation a(s);
    Scene s2 = a.scene();
    s2.shear_rate = 2.0 * s.shear_rate;
    s2.time_step = 0.5 * *s.time_step;
    Grains g = a.grains();
    for (std::size_t k = 0; k < g.size(); ++k) {
      g.cx[k] *= 2.0;
      g.cy[k] *= 2.0;
      g.omega[k] *= 2.0;
    }
    Simulation b(s2, g, a.box());
    const std::int64_t steps = test::sanitized ? 100 : 400;
    for (std::int64_t k = 0; k < steps; ++k) {
      a.step();
      b.step();
    }
    INFO("mu = " << mu << ", compliance = " << eta);
    // Every operation is homogeneous in (velocity, γ̇, 1/dt) and scaling by 2 is exact in binary
    // floating point, so the agreement is exact, not merely close.
    CHECK(a.grains().x == b.grains().x);
    CHECK(a.grains().y == b.grains().y);
    std::size_t same = 0;
    for (std::size_t k = 0; k < g.size(); ++k)
      same += (2.0 * a.grains().cx[k] == b.grains().cx[k]) && (2.0 * a.grains().omega[k] == b.grains().omega[k]);
    CHECK(same == g.size());
    CHECK(a.box().offset == b.box().offset);
    CHECK(4.0 * a.observables().pressure() == b.observables().pressure());
    CHECK(4.0 * a.observables().shear_stress() == b.observables().shear_stress());
    CHECK(a.observables().solver_iterations == b.observables().solver_iterations);
    CHECK(a.observables().contact_count > 0);
  }
}

TEST_CASE("results do not depend on the thread count", "[sim][stepper]") {
  Scene s = test::flow(test::sanitized ? 200 : 1200, 0.8, 0.2, 3);
  Simulation a(s);
  s.threads = 2;
  Simulation b(s);
  a.run(test::sanitized ? 50 : 150);
  b.run(test::sanitized ? 50 : 150);
  test::check_same_state(a, b);
}

TEST_CASE("observables asked for every third step equal those computed at every step", "[sim][stepper]") {
  // observables() is computed on demand (stepper.hpp): a stale or missed recomputation would show
  // here as a frame equal to an earlier step's, or as a different value.
  const Scene s = test::flow(test::sanitized ? 150 : 400, 0.8, 0.3, 5);
  Simulation lazy(s), eager(s);
  int compared = 0;
  for (int k = 1; k <= 60; ++k) {
    lazy.step();
    eager.step();
    eager.observe();
    if (k % 3 != 0) continue;
    const Observables& a = lazy.observables();
    const Observables& b = eager.observables();
    CHECK(a.temperature == b.temperature);
    CHECK(a.stress[0][1] == b.stress[0][1]);
    CHECK(a.contact_count == b.contact_count);
    CHECK(a.max_overlap == b.max_overlap);
    CHECK(a.solver_iterations == b.solver_iterations);
    ++compared;
  }
  CHECK(compared == 20);
  // Two steps in a row after asking: the value then belongs to the last step, not the one asked.
  const double before = lazy.observables().temperature;
  for (int k = 0; k < 2; ++k) {
    lazy.step();
    eager.step();
    eager.observe();
  }
  CHECK(lazy.observables().temperature == eager.observables().temperature);
  CHECK(lazy.observables().temperature != before);
}

TEST_CASE("a dense frictionless run with a giant cluster is the same on 1, 2 and 3 threads, bit for bit",
          "[sim][stepper]") {
  // ν = 0.8, 2500 grains: the giant cluster is above the team threshold, so with 2 and 3 threads
  // it is swept by the team (forced, so that the check does not depend on the machine's load)
  // or by one thread (the measured choice, whichever it makes).
  Scene s = test::flow(2500, 0.8, 0.0, 4);
  const std::int64_t steps = test::sanitized ? 10 : 30;
  Simulation ref(s);
  const Grains start = ref.grains();  // the packing, made once
  const auto box = ref.box();
  ref.run(steps);
  for (const auto& [threads, way] : {std::pair{2, 1}, std::pair{3, 1}, std::pair{2, -1}}) {
    {
      s.threads = threads;
      Simulation b(s, start, box);
      b.team().split.force(way);
      b.run(steps);
      INFO("threads = " << threads << (way == 1 ? ", team forced" : ", measured choice"));
      if (way == 1) CHECK(b.team().split.samples(true) >= steps);  // at least one team solve per step
      test::check_same_state(b, ref);
    }
  }
}

namespace {
// The largest per-step values of a dense flow's run, and its count of capped steps.
struct DenseRun {
  double max_overlap = 0.0, max_T = 0.0, max_p = 0.0, max_res = 0.0;
  std::int64_t max_it = 0, capped_steps = 0, contacts = 0;
};
DenseRun run_dense(Simulation& sim, std::int64_t steps) {
  DenseRun r;
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
    const auto& o = sim.observables();
    REQUIRE(std::isfinite(o.temperature));
    REQUIRE(std::isfinite(o.pressure()));
    CHECK(o.solver_iterations >= 1);
    r.max_overlap = std::max(r.max_overlap, o.max_overlap);
    r.max_T = std::max(r.max_T, o.temperature);
    r.max_p = std::max(r.max_p, o.pressure());
    r.max_it = std::max(r.max_it, o.solver_iterations);
    r.max_res = std::max(r.max_res, o.solver_residual);
    r.capped_steps += o.capped_clusters > 0;
  }
  r.contacts = sim.observables().contact_count;
  return r;
}
}  // namespace

// KNOWN LIMITATION (rigid): at ν = 0.84 (reachable by the packing, test_packing.cpp) the flows of a few
// hundred grains hit the iteration cap and blow up (overlaps ~0.03 σ, T ~ 10³): the flow jams
// intermittently there (z > 4, pressure ×1.1–1.5 per step; measurements and what was tried in
// docs/physics.md, "Dense flows at ν = 0.84"). The rigid dense test therefore runs at ν = 0.82,
// where it must hold for μ = 0; ν = 0.84 is tested with the contact compliance below. Frictional
// discs jam at a lower ν (≈ 0.77–0.80 for μ = 0.5 in 2D), and at ν = 0.82 the μ = 0.5 run also
// blows up (with compliance too); it is tested at ν = 0.76.
TEST_CASE("dense flow at nu = 0.82, e = 0, frictionless and frictional: no blow-up, small overlap", "[sim][stepper]") {
  for (const double mu : {0.0, 0.5}) {
    Scene s = test::flow(test::sanitized ? 150 : 400, mu > 0.0 ? 0.76 : 0.82, mu, 7);
    s.restitution_normal = 0.0;
    s.solver.tolerance = 1e-4;
    s.time_step = 2e-3 * std::sqrt(1.0 / 0.75);  // the former default at e = 0: the strains and bounds below
    Simulation sim(s);
    const DenseRun r = run_dense(sim, test::sanitized ? 50 : 250);  // strain ≈ 0.12 / 0.6
    INFO("mu = " << mu << ": max overlap " << r.max_overlap << ", max T " << r.max_T << ", max iterations " << r.max_it
                 << ", max residual " << r.max_res << ", capped " << sim.capped_total());
    // Overlaps come only from unconverged solves (tolerance 1e-4: the velocity error is ~1e-4 of
    // the impulse scale, times dt) and are removed the next step: bound 1e-3 σ.
    CHECK(r.max_overlap < 1e-3 * s.diameter_mean);
    // The shear heats at most to (γ̇ σ)²-ish temperatures; a blow-up would be orders above.
    CHECK(r.max_T < 100.0);
    CHECK(r.max_res < 1.0);
    // A dense flow carries contacts (fewer in the short, small sanitizer run).
    CHECK(r.contacts > static_cast<std::int64_t>(s.grains) / (test::sanitized ? 10 : 2));
  }
}

// ν = 0.84 is above this model's rigid shear-jamming point (≈ 0.837 for μ = 0: the test above and
// docs/physics.md, "Dense flows"), so a rigid constant-volume step there may have no
// solution. With the contact compliance η (scene.hpp) every step's problem is solvable and the
// flow stays bounded. Rigid, the same run (N = 400, seed 7, 500 steps) reached T = 8710,
// p = 4·10⁸, overlaps 0.42 σ with every step capped; with η = 0.01: T ≤ 57, p ≤ 8·10⁵, overlaps
// ≤ 0.030 σ, 6 % of the steps capped (measured with grancorr-sim, see the README section).
TEST_CASE("dense flow at nu = 0.84, e = 0, mu = 0 with compliance 0.01: bounded, small overlap", "[sim][stepper]") {
  Scene s = test::flow(test::sanitized ? 150 : 400, 0.84, 0.0, 7);
  s.restitution_normal = 0.0;
  s.solver.tolerance = 1e-4;
  s.solver.compliance = 0.01;
  // The former default dt at e = 0, for which the bounds below were measured: the compliant
  // stiffness grows as 1/dt², and at the present default (9.2× smaller dt here) 87 of these 250
  // steps were capped (docs/physics.md#defaults-and-why).
  s.time_step = 2e-3 * std::sqrt(1.0 / 0.75);
  Simulation sim(s);
  const std::int64_t steps = test::sanitized ? 50 : 250;  // strain ≈ 0.12 / 0.58
  const DenseRun r = run_dense(sim, steps);
  INFO("max overlap " << r.max_overlap << ", max T " << r.max_T << ", max p " << r.max_p << ", capped steps "
                      << r.capped_steps << ", max residual " << r.max_res);
  // Measured over these steps: overlap 0.026 σ (0.012 σ in the short sanitizer run), T 53, p 7.6·10⁵,
  // 13 capped steps of 250 (3 of 50); with the network rule (solve/solve_step.hpp; same run by grancorr-sim,
  // 5c180e1): overlap 0.027 σ, T 50, p 1.8·10⁵, 9 capped steps. The bounds leave a factor ~2 for
  // other compilers' rounding and still fail on the rigid run by one to three orders of magnitude.
  CHECK(r.max_overlap < 0.05 * s.diameter_mean);
  CHECK(r.max_T < 200.0);
  CHECK(r.max_p < 1e7);
  CHECK(r.capped_steps * 4 <= steps);
  CHECK(r.max_res < 1.0);
  CHECK(r.contacts > static_cast<std::int64_t>(s.grains));  // a dense network
}
