// The discrete contact law of solve/contact_law.hpp, case by case, on a hand-made pair: which pairs enter
// the step's problem, which are impacting, their normal and tangential targets, frames, lever
// arms, Delassus diagonal and warm starts, each against a value computed here from the geometry.
#include <catch2/catch.hpp>
#include <cmath>

#include "detect/build_contacts.hpp"
#include "solve/contact_law.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;
using grancorr::formats::LeesEdwardsBox;

namespace {
constexpr double dt = 1e-3;
constexpr double alert = 0.5;

struct Pair {
  Grains g = test::two_grains(1.4, 1.0);  // radii 0.7 and 0.5: contact at |d| = 1.2
  LeesEdwardsBox box{20.0, 20.0, 0.0};
  NeighbourList nl;
  ContactLaw law;
  Contacts c;
  double max_overlap = 0.0;
};

// Grain j at gap `gap` from i along (cos a, sin a); relative normal velocity `un` (< 0: approach),
// split evenly between the grains; no shear, no spin unless set afterwards.
Pair make_pair(double gap, double un, double e, double angle = 0.0) {
  Pair p;
  const double nx = std::cos(angle), ny = std::sin(angle), dist = 1.2 + gap;
  p.g.x = {0.0, dist * nx};
  p.g.y = {0.0, dist * ny};
  p.g.cx = {-0.5 * un * nx, 0.5 * un * nx};
  p.g.cy = {-0.5 * un * ny, 0.5 * un * ny};
  p.nl.pairs.i = {0};
  p.nl.pairs.j = {1};
  p.nl.warm_n = {0.0};
  p.nl.warm_t = {0.0};
  p.law.restitution_normal = e;
  p.law.dt = dt;
  return p;
}

void build(Pair& p) { p.max_overlap = build_contacts(p.g, p.box, p.law, alert, p.nl, p.c); }
}  // namespace

// Gaps are computed as |d| − r_i − r_j from positions of order 1: rounding ~1e-16, so values
// derived from g/dt carry ~1e-13 absolute error at dt = 1e-3; 1e-12 covers it with margin.
constexpr double tol = 1e-12;

TEST_CASE("a pair that the free motion closes within the step is impacting: target -e u_n", "[sim][contacts]") {
  for (const double e : {0.0, 0.5, 1.0}) {
    // g = 1e-3, u_n = −2: g + dt u_n = −1e-3 ≤ 0.
    Pair p = make_pair(1e-3, -2.0, e, 0.3);
    build(p);
    REQUIRE(p.c.size() == 1);
    CHECK(p.c.gap[0] == Approx(1e-3).margin(tol));
    CHECK(p.c.un_pre[0] == Approx(-2.0).margin(tol));
    // −g/dt = −1 < −e u_n = 2e: restitution wins. For e = 0 the target is 0 although g > 0: the
    // pair stops at its start-of-step gap (the early impact of order dt|u_n| the README states).
    CHECK(p.c.target_n[0] == Approx(2.0 * e).margin(tol));
    CHECK(p.max_overlap == 0.0);
  }
}

TEST_CASE("a pair that the free motion does not close is only kept from penetrating: target -g/dt", "[sim][contacts]") {
  // Approaching: g = 4e-3, u_n = −2, g + dt u_n = +2e-3: not impacting, τ_n = −g/dt = −4 whatever e.
  for (const double e : {0.0, 0.7}) {
    Pair p = make_pair(4e-3, -2.0, e, 1.1);
    build(p);
    REQUIRE(p.c.size() == 1);
    CHECK(p.c.target_n[0] == Approx(-4.0).margin(tol));
  }
  // Receding: g = 1e-3, u_n = +1: τ_n = −1 (the pair may close at most to contact).
  Pair p = make_pair(1e-3, 1.0, 0.5, -2.0);
  build(p);
  REQUIRE(p.c.size() == 1);
  CHECK(p.c.target_n[0] == Approx(-1.0).margin(tol));
}

TEST_CASE("an overlapping pair gets the gap correction when it exceeds restitution", "[sim][contacts]") {
  // g = −1e-3 (overlap), slow approach u_n = −0.1: impacting, −g/dt = 1 > −e u_n = 0.05.
  Pair p = make_pair(-1e-3, -0.1, 0.5, 0.7);
  build(p);
  REQUIRE(p.c.size() == 1);
  CHECK(p.c.target_n[0] == Approx(1.0).margin(tol));
  CHECK(p.max_overlap == Approx(1e-3).margin(tol));
  // Overlapping but receding slower than the overlap closes (g + dt u_n = −5e-4 ≤ 0): still
  // impacting, and the gap term pushes it apart to zero gap at the end of the step.
  Pair q = make_pair(-1e-3, 0.5, 0.5, 0.7);
  build(q);
  REQUIRE(q.c.size() == 1);
  CHECK(q.c.target_n[0] == Approx(1.0).margin(tol));
  // Fast approach with e = 1: restitution wins over the gap term (−e u_n = 3 > 1).
  Pair r = make_pair(-1e-3, -3.0, 1.0, 0.7);
  build(r);
  CHECK(r.c.target_n[0] == Approx(3.0).margin(tol));
}

TEST_CASE("pairs at or beyond the alert distance are not candidates", "[sim][contacts]") {
  Pair p = make_pair(0.6, -2.0, 0.5);
  build(p);
  CHECK(p.c.size() == 0);
  CHECK(p.max_overlap == 0.0);
}

TEST_CASE("frame, lever arms, Delassus diagonal, tangential target and warm start", "[sim][contacts]") {
  const double angle = 0.9, gap = 2e-3;
  for (const double mu : {0.0, 0.4}) {
    Pair p = make_pair(gap, -1.5, 0.3, angle);
    p.law.friction = mu;
    p.law.restitution_tangential = 0.4;
    p.g.cx[0] += 0.2;  // tangential motion: relative (−0.2, 0.35) besides the normal part
    p.g.cy[1] += 0.35;
    // Spin only with friction: without it no torque acts, and a frictionless run's ω stays 0.
    if (mu > 0.0) p.g.omega = {1.5, -2.5};
    p.nl.warm_n = {0.8};
    p.nl.warm_t = {-0.3};
    build(p);
    REQUIRE(p.c.size() == 1);
    const double nx = std::cos(angle), ny = std::sin(angle), dist = 1.2 + gap;
    CHECK(p.c.nx[0] == Approx(nx).margin(tol));
    CHECK(p.c.ny[0] == Approx(ny).margin(tol));
    CHECK(p.c.dist[0] == Approx(dist).margin(tol));
    const double mi = 3.14159265358979323846 * 0.49, mj = 3.14159265358979323846 * 0.25;
    CHECK(p.c.wnn[0] == Approx(1.0 / mi + 1.0 / mj).epsilon(1e-14));
    CHECK(p.c.un_pre[0] == Approx(-1.5 + (-0.2) * nx + 0.35 * ny).margin(tol));
    CHECK(p.c.pn[0] == 0.8);
    if (mu == 0.0) {
      // Without friction: u_t = Δc·t (recorded), no tangential columns, no tangential warm start.
      CHECK(!p.c.tangential);
      CHECK(p.c.target_t.empty());
      CHECK(p.c.arm_i.empty());
      CHECK(p.c.arm_j.empty());
      CHECK(p.c.wtt.empty());
      CHECK(p.c.ut_pre[0] == Approx(-(-0.2) * ny + 0.35 * nx).margin(tol));
      CHECK(p.c.pt[0] == 0.0);
      continue;
    }
    CHECK(p.c.tangential);
    // Contact point divides d in the ratio r_i : r_j, so the arms sum to |d| (angular momentum).
    CHECK(p.c.arm_i[0] == Approx(0.7 * dist / 1.2).margin(tol));
    CHECK(p.c.arm_i[0] + p.c.arm_j[0] == Approx(dist).margin(tol));
    const double Ii = 0.5 * mi * 0.49, Ij = 0.5 * mj * 0.25;
    const double ai = p.c.arm_i[0], aj = p.c.arm_j[0];
    CHECK(p.c.wtt[0] == Approx(1.0 / mi + 1.0 / mj + ai * ai / Ii + aj * aj / Ij).epsilon(1e-14));
    // u_t = Δc·t − ω_i ℓ_i − ω_j ℓ_j with t = (−n_y, n_x); the normal part of Δc has no t component.
    const double ut = -(-0.2) * ny + 0.35 * nx - 1.5 * ai - (-2.5) * aj;
    CHECK(p.c.ut_pre[0] == Approx(ut).margin(tol));
    CHECK(p.c.target_t[0] == Approx(0.4 * ut).margin(tol));
    CHECK(p.c.pt[0] == -0.3);
  }
}
