// Tests of the binary-collision force of Eq. 4 (analyze/binary_collision.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "grancorr/analyze/forces/binary_collision.hpp"

using namespace grancorr::analyze;
using grancorr::formats::FrameContacts;

TEST_CASE("F_bc on hand-made contacts", "[force][binary_collision]") {
  // Grains 0 (m = 2), 1 (m = 3), 2 (m = 1). μ01 = 6/5, μ12 = 3/4.
  const std::vector<double> mass{2.0, 3.0, 1.0};
  FrameContacts c;
  c.pair = {0, 1, 1, 2, 2, 0};
  c.normal = {1, 0, 0, 1, -1, 0};
  c.force_normal = {1, 1, 1};
  c.velocity_normal_pre = {-1.5, -0.2, 0.4};  // approaching, approaching, separating
  const CollisionParameters p{0.75, 0.01};
  const auto f = binary_collision_forces(c, mass, p);
  REQUIRE(f.size() == 3);
  CHECK(f[0] == Approx(1.75 * 1.2 * 1.5 / 0.01).epsilon(1e-14));  // 315
  CHECK(f[0] == Approx(315.0).epsilon(1e-14));
  CHECK(f[1] == Approx(1.75 * 0.75 * 0.2 / 0.01).epsilon(1e-14));  // 26.25
  CHECK(f[2] == 0.0);                                              // separating: no collision
  CHECK(approaching(-1e-300));
  CHECK_FALSE(approaching(0.0));
  // e = 0: perfectly inelastic, F = μ|u|/dt; e = 1: twice that.
  CHECK(binary_collision_force(2.0, 2.0, -1.0, {0.0, 0.5}) == Approx(2.0));
  CHECK(binary_collision_force(2.0, 2.0, -1.0, {1.0, 0.5}) == Approx(4.0));
}

TEST_CASE("the impulse F_bc dt turns the normal relative velocity u into -e u and conserves momentum",
          "[force][binary_collision]") {
  // Independent of the formula: apply J = F_bc dt along n (on j; −J n on i) to random 2D
  // velocities and check the impact law of Eq. 1 and momentum conservation, to rounding.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), m(0.5, 3.0), e(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double mi = m(rng), mj = m(rng), th = 3.0 * u(rng);
    const double nx = std::cos(th), ny = std::sin(th);
    double vi[2] = {u(rng), u(rng)}, vj[2] = {u(rng), u(rng)};
    const double un = (vj[0] - vi[0]) * nx + (vj[1] - vi[1]) * ny;
    if (!approaching(un)) continue;
    const CollisionParameters p{e(rng), 1e-3};
    const double J = binary_collision_force(mi, mj, un, p) * p.time_step;
    const double px = mi * vi[0] + mj * vj[0], py = mi * vi[1] + mj * vj[1];
    vi[0] -= J / mi * nx;
    vi[1] -= J / mi * ny;
    vj[0] += J / mj * nx;
    vj[1] += J / mj * ny;
    const double un_after = (vj[0] - vi[0]) * nx + (vj[1] - vi[1]) * ny;
    CHECK(un_after == Approx(-p.restitution * un).margin(1e-12));
    CHECK(mi * vi[0] + mj * vj[0] == Approx(px).margin(1e-12));
    CHECK(mi * vi[1] + mj * vj[1] == Approx(py).margin(1e-12));
  }
}

TEST_CASE("F_bc rejects missing velocities, bad indices and unphysical parameters", "[force][binary_collision]") {
  FrameContacts c;
  c.pair = {0, 1};
  c.normal = {1, 0};
  c.force_normal = {1};
  CHECK_THROWS_AS(binary_collision_forces(c, {1, 1}, {0.5, 0.1}), std::invalid_argument);  // no velocities
  c.velocity_normal_pre = {-1};
  CHECK_THROWS_AS(binary_collision_forces(c, {1}, {0.5, 0.1}), std::invalid_argument);     // grain 1 of 1
  CHECK_THROWS_AS(binary_collision_forces(c, {1, 1}, {0.5, 0.0}), std::invalid_argument);  // dt = 0
  CHECK_THROWS_AS(binary_collision_forces(c, {1, 1}, {1.5, 0.1}), std::invalid_argument);  // e > 1
  CHECK(binary_collision_forces(c, {1, 1}, {0.5, 0.1}).at(0) == Approx(7.5));
}

TEST_CASE("equality with the binary force is relative and needs an approaching contact", "[force][binary_collision]") {
  CHECK(equals_binary_force(100.0, 100.0, 0.0));
  CHECK(equals_binary_force(100.005, 100.0, 1e-4));
  CHECK_FALSE(equals_binary_force(100.02, 100.0, 1e-4));
  CHECK_FALSE(equals_binary_force(99.98, 100.0, 1e-4));
  CHECK_FALSE(equals_binary_force(0.0, 0.0, 1e-4));  // not approaching: F_bc = 0
}
