#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <utility>

#include "detect/build_contacts.hpp"
#include "detect/cell_list.hpp"
#include "solve/contact_rows.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;
using grancorr::formats::LeesEdwardsBox;

namespace {
// Random (overlapping) grains: the cell list must not care about physics.
Grains random_grains(std::size_t n, const LeesEdwardsBox& box, unsigned seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<double> d(n);
  for (auto& x : d) x = 1.4 + 0.364 * (2 * u() - 1);
  Grains g;
  g.resize_from_diameters(d);
  for (std::size_t a = 0; a < n; ++a) {
    g.x[a] = (u() - 0.5) * box.Lx;
    g.y[a] = (u() - 0.5) * box.Ly;
    box.wrap(g.x[a], g.y[a]);
  }
  return g;
}

std::set<std::pair<int, int>> brute(const Grains& g, const LeesEdwardsBox& box, double extra) {
  std::set<std::pair<int, int>> s;
  for (std::size_t a = 0; a < g.size(); ++a)
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
      const double cut = g.radius[a] + g.radius[b] + extra;
      if (d.x * d.x + d.y * d.y < cut * cut) s.insert({static_cast<int>(a), static_cast<int>(b)});
    }
  return s;
}
}  // namespace

TEST_CASE("Lees-Edwards cell list finds every pair exactly once, at any offset", "[sim][cell_list]") {
  const double Lx = 37.3, Ly = 29.1;
  for (const double frac : {0.0, 1e-13, 0.25, 0.5, 0.5 + 1e-12, 0.731, 1.0 - 1e-12}) {
    LeesEdwardsBox box{Lx, Ly, 0.0};
    box.offset = box.wrap_offset(frac * Lx);
    const Grains g = random_grains(700, box, 3u + static_cast<unsigned>(frac * 1000));
    for (const int threads : {1, 2}) {
      PairList pl;
      find_pairs(g, box, 0.25, pl, threads);
      INFO("offset = " << box.offset << ", threads = " << threads);
      // Sorted strictly: no duplicate.
      for (std::size_t k = 1; k < pl.size(); ++k)
        REQUIRE((pl.i[k - 1] < pl.i[k] || (pl.i[k - 1] == pl.i[k] && pl.j[k - 1] < pl.j[k])));
      std::set<std::pair<int, int>> got;
      for (std::size_t k = 0; k < pl.size(); ++k) got.insert({pl.i[k], pl.j[k]});
      const auto want = brute(g, box, 0.25);
      CHECK(got == want);
      CHECK(want.size() > 500);  // the test has something to find
    }
  }
}

TEST_CASE("a contact across the shifted boundary has the right separation and relative velocity",
          "[sim][cell_list][contacts]") {
  const double Lx = 20.0, Ly = 20.0, gamma = 1.0;
  for (const double frac : {1e-9, 0.5, 1.0 - 1e-9}) {
    LeesEdwardsBox box{Lx, Ly, 0.0};
    box.offset = box.wrap_offset(frac * Lx);
    Grains g = test::two_grains(1.4, 1.0);
    // i near the top; j near the bottom, placed so that its image above (x + Δ, y + Ly) is 1.25
    // away from i along a tilted direction.
    g.x[0] = 3.0;
    g.y[0] = 0.5 * Ly - 0.4;
    const double dx = 0.6, dy = std::sqrt(1.25 * 1.25 - dx * dx);
    double xj = g.x[0] + dx - box.offset, yj = g.y[0] + dy - Ly;
    box.wrap(xj, yj);
    g.x[1] = xj;
    g.y[1] = yj;
    g.cx = {0.3, -0.2};
    g.cy = {0.1, 0.05};
    PairList pl;
    find_pairs(g, box, 0.5, pl);
    REQUIRE(pl.size() == 1);
    NeighbourList nl;
    nl.pairs = pl;
    nl.warm_n = {0.0};
    nl.warm_t = {0.0};
    ContactLaw law;
    law.shear_rate = gamma;
    law.dt = 1e-3;
    Contacts c;
    build_contacts(g, box, law, 0.5, nl, c);
    REQUIRE(c.size() == 1);
    INFO("offset " << box.offset);
    CHECK(c.dist[0] == Approx(1.25).epsilon(1e-12));
    CHECK(c.nx[0] * c.dist[0] == Approx(dx).epsilon(1e-10));
    CHECK(c.ny[0] * c.dist[0] == Approx(dy).epsilon(1e-10));
    // Lab velocities; j's image across the boundary moves with v_j − kγ̇Ly x̂, k = +1 here (the
    // image of j sits above the cell, y_j + Ly, which is minus the k of d = r_j − r_i).
    const double k = box.image_y(g.y[1] - g.y[0]);
    REQUIRE(k == -1.0);
    const double vix = g.cx[0] + gamma * g.y[0], vjx = g.cx[1] + gamma * g.y[1] - k * gamma * Ly;
    const double un = (vjx - vix) * c.nx[0] + (g.cy[1] - g.cy[0]) * c.ny[0];
    CHECK(c.un_pre[0] == Approx(un).epsilon(1e-12));
  }
}

TEST_CASE("the Lees-Edwards offset stays exact over very many steps", "[sim][cell_list]") {
  LeesEdwardsBox box{31.7, 31.7, 0.0};
  const double gamma = 1.0, dt = 1.3e-3;
  const long steps = test::sanitized ? 200000 : 2000000;
  for (long s = 0; s < steps; ++s) box.advance(gamma, dt);
  const long double exact = std::fmod(static_cast<long double>(steps) * gamma * box.Ly * dt, box.Lx);
  REQUIRE(box.offset >= 0.0);
  REQUIRE(box.offset < box.Lx);
  // Each wrapped addition rounds at the ulp of Lx (≈ 4e-15): a random walk of 2·10⁶ of them
  // stays far below 1e-9·Lx; an unwrapped offset of ~8·10⁴ Lx would carry errors ~1e-11 per step.
  CHECK(std::abs(static_cast<long double>(box.offset) - exact) < 1e-9L * box.Lx);
}

TEST_CASE("build_contacts into a used Contacts gives exactly the rows of a fresh one", "[sim][cell_list][contacts]") {
  // build_contacts resizes the columns of the last step instead of clearing them (detect/build_contacts.cpp):
  // every row must still be rewritten, whatever the last step left (more rows, fewer, permuted).
  LeesEdwardsBox box{37.3, 29.1, 0.0};
  box.offset = box.wrap_offset(0.37 * box.Lx);
  Grains g = random_grains(700, box, 11u);
  std::mt19937_64 rng(5);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (std::size_t a = 0; a < g.size(); ++a) {
    g.cx[a] = u() - 0.5;
    g.cy[a] = u() - 0.5;
    g.omega[a] = u() - 0.5;
  }
  ContactLaw law;
  law.restitution_normal = 0.5;
  law.restitution_tangential = 0.2;
  law.friction = 0.3;
  law.shear_rate = 1.0;
  law.dt = 1e-3;
  NeighbourList nl;
  find_pairs(g, box, 0.5, nl.pairs);
  nl.warm_n.resize(nl.pairs.size());
  nl.warm_t.resize(nl.pairs.size());
  for (std::size_t s = 0; s < nl.pairs.size(); ++s) nl.warm_n[s] = u(), nl.warm_t[s] = u() - 0.5;
  Contacts fresh;
  const double overlap = build_contacts(g, box, law, 0.3, nl, fresh);
  REQUIRE(fresh.size() > 200);
  REQUIRE(fresh.size() < nl.pairs.size());       // some listed pairs are beyond the alert distance
  for (const double last_alert : {0.05, 0.5}) {  // fewer rows, then more rows than this step
    Contacts used;
    build_contacts(g, box, law, last_alert, nl, used);
    std::vector<std::int32_t> order(used.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::int32_t>(order.size() - 1 - k);
    permute_rows(used, order);
    used.round.assign(used.size(), 7);
    CHECK(build_contacts(g, box, law, 0.3, nl, used) == overlap);
    INFO("last alert " << last_alert);
    REQUIRE(used.size() == fresh.size());
    std::size_t mismatched = 0;
    // Compares column by column, in for_each_column's order (both objects walked in step).
    std::vector<const void*> cols_a, cols_b;
    std::vector<std::size_t> bytes;
    fresh.for_each_column([&](auto& v) { cols_a.push_back(v.data()), bytes.push_back(v.size() * sizeof(v[0])); });
    used.for_each_column([&](auto& v) { cols_b.push_back(v.data()); });
    for (std::size_t k = 0; k < cols_a.size(); ++k) mismatched += std::memcmp(cols_a[k], cols_b[k], bytes[k]) != 0;
    CHECK(mismatched == 0);
  }
}

TEST_CASE("near_image is minimum_image bit for bit, signed zeros included", "[sim][cell_list]") {
  std::mt19937_64 rng(17);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::size_t checked = 0, mismatched = 0;
  for (const double frac : {0.0, 0.3, 0.5, 1.0 - 1e-12}) {
    LeesEdwardsBox box{37.3, 29.1, 0.0};
    box.offset = box.wrap_offset(frac * box.Lx);
    std::vector<double> xs = {
        0.0,          -0.0,          1e-300, -1e-300, 0.25 * box.Lx, -0.25 * box.Lx, std::nextafter(0.25 * box.Lx, 0.0),
        0.5 * box.Lx, -0.99 * box.Lx};
    std::vector<double> ys = {
        0.0,          -0.0,         1e-300, -1e-300, 0.25 * box.Ly, -0.25 * box.Ly, std::nextafter(-0.25 * box.Ly, 0.0),
        0.5 * box.Ly, 0.99 * box.Ly};
    for (int k = 0; k < 2000; ++k) xs.push_back((2 * u() - 1) * box.Lx), ys.push_back((2 * u() - 1) * box.Ly);
    for (const double dx : xs)
      for (const double dy : {ys[0], ys[1], ys[2], ys[3], ys[4], ys[5], ys[6], ys[7], ys[8], ys[9 + checked % 2000]}) {
        const auto a = near_image(box, dx, dy), b = box.minimum_image(dx, dy);
        mismatched += !(same_bits(a.x, b.x) && same_bits(a.y, b.y));
        ++checked;
      }
  }
  CHECK(checked > 80000);
  CHECK(mismatched == 0);
}

TEST_CASE("max_norm2 is the running max of x^2 + y^2 in index order, for any length", "[sim][cell_list]") {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> nd;
  for (std::size_t n = 0; n < 40; ++n) {
    std::vector<double> x(n), y(n);
    for (std::size_t a = 0; a < n; ++a) x[a] = nd(rng), y[a] = nd(rng);
    if (n == 7) x.assign(n, -0.0), y.assign(n, 0.0);  // all zero: +0 as from the running max
    double want = 0.0;
    for (std::size_t a = 0; a < n; ++a) want = std::max(want, x[a] * x[a] + y[a] * y[a]);
    const double got = max_norm2(x, y);
    INFO("n = " << n);
    CHECK(std::memcmp(&got, &want, sizeof got) == 0);
  }
}
