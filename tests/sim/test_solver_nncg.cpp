// The NNCG iteration (solve/nncg.hpp, SolverSettings::method = nncg) against the projected
// Gauss–Seidel sweeps it accelerates, on the states just before a solve of real sheared flows.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <utility>

#include "grancorr/sim/stepper.hpp"
#include "grancorr/support/worker_team.hpp"
#include "sim_test_util.hpp"
#include "solve/solve_step.hpp"

using namespace grancorr::sim;

namespace {
// A dense sheared flow run for a while, then the next step's free flight and detection: the state
// just before a solve, with a giant cluster of contacts.
Simulation state_before_solve(std::int64_t grains, double nu, double mu, std::uint64_t seed, double dt) {
  Scene s = test::flow(grains, nu, mu, seed);
  s.time_step = dt;
  Simulation sim(s);
  sim.run(test::sanitized ? 5 : 30);
  sim.free_flight();
  sim.detect();
  return sim;
}

struct Solved {
  Grains g;
  Contacts c;
  SolveStats st;
};
Solved solve(const Simulation& sim, SolverSettings set, int threads = 1, int way = -1) {
  Solved r{sim.grains(), sim.contacts(), {}};
  Clusters cl;
  StepSolveWork work;
  grancorr::support::WorkerTeam team(threads);
  team.split.force(way);
  r.st = solve_step(r.g, r.c, cl, work, sim.law(), set, team);
  return r;
}

// The state solved by pgs and by nncg with otherwise the same settings (the scene's method is
// resolved per law, so each is set here), both converged.
std::pair<Solved, Solved> solve_both(const Simulation& sim, SolverSettings set) {
  set.method = SolverMethod::pgs;
  Solved pgs = solve(sim, set);
  set.method = SolverMethod::nncg;
  Solved nncg = solve(sim, set);
  REQUIRE(pgs.st.capped_clusters == 0);
  REQUIRE(nncg.st.capped_clusters == 0);
  return {std::move(pgs), std::move(nncg)};
}

// The largest velocity change of a solve from the state before it, and the largest velocity
// difference of two solves of it.
double largest_change(const Grains& before, const Grains& after) {
  double d = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i)
    d = std::max(d, std::hypot(after.cx[i] - before.cx[i], after.cy[i] - before.cy[i]));
  return d;
}
}  // namespace

TEST_CASE("nncg reaches the Gauss-Seidel solution of a dense step", "[sim][solver]") {
  // Frictionless, ν = 0.8: the velocities after the solve are unique (W·P is, even where P is
  // not), so two iterations stopped by the same rule at tolerance tol both lie within the rule's
  // residual of the solution. With the Jacobi residual ≤ 16·tol·P̄ per contact and a network of
  // m contacts, the velocity error of each is at most ~ m·16·tol relative to the velocity change
  // (an upper bound through the Delassus operator's norm, far above the measured 10⁻¹¹); the
  // bound below is that for the two, at tol = 10⁻¹¹.
  const Simulation sim = state_before_solve(1600, 0.8, 0.0, 5, 2e-3);
  SolverSettings set = sim.scene().solver;
  set.tolerance = 1e-11;
  set.max_iterations = 200000;
  set.relaxation = 1.0;
  const auto [pgs, nncg] = solve_both(sim, set);
  REQUIRE(static_cast<std::size_t>(pgs.st.largest_cluster) >= 200);  // a real network, not pairs
  const double dv = largest_change(sim.grains(), pgs.g);
  REQUIRE(dv > 0.0);
  const double bound = 2.0 * static_cast<double>(pgs.st.largest_cluster) * 16.0 * set.tolerance;
  CHECK(largest_change(pgs.g, nncg.g) <= bound * dv);
  double p1 = 0.0, p2 = 0.0;
  for (double p : pgs.c.pn) p1 += p;
  for (double p : nncg.c.pn) p2 += p;
  CHECK(std::abs(p2 - p1) <= bound * p1);
  CHECK(nncg.st.residual <= 16.0 * set.tolerance);
  // Σ m v is not changed by a solve (every impulse acts on two grains with opposite signs).
  double px0 = 0.0, px1 = 0.0, py0 = 0.0, py1 = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < sim.grains().size(); ++i) {
    const double m = 1.0 / sim.grains().inv_mass[i];
    px0 += m * sim.grains().cx[i];
    py0 += m * sim.grains().cy[i];
    px1 += m * nncg.g.cx[i];
    py1 += m * nncg.g.cy[i];
    scale += m * dv;
  }
  // Rounding: ~ one ulp of each grain's momentum per impulse of its contacts.
  CHECK(std::abs(px1 - px0) <= 1e-12 * scale);
  CHECK(std::abs(py1 - py0) <= 1e-12 * scale);
}

TEST_CASE("nncg on a frictional dense step: converged, inside the Coulomb cone, fewer sweeps than pgs",
          "[sim][solver]") {
  // μ = 0.5, ν = 0.78, e = 0: the paper's dense frictional flow, where PGS needs hundreds of
  // sweeps. The momentum step is projected onto the cone and each sweep is the exact local solve,
  // so every final impulse satisfies 0 ≤ P_n, |P_t| ≤ μ P_n exactly.
  const double mu = 0.5;
  Scene s = test::flow(test::sanitized ? 400 : 1000, 0.78, mu, 7);
  s.restitution_normal = 0.0;
  Simulation sim(s);
  sim.run(test::sanitized ? 20 : 200);
  sim.free_flight();
  sim.detect();
  SolverSettings set = sim.scene().solver;
  const auto [pgs, nncg] = solve_both(sim, set);
  REQUIRE(pgs.st.largest_cluster >= 100);
  CHECK(nncg.st.residual <= 16.0 * set.tolerance);
  CHECK(nncg.st.overlap <= sim.law().overlap_tolerance);
  for (std::size_t k = 0; k < nncg.c.size(); ++k) {
    INFO("contact " << k);
    REQUIRE(nncg.c.pn[k] >= 0.0);
    REQUIRE(std::abs(nncg.c.pt[k]) <= mu * nncg.c.pn[k]);
  }
  // The regression of the acceleration: with the momentum disabled (β = 0 always) nncg is pgs,
  // sweep for sweep. Measured on this state (the giant cluster's sweeps): pgs 314, nncg 86, 3.7×;
  // a factor 2 leaves room for other compilers while failing if the momentum is lost or restarted
  // at every sweep.
  INFO("pgs sweeps " << pgs.st.iterations << ", nncg sweeps " << nncg.st.iterations);
  CHECK(static_cast<double>(nncg.st.iterations) * 2.0 < static_cast<double>(pgs.st.iterations));
  // Settings not resolved with a scene: automatic is nncg with friction, bit for bit.
  set.method = SolverMethod::automatic;
  const Solved autom = solve(sim, set);
  CHECK(autom.c.pn == nncg.c.pn);
  CHECK(autom.c.pt == nncg.c.pt);
  CHECK(autom.g.omega == nncg.g.omega);
}

TEST_CASE("nncg on a frictionless network at omega = 1: fewer sweeps than plain Gauss-Seidel", "[sim][solver]") {
  // A fixed cluster, the same stopping rule; the momentum is what nncg adds to the sweeps.
  const Simulation sim = state_before_solve(1600, 0.8, 0.0, 5, 2e-3);
  SolverSettings set = sim.scene().solver;
  set.relaxation = 1.0;
  set.tolerance = 1e-6;
  const auto [pgs, nncg] = solve_both(sim, set);
  // Measured: pgs 158, nncg 53 sweeps (3.0×); the factor 2 fails if the momentum is lost.
  INFO("pgs sweeps " << pgs.st.iterations << ", nncg sweeps " << nncg.st.iterations);
  CHECK(static_cast<double>(nncg.st.iterations) * 2.0 < static_cast<double>(pgs.st.iterations));
}

TEST_CASE("nncg: the team solve of a giant cluster equals the one-thread solve bit for bit", "[sim][solver]") {
  // Frictionless (packed) and frictional (banded, in place); the momentum passes run with the
  // sweeps' bands and barriers.
  const double mu = GENERATE(0.0, 0.3);
  INFO("mu = " << mu);
  const Simulation sim = state_before_solve(2500, 0.8, mu, 11, 2e-3);
  SolverSettings set = sim.scene().solver;
  set.method = SolverMethod::nncg;
  const Solved ref = solve(sim, set, 1, -1);
  REQUIRE(static_cast<std::size_t>(ref.st.largest_cluster) >= kTeamClusterContacts);
  REQUIRE(ref.st.iterations > 5);
  for (const int threads : {2, 3}) {
    INFO("threads = " << threads);
    const Solved t = solve(sim, set, threads, 1);
    CHECK(t.c.pn == ref.c.pn);
    CHECK(t.c.pt == ref.c.pt);
    CHECK(t.g.cx == ref.g.cx);
    CHECK(t.g.cy == ref.g.cy);
    CHECK(t.g.omega == ref.g.omega);
    test::check_same_solve_stats(t.st, ref.st);
  }
}

TEST_CASE("the solver method: auto resolves per law; names; TOML round trip", "[sim][solver][scene]") {
  Scene s;
  CHECK(s.solver.method == SolverMethod::automatic);
  CHECK(resolved(s).solver.method == SolverMethod::pgs);
  s.friction = 0.5;
  CHECK(resolved(s).solver.method == SolverMethod::nncg);
  s.solver.method = SolverMethod::pgs;
  CHECK(resolved(s).solver.method == SolverMethod::pgs);  // an explicit choice stays
  for (const SolverMethod m : {SolverMethod::automatic, SolverMethod::pgs, SolverMethod::nncg})
    CHECK(solver_method_from_name(solver_method_name(m)) == m);
  CHECK_THROWS_WITH(solver_method_from_name("cg"), Catch::Contains("solver.method = 'cg'"));
  s.solver.method = SolverMethod::pgs;
  CHECK(scene_from_toml(scene_to_toml(s)).solver.method == SolverMethod::pgs);
  // A scene (or checkpoint) written before the key existed: auto, resolved per law.
  CHECK(scene_from_toml("friction = 0.5\n[solver]\ntolerance = 1e-5\n").solver.method == SolverMethod::automatic);
  CHECK_THROWS_WITH(scene_from_toml("[solver]\nmethod = 3\n"), Catch::Contains("solver.method"));
}

TEST_CASE("a run with nncg is the same on 1 and 2 threads, bit for bit", "[sim][solver]") {
  const double mu = GENERATE(0.0, 0.5);
  INFO("mu = " << mu);
  Scene s = test::flow(2500, 0.8, mu, 4);
  if (mu > 0.0) s.packing_fraction = 0.76;
  s.solver.method = SolverMethod::nncg;
  const std::int64_t steps = test::sanitized ? 5 : 20;
  Simulation ref(s);
  const Grains start = ref.grains();
  const auto box = ref.box();
  ref.run(steps);
  s.threads = 2;
  Simulation b(s, start, box);
  b.team().split.force(1);
  b.run(steps);
  test::check_same_state(b, ref);
}
