// observe() against a brute-force evaluation of the definitions in observables.hpp on a random
// state: stress (kinetic + contact parts), temperature, kinetic energy with rotation, contact
// count, coordination and the largest overlap (over every candidate, by the minimum image).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "grancorr/sim/observables.hpp"

using namespace grancorr::sim;
using grancorr::formats::LeesEdwardsBox;

namespace {
constexpr double dt = 2e-3;

struct State {
  Grains g;
  LeesEdwardsBox box{20.0, 18.0, 7.3};
  Contacts c;
};

// N grains at random in the box (some overlapping), every pair within r_i + r_j + 0.3 a candidate
// whose frame is that of the current positions; half of the candidates carry an impulse.
State make_state(std::uint64_t seed, bool spin) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  const std::size_t n = 300;
  std::vector<double> diameter(n);
  for (auto& d : diameter) d = 1.0 + 0.8 * u(rng);
  s.g.resize_from_diameters(diameter);
  for (std::size_t a = 0; a < n; ++a) {
    s.g.x[a] = (u(rng) - 0.5) * s.box.Lx;
    s.g.y[a] = (u(rng) - 0.5) * s.box.Ly;
    s.g.cx[a] = u(rng) - 0.5;
    s.g.cy[a] = u(rng) - 0.5;
    if (spin) s.g.omega[a] = 2.0 * (u(rng) - 0.5);
  }
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const auto d = s.box.minimum_image(s.g.x[b] - s.g.x[a], s.g.y[b] - s.g.y[a]);
      const double dist = std::hypot(d.x, d.y);
      if (dist >= s.g.radius[a] + s.g.radius[b] + 0.3) continue;
      s.c.i.push_back(static_cast<std::int32_t>(a));
      s.c.j.push_back(static_cast<std::int32_t>(b));
      s.c.nx.push_back(d.x / dist);
      s.c.ny.push_back(d.y / dist);
      s.c.dist.push_back(dist);
      const bool carrying = u(rng) < 0.5;
      const double pn = carrying ? u(rng) : 0.0;
      s.c.pn.push_back(pn);
      s.c.pt.push_back(spin && carrying ? (u(rng) - 0.5) * pn : 0.0);
    }
  return s;
}

struct Brute {
  double stress[2][2] = {{0, 0}, {0, 0}};
  double temperature = 0, kinetic_energy = 0, coordination = 0, max_overlap = 0;
  std::int64_t contact_count = 0;
};

// The definitions of observables.hpp, term by term: F = P/dt per contact, the overlap by the
// formats' minimum image and a square root for every candidate.
Brute brute(const State& s, double max_overlap_start) {
  Brute r;
  const double area = s.box.Lx * s.box.Ly;
  double m = 0, mc2 = 0;
  for (std::size_t a = 0; a < s.g.size(); ++a) {
    const double vx = s.g.cx[a], vy = s.g.cy[a];
    m += s.g.mass[a];
    mc2 += s.g.mass[a] * (vx * vx + vy * vy);
    r.kinetic_energy +=
        0.5 * s.g.mass[a] * (vx * vx + vy * vy) + 0.5 * s.g.omega[a] * s.g.omega[a] / s.g.inv_inertia[a];
    r.stress[0][0] += s.g.mass[a] * vx * vx / area;
    r.stress[0][1] += s.g.mass[a] * vx * vy / area;
    r.stress[1][0] += s.g.mass[a] * vy * vx / area;
    r.stress[1][1] += s.g.mass[a] * vy * vy / area;
  }
  r.temperature = 0.5 * mc2 / m;
  std::vector<int> touched(s.g.size(), 0);
  double overlap = max_overlap_start;
  for (std::size_t k = 0; k < s.c.i.size(); ++k) {
    const auto a = static_cast<std::size_t>(s.c.i[k]), b = static_cast<std::size_t>(s.c.j[k]);
    const auto d = s.box.minimum_image(s.g.x[b] - s.g.x[a], s.g.y[b] - s.g.y[a]);
    overlap = std::max(overlap, s.g.radius[a] + s.g.radius[b] - std::hypot(d.x, d.y));
    if (!(s.c.pn[k] > 0.0)) continue;
    ++r.contact_count;
    touched[a] = touched[b] = 1;
    const double nx = s.c.nx[k], ny = s.c.ny[k];
    const double f[2] = {(s.c.pn[k] * nx - s.c.pt[k] * ny) / dt, (s.c.pn[k] * ny + s.c.pt[k] * nx) / dt};
    const double l[2] = {s.c.dist[k] * nx, s.c.dist[k] * ny};
    for (int p = 0; p < 2; ++p)
      for (int q = 0; q < 2; ++q) r.stress[p][q] += l[p] * f[q] / area;
  }
  const auto with = std::count(touched.begin(), touched.end(), 1);
  r.coordination = 2.0 * static_cast<double>(r.contact_count) / static_cast<double>(with);
  r.max_overlap = std::max(0.0, overlap);
  return r;
}
}  // namespace

// Sums of ~10³ terms of order 1–10³ taken in another association (per term divisions by dt and
// by the area against one at the end): relative differences of a few 10⁻¹⁴; 1e-12 bounds them.
constexpr double rel = 1e-12;
// An overlap r_i + r_j − |d| of order 0.1 differs by a rounding of |d| ≈ 1.4 (hypot against
// the square root of the sum of squares): 2.2e-16 per ulp; 1e-15 allows a few ulps.
constexpr double overlap_margin = 1e-15;

TEST_CASE("observe() equals the definitions evaluated term by term", "[sim][observables]") {
  for (const bool spin : {false, true}) {
    const State s = make_state(spin ? 11 : 7, spin);
    REQUIRE(s.c.i.size() > 500);
    const Observables o = observe(s.g, s.box, s.c, dt, 0.0);
    const Brute b = brute(s, 0.0);
    for (int p = 0; p < 2; ++p)
      for (int q = 0; q < 2; ++q)  // off-diagonal sums may cancel: the margin is relative to the trace
        CHECK(o.stress[p][q] == Approx(b.stress[p][q]).epsilon(rel).margin(rel * (b.stress[0][0] + b.stress[1][1])));
    CHECK(o.temperature == Approx(b.temperature).epsilon(rel));
    CHECK(o.kinetic_energy == Approx(b.kinetic_energy).epsilon(rel));
    CHECK(o.contact_count == b.contact_count);
    CHECK(o.coordination == b.coordination);
    // Random placement overlaps some pairs by a sizeable fraction of a diameter.
    REQUIRE(b.max_overlap > 0.05);
    CHECK(o.max_overlap == Approx(b.max_overlap).margin(overlap_margin));
  }
}

TEST_CASE("observe()'s largest overlap: the start-of-step value when larger, 0 when nothing overlaps",
          "[sim][observables]") {
  State s = make_state(3, false);
  const double largest = brute(s, 0.0).max_overlap;
  // A larger start-of-step overlap is reported as it is (no candidate raises it).
  CHECK(observe(s.g, s.box, s.c, dt, 2.0 * largest).max_overlap == 2.0 * largest);
  // Grains shrunk until no candidate overlaps: the maximum of negative overlaps and +0 is +0.
  double shrink = 1.0;
  for (std::size_t k = 0; k < s.c.i.size(); ++k)
    shrink = std::min(
        shrink, 0.5 * s.c.dist[k] /
                    (s.g.radius[static_cast<std::size_t>(s.c.i[k])] + s.g.radius[static_cast<std::size_t>(s.c.j[k])]));
  for (auto& r : s.g.radius) r *= shrink;
  REQUIRE(brute(s, 0.0).max_overlap == 0.0);
  const double o = observe(s.g, s.box, s.c, dt, 0.0).max_overlap;
  CHECK(o == 0.0);
  CHECK(!std::signbit(o));
  // Two grains enlarged to overlap their neighbours: the same maximum as the brute force's.
  s.g.radius[static_cast<std::size_t>(s.c.i[0])] += 0.6 * s.c.dist[0];
  s.g.radius[static_cast<std::size_t>(s.c.j[0])] += 0.6 * s.c.dist[0];
  CHECK(observe(s.g, s.box, s.c, dt, 0.0).max_overlap == Approx(brute(s, 0.0).max_overlap).margin(overlap_margin));
  CHECK(brute(s, 0.0).max_overlap > 0.0);
}

TEST_CASE("coordination: a hand-built frame, and the pooled z of a series without contacts in some frames",
          "[sim][observables][coordination]") {
  // 10 grains: a binary contact 0–1, a chain 2–3–4 (two contacts), a candidate 5–6 without
  // impulse, grains 7–9 free. Carrying contacts K = 3 among 5 contacting grains: z = 6/5 = 1.2,
  // contacting fraction 5/10.
  State s;
  s.g.resize_from_diameters(std::vector<double>(10, 1.0));
  for (std::size_t a = 0; a < 10; ++a) {
    s.g.x[a] = -9.0 + 1.9 * static_cast<double>(a);
    s.g.y[a] = 0.0;
  }
  auto contact = [&](int a, int b, double pn) {
    s.c.i.push_back(a);
    s.c.j.push_back(b);
    s.c.nx.push_back(1.0);
    s.c.ny.push_back(0.0);
    s.c.dist.push_back(1.9);
    s.c.pn.push_back(pn);
    s.c.pt.push_back(0.0);
  };
  contact(0, 1, 0.5);
  contact(2, 3, 0.1);
  contact(3, 4, 0.2);
  contact(5, 6, 0.0);
  const Observables o = observe(s.g, s.box, s.c, dt, 0.0);
  CHECK(o.contact_count == 3);
  CHECK(o.contacting == 5);
  CHECK(o.coordination == Approx(1.2).epsilon(1e-15));
  // A series: that frame (z 1.2, fraction 0.5), a binary frame (z 1, fraction 0.2) and two
  // frames without contacts (z 0, fraction 0). Pooled: (1.2·0.5 + 1·0.2)/(0.5 + 0.2) = 8/7; the
  // mean over all frames would give 0.55, the mean over frames with contacts 1.1.
  const Coordination c = pooled_coordination({1.2, 0.0, 1.0, 0.0}, {0.5, 0.0, 0.2, 0.0});
  CHECK(c.z == Approx(8.0 / 7.0).epsilon(1e-15));
  CHECK(c.contacting_fraction == Approx(0.7 / 4).epsilon(1e-15));
  CHECK(c.frames_with_contacts == 0.5);
  CHECK(pooled_coordination({}, {}).z == 0.0);
  CHECK(pooled_coordination({0.0, 0.0}, {0.0, 0.0}).z == 0.0);
  CHECK_THROWS_AS(pooled_coordination({1.0}, {}), std::invalid_argument);
}
