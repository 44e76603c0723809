#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "sim_test_util.hpp"
#include "solve/contact_law.hpp"
#include "solve/nlgs.hpp"

using namespace grancorr::sim;

TEST_CASE("the 2x2 local Coulomb solve picks the right case and satisfies the law", "[sim][nlgs]") {
  const double wnn = 1.3, wtt = 3.1, mu = 0.4;
  SECTION("no contact: separating faster than the target") {
    const auto p = local_solve_coulomb(0.5, 2.0, 0.1, 0.0, wnn, 0.0, wtt, mu);
    CHECK(p.pn == 0.0);
    CHECK(p.pt == 0.0);
  }
  SECTION("stick: the tangential target is reachable inside the cone") {
    const auto p = local_solve_coulomb(-1.0, 0.2, 0.0, 0.05, wnn, 0.0, wtt, mu);
    CHECK(-1.0 + wnn * p.pn == Approx(0.0).margin(1e-15));
    CHECK(0.2 + wtt * p.pt == Approx(0.05));
    CHECK(std::abs(p.pt) <= mu * p.pn);
  }
  for (const double s : {1.0, -1.0}) {
    SECTION("slip, direction " + std::to_string(s)) {
      const auto p = local_solve_coulomb(-1.0, -s * 5.0, 0.0, 0.0, wnn, 0.0, wtt, mu);
      CHECK(p.pn == Approx(1.0 / wnn));
      CHECK(p.pt == Approx(s * mu * p.pn));
      const double ut = -s * 5.0 + wtt * p.pt;
      CHECK(ut * s < 0.0);  // still sliding the same way, friction opposes it
    }
  }
  SECTION("a coupled block (W_nt != 0) is solved exactly as well") {
    const double wnt = 0.4;
    for (const double u0t : {-3.0, -0.1, 0.0, 0.2, 4.0}) {
      const auto p = local_solve_coulomb(-1.0, u0t, 0.0, 0.0, wnn, wnt, wtt, mu);
      const double un = -1.0 + wnn * p.pn + wnt * p.pt, ut = u0t + wnt * p.pn + wtt * p.pt;
      INFO("u0t = " << u0t);
      CHECK(un == Approx(0.0).margin(1e-14));
      CHECK(std::abs(p.pt) <= mu * p.pn * (1 + 1e-14));
      if (std::abs(p.pt) < mu * p.pn * (1 - 1e-12))
        CHECK(ut == Approx(0.0).margin(1e-13));  // stick
      else
        CHECK(ut * p.pt <= 1e-14);  // slip opposes
    }
  }
}

namespace {
struct Collision {
  double un_pre, ut_pre, un_post, ut_post, pn, pt;
  double p_before[2], p_after[2], L_before, L_after, E_before, E_after;
};

double angular_momentum(const Grains& g) {
  double L = 0.0;
  for (std::size_t a = 0; a < g.size(); ++a)
    L += g.mass[a] * (g.x[a] * g.cy[a] - g.y[a] * g.cx[a]) + g.omega[a] / g.inv_inertia[a];
  return L;
}

// One step of an isolated oblique collision between two discs, unsheared, far from the boundary.
Collision collide(double e, double et, double mu, double impact_parameter, double spin, double compliance = 0.0) {
  Scene s;
  s.solver.compliance = compliance;
  s.grains = 2;
  s.packing_fraction = 0.01;
  s.restitution_normal = e;
  s.restitution_tangential = et;
  s.friction = mu;
  s.shear_rate = 0.0;
  s.time_step = 1e-2;
  Grains g = test::two_grains(1.4, 1.1);
  const double sep = 1.25 + 1e-3;  // 10⁻³ apart, closing at speed 1: closes within the step
  g.x = {-0.3, -0.3 + std::sqrt(sep * sep - impact_parameter * impact_parameter)};
  g.y = {0.2, 0.2 + impact_parameter};
  g.cx = {0.7, -0.3};
  g.cy = {0.05, -0.1};
  g.omega = {spin, -0.5 * spin};
  Simulation sim(s, g, grancorr::formats::LeesEdwardsBox{30.0, 30.0, 0.0});
  Collision r{};
  auto momentum = [](const Grains& h, double* p) {
    p[0] = p[1] = 0;
    for (std::size_t a = 0; a < h.size(); ++a) {
      p[0] += h.mass[a] * h.cx[a];
      p[1] += h.mass[a] * h.cy[a];
    }
  };
  sim.free_flight();
  sim.detect();
  REQUIRE(sim.contacts().size() == 1);
  momentum(sim.grains(), r.p_before);
  r.L_before = angular_momentum(sim.grains());
  r.E_before = test::total_kinetic_energy(sim.grains());
  r.un_pre = sim.contacts().un_pre[0];
  r.ut_pre = sim.contacts().ut_pre[0];
  sim.solve();
  momentum(sim.grains(), r.p_after);
  r.L_after = angular_momentum(sim.grains());  // positions unchanged yet: impulses are instantaneous
  r.E_after = test::total_kinetic_energy(sim.grains());
  r.un_post = normal_velocity(sim.grains(), sim.contacts(), 0, 0.0);
  r.ut_post = tangential_velocity(sim.grains(), sim.contacts(), 0, 0.0);
  r.pn = sim.contacts().pn[0];
  r.pt = sim.contacts().pt[0];
  return r;
}
}  // namespace

TEST_CASE("isolated binary collision: restitution, Coulomb and conservation to rounding", "[sim][nlgs]") {
  constexpr double eps = 1e-14;  // a few ulp of O(1) quantities
  for (const double e : {0.0, 0.3, 0.75, 1.0}) {
    SECTION("frictionless, e = " + std::to_string(e)) {
      const Collision c = collide(e, 0.0, 0.0, 0.4, 0.0);
      REQUIRE(c.un_pre < 0.0);
      CHECK(c.un_post == Approx(-e * c.un_pre).margin(eps));
      CHECK(c.pt == 0.0);
      CHECK(c.p_after[0] == Approx(c.p_before[0]).margin(eps));
      CHECK(c.p_after[1] == Approx(c.p_before[1]).margin(eps));
      CHECK(c.L_after == Approx(c.L_before).margin(eps));
      if (e == 1.0) CHECK(c.E_after == Approx(c.E_before).epsilon(eps));
      if (e < 1.0) CHECK(c.E_after < c.E_before);
    }
  }
  SECTION("with compliance the impact part stays rigid: Eq. 1 to rounding") {
    // The pair is 10⁻³ apart, so τ_gap = −g/dt < 0 ≤ τ_imp: only the rigid impact part binds.
    for (const double mu : {0.0, 0.5}) {
      const Collision c = collide(0.6, 0.0, mu, 0.4, 0.3, 0.05);
      CHECK(c.un_post == Approx(-0.6 * c.un_pre).margin(eps));
      CHECK(c.p_after[0] == Approx(c.p_before[0]).margin(eps));
      CHECK(c.L_after == Approx(c.L_before).margin(eps));
    }
  }
  SECTION("rough, sticking: the tangential velocity becomes e_t times its pre-collision value") {
    for (const double et : {0.0, 0.4, -0.6}) {
      const Collision c = collide(0.6, et, 5.0, 0.3, 0.2);
      CHECK(c.un_post == Approx(-0.6 * c.un_pre).margin(eps));
      CHECK(c.ut_post == Approx(et * c.ut_pre).margin(eps));
      CHECK(std::abs(c.pt) <= 5.0 * c.pn);
      CHECK(c.p_after[0] == Approx(c.p_before[0]).margin(eps));
      CHECK(c.p_after[1] == Approx(c.p_before[1]).margin(eps));
      CHECK(c.L_after == Approx(c.L_before).margin(eps));
    }
  }
  SECTION("rough, sliding: |P_t| = mu P_n, opposing the slip, which keeps its sign") {
    const Collision c = collide(0.6, 0.0, 0.1, 0.9, 3.0);
    CHECK(c.un_post == Approx(-0.6 * c.un_pre).margin(eps));
    CHECK(std::abs(c.pt) == Approx(0.1 * c.pn).epsilon(eps));
    CHECK(c.pt * c.ut_pre < 0.0);
    CHECK(c.ut_post * c.ut_pre > 0.0);
    CHECK(c.L_after == Approx(c.L_before).margin(eps));
    CHECK(c.E_after < c.E_before);
  }
}

#include "grancorr/sim/stepper.hpp"
#include "grancorr/support/worker_team.hpp"
#include "solve/solve_step.hpp"

namespace {
// A dense sheared flow (ν = 0.8) run for a while, then the next step's free flight and detection:
// the state just before a solve, with a giant cluster of contacts.
Simulation dense_state_before_solve(std::int64_t grains, double mu, std::uint64_t seed) {
  Scene s;
  s.grains = grains;
  s.packing_fraction = 0.8;
  s.friction = mu;
  s.seed = seed;
  s.time_step = 2e-3;  // the former default: the giant cluster's size grows with dt
  Simulation sim(s);
  sim.run(test::sanitized ? 5 : 30);
  sim.free_flight();
  sim.detect();
  return sim;
}
}  // namespace

TEST_CASE("the team sweep of a giant cluster equals the one-thread sweep bit for bit", "[sim][nlgs]") {
  // A dense flow (ν = 0.8), frictionless (packed, coloured sweep) and frictional (in place): most
  // contacts form one cluster above the team threshold.
  const double mu = GENERATE(0.0, 0.3);
  INFO("mu = " << mu);
  Simulation sim = dense_state_before_solve(2500, mu, 11);
  const Grains g0 = sim.grains();
  const Contacts c0 = sim.contacts();
  auto solve = [&](int threads, int way, Grains& g, Contacts& c, std::int64_t& team_solves) {
    g = g0;
    c = c0;
    Clusters cl;
    StepSolveWork work;
    grancorr::support::WorkerTeam team(threads);
    team.split.force(way);
    const SolveStats st = solve_step(g, c, cl, work, sim.law(), sim.scene().solver, team);
    team_solves = team.split.samples(true);
    return st;
  };
  Grains g1, g;
  Contacts c1, c;
  std::int64_t team_solves = 0;
  const SolveStats ref = solve(1, -1, g1, c1, team_solves);
  REQUIRE(static_cast<std::size_t>(ref.largest_cluster) >= kTeamClusterContacts);
  REQUIRE(ref.iterations > 5);  // a real Gauss–Seidel solve, not a single pass
  for (const int threads : {2, 3}) {
    for (const int way : {1, 0}) {
      INFO("threads = " << threads << ", way = " << (way ? "team" : "one thread per cluster"));
      const SolveStats st = solve(threads, way, g, c, team_solves);
      if (way == 1)
        CHECK(team_solves >= 1);  // the team path ran (samples are team solves)
      else
        CHECK(team_solves == 0);
      // Bit for bit: the bands commute and the norms are summed in the same blocks and order.
      CHECK(c.pn == c1.pn);
      CHECK(g.cx == g1.cx);
      CHECK(g.cy == g1.cy);
      CHECK(c.pt == c1.pt);
      CHECK(g.omega == g1.omega);
      test::check_same_solve_stats(st, ref);
    }
  }
}

TEST_CASE("over-relaxed frictionless sweeps converge to the Gauss-Seidel solution in fewer sweeps", "[sim][nlgs]") {
  // Projected SOR has the fixed points of projected Gauss–Seidel (scene.hpp), so a dense step
  // solved tightly with ω = 1.6 and with ω = 1 must end with the same velocities. The impulses
  // need not be unique where the network is hyperstatic, but W·P and hence the velocities are.
  Simulation sim = dense_state_before_solve(1600, 0.0, 5);
  const Grains g0 = sim.grains();
  const Contacts c0 = sim.contacts();
  auto solve = [&](double omega, Grains& g, Contacts& c) {
    g = g0;
    c = c0;
    Clusters cl;
    StepSolveWork work;
    grancorr::support::WorkerTeam team(1);
    SolverSettings set = sim.scene().solver;
    set.tolerance = 1e-11;
    set.max_iterations = 200000;
    set.relaxation = omega;
    return solve_step(g, c, cl, work, sim.law(), set, team);
  };
  Grains g1, g2;
  Contacts c1, c2;
  const SolveStats plain = solve(1.0, g1, c1), sor = solve(1.6, g2, c2);
  REQUIRE(plain.capped_clusters == 0);
  REQUIRE(sor.capped_clusters == 0);
  REQUIRE(static_cast<std::size_t>(plain.largest_cluster) >= 200);  // a real network, not pairs
  // Scale: the largest velocity change the solve makes.
  double dv = 0.0, diff = 0.0;
  for (std::size_t i = 0; i < g0.size(); ++i) {
    dv = std::max(dv, std::hypot(g1.cx[i] - g0.cx[i], g1.cy[i] - g0.cy[i]));
    diff = std::max(diff, std::hypot(g2.cx[i] - g1.cx[i], g2.cy[i] - g1.cy[i]));
  }
  REQUIRE(dv > 0.0);
  // Both end with Jacobi residuals ≤ 16·10⁻¹¹ of the mean impulse. Measured: 2·10⁻¹¹ of the
  // velocity change (and of Σ P_n); 10⁻⁸ leaves three decades for other seeds and compilers and is
  // still far below any effect of the solver tolerances used in runs (≥ 10⁻⁶).
  CHECK(diff <= 1e-8 * dv);
  // The pressure's contact part, Σ P_n over contacts, to the same relative size.
  double p1 = 0.0, p2 = 0.0;
  for (double p : c1.pn) p1 += p;
  for (double p : c2.pn) p2 += p;
  CHECK(std::abs(p2 - p1) <= 1e-8 * p1);
  CHECK(sor.contact_updates < plain.contact_updates);  // the point of it
}

TEST_CASE("the compliant normal local solve satisfies its law; eta = 0 is the rigid solve", "[sim][nlgs]") {
  // 0 ≤ P ⊥ u0 + W P − max(τ_imp, τ_gap − η W P) ≥ 0, checked on random inputs (u = O(1),
  // so 10⁻¹² is a few hundred ulp of the terms).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0), w(0.2, 2.0), eta(0.0, 0.5), coin(0.0, 1.0);
  for (int n = 0; n < 20000; ++n) {
    const double u0 = u(rng), W = w(rng), h = n % 4 == 0 ? 0.0 : eta(rng);
    const NormalTargets t{coin(rng) < 0.3 ? -std::numeric_limits<double>::infinity() : u(rng), u(rng)};
    const double P = local_solve_normal_compliant(u0, t, W, h).pn;
    const double phi = u0 + W * P - std::max(t.impact, t.gap - h * W * P);
    REQUIRE(P >= 0.0);
    REQUIRE(phi >= -1e-12);
    if (P > 0.0) REQUIRE(std::abs(phi) <= 1e-12);
    if (h == 0.0) REQUIRE(P == local_solve_normal(u0, std::max(t.impact, t.gap), W).pn);
  }
}

TEST_CASE("a compliant dense step ends at the solution of the compliant law", "[sim][nlgs]") {
  // Brute-force check of every contact after a tight solve with η = 0.05: 0 ≤ P_n ⊥ u⁺_n −
  // max(τ_imp, τ_gap − η W_nn P_n) ≥ 0 (and |P_t| ≤ μ P_n), the law of solve/contact_law.hpp.
  const double mu = GENERATE(0.0, 0.3);
  INFO("mu = " << mu);
  Simulation sim = dense_state_before_solve(1600, mu, 5);
  Grains g = sim.grains();
  Contacts c = sim.contacts();
  ContactLaw law = sim.law();
  law.compliance = 0.05;
  SolverSettings set = sim.scene().solver;
  set.tolerance = 1e-11;
  set.max_iterations = 200000;
  Clusters cl;
  StepSolveWork work;
  grancorr::support::WorkerTeam team(1);
  const SolveStats st = solve_step(g, c, cl, work, law, set, team);
  REQUIRE(st.capped_clusters == 0);
  REQUIRE(static_cast<std::size_t>(st.largest_cluster) >= 200);
  double scale = 0.0, worst = 0.0, worst_gap_part = 0.0;
  std::size_t compliant_binding = 0;
  for (std::size_t k = 0; k < c.size(); ++k) scale = std::max(scale, std::abs(c.un_pre[k]));
  for (std::size_t k = 0; k < c.size(); ++k) {
    const NormalTargets t = normal_targets(c, k, law);
    const double un = normal_velocity(g, c, k, law.shear_rate);
    const double bound = std::max(t.impact, t.gap - law.compliance * c.wnn[k] * c.pn[k]);
    REQUIRE(c.pn[k] >= 0.0);
    REQUIRE(std::abs(c.pt[k]) <= mu * c.pn[k] * (1.0 + 1e-12));
    worst = std::max(worst, bound - un);                               // violation
    if (c.pn[k] > 0.0) worst = std::max(worst, std::abs(un - bound));  // complementarity
    if (c.pn[k] > 0.0 && t.gap - law.compliance * c.wnn[k] * c.pn[k] > t.impact) {
      ++compliant_binding;
      worst_gap_part = std::max(worst_gap_part, law.compliance * c.wnn[k] * c.pn[k]);
    }
  }
  // The Jacobi residual is ≤ 16·10⁻¹¹ of the mean impulse; in velocity that is ~10⁻⁹ of the
  // approach speeds (measured below 10⁻¹⁰ of them): 10⁻⁷ is a loose bound that a wrong law (the
  // rigid or a mis-scaled compliant target) fails by orders of magnitude (the compliant part
  // itself is worst_gap_part).
  INFO("scale " << scale << ", worst " << worst << ", compliant contacts " << compliant_binding
                << ", largest compliant part " << worst_gap_part);
  REQUIRE(compliant_binding > 100);
  CHECK(worst <= 1e-7 * scale);
  CHECK(worst_gap_part > 1e3 * worst);
}
