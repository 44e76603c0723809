#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "packing.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

namespace {
double brute_min_gap(const Grains& g, const grancorr::formats::LeesEdwardsBox& box) {
  double m = 1e300;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
      m = std::min(m, std::sqrt(d.x * d.x + d.y * d.y) - g.radius[a] - g.radius[b]);
    }
  return m;
}
}  // namespace

TEST_CASE("packing reaches exactly nu without overlap, up to 0.84 with the paper's polydispersity", "[sim][packing]") {
  for (const double nu : {0.05, 0.5, 0.8, 0.84}) {
    Scene s;
    // Shaking near jamming costs more: 0.84 is tested on fewer grains.
    s.grains = test::sanitized ? 200 : (nu > 0.83 ? 400 : 1500);
    s.packing_fraction = nu;
    s.seed = 7;
    s = resolved(s);
    Grains g;
    grancorr::formats::LeesEdwardsBox box;
    const auto t0 = std::chrono::steady_clock::now();
    const PackingStats st = make_initial_state(s, g, box);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO("nu = " << nu << ": " << st.growth_steps << " growth steps, " << st.sweeps << " sweeps, " << sec << " s");
    double area = 0.0, dmin = 1e300, dmax = 0.0;
    for (std::size_t a = 0; a < g.size(); ++a) {
      area += M_PI * g.radius[a] * g.radius[a];
      dmin = std::min(dmin, 2 * g.radius[a]);
      dmax = std::max(dmax, 2 * g.radius[a]);
    }
    // ν is exact up to the rounding of the sums (a few ulp).
    CHECK(area / box.area() == Approx(nu).epsilon(1e-13));
    CHECK(dmin >= s.diameter_mean - s.diameter_halfwidth);
    CHECK(dmax <= s.diameter_mean + s.diameter_halfwidth);
    // Independent brute-force check of non-overlap.
    const double gap = brute_min_gap(g, box);
    CHECK(gap == Approx(st.min_gap).margin(1e-15));
    if (nu <= 0.8) {
      CHECK(gap > 0.0);  // strictly non-overlapping
    } else {
      // Very near jamming the final projection may stop with overlaps ≤ 10⁻³ of the pair
      // distance (sim/src/packing.hpp); it must be reported, and no larger.
      CHECK(gap > -1.01e-3 * (s.diameter_mean + s.diameter_halfwidth));
      CHECK(st.max_overlap == Approx(std::max(0.0, -gap)).margin(1e-15));
    }
    for (std::size_t a = 0; a < g.size(); ++a) {
      CHECK(std::abs(g.x[a]) <= 0.5 * box.Lx);
      CHECK(std::abs(g.y[a]) <= 0.5 * box.Ly);
    }
  }
}

TEST_CASE("the initial velocities have zero momentum and the requested temperature; a seed fixes the state",
          "[sim][packing]") {
  Scene s = test::flow(800, 0.3, 0.0, 11);
  s.initial_temperature = 2.0;
  s = resolved(s);
  Grains g, h;
  grancorr::formats::LeesEdwardsBox box, box2;
  make_initial_state(s, g, box);
  make_initial_state(s, h, box2);
  CHECK(g.x == h.x);
  CHECK(g.cy == h.cy);
  double px = 0, py = 0, scale = 0, mc2 = 0, m = 0;
  for (std::size_t a = 0; a < g.size(); ++a) {
    px += g.mass[a] * g.cx[a];
    py += g.mass[a] * g.cy[a];
    scale += g.mass[a] * (std::abs(g.cx[a]) + std::abs(g.cy[a]));
    mc2 += g.mass[a] * (g.cx[a] * g.cx[a] + g.cy[a] * g.cy[a]);
    m += g.mass[a];
  }
  CHECK(std::abs(px) < 1e-14 * scale);
  CHECK(std::abs(py) < 1e-14 * scale);
  // T = Σmc²/(2Σm) of 800 Gaussian pairs: relative standard error ≈ 1/√800 = 3.5 %; 4σ band.
  CHECK(0.5 * mc2 / m == Approx(2.0).epsilon(0.15));
  s.seed = 12;
  Grains k;
  make_initial_state(s, k, box2);
  CHECK(k.x != g.x);
}

TEST_CASE("too few grains for the box is an error, not a broken run", "[sim][packing]") {
  Scene s;
  s.grains = 3;
  s.packing_fraction = 0.8;
  s = resolved(s);
  Grains g;
  grancorr::formats::LeesEdwardsBox box;
  CHECK_THROWS_AS(make_initial_state(s, g, box), std::invalid_argument);
}
