#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "grancorr/formats/lees_edwards.hpp"

using grancorr::formats::LeesEdwardsBox;

TEST_CASE("wrap puts positions in the half-open cell and shifts x by the offset", "[lees_edwards]") {
  const LeesEdwardsBox box{10.0, 8.0, 3.0};
  double x = 1.0, y = 4.5;  // above the top: one image down, x shifted by −Δ
  const int k = box.wrap(x, y);
  CHECK(k == 1);
  CHECK(y == Approx(-3.5));
  CHECK(x == Approx(-2.0));
  double x2 = -5.0, y2 = -4.0;  // exactly on the lower edges: inside
  CHECK(box.wrap(x2, y2) == 0);
  CHECK(x2 == -5.0);
  CHECK(y2 == -4.0);
  double x3 = 5.0, y3 = 4.0;  // exactly on the upper edges: folded
  box.wrap(x3, y3);
  CHECK(y3 == Approx(-4.0));
  CHECK(x3 >= -5.0);
  CHECK(x3 < 5.0);
}

TEST_CASE("minimum image equals the brute-force nearest lattice image", "[lees_edwards]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (double offset : {0.0, 1e-9, 4.9, 5.0, 5.1, 10.0 - 1e-9}) {
    const LeesEdwardsBox box{10.0, 10.0, offset};
    const double lmax = box.max_unique_separation();
    for (int trial = 0; trial < 2000; ++trial) {
      const double dx = 10.0 * u(rng) * 3, dy = 10.0 * u(rng) * 3;
      const auto m = box.minimum_image(dx, dy);
      // Brute force over lattice images n a + k b.
      double best = 1e300;
      for (int k = -5; k <= 5; ++k)
        for (int n = -5; n <= 5; ++n) {
          const double ex = dx - n * box.Lx - k * box.offset, ey = dy - k * box.Ly;
          best = std::min(best, std::hypot(ex, ey));
        }
      // Within the unique-separation radius the two must agree exactly (up to rounding).
      if (best < lmax) CHECK(std::hypot(m.x, m.y) == Approx(best).margin(1e-12));
    }
  }
}

TEST_CASE("max_unique_separation is half the box for an unsheared square and shrinks with offset", "[lees_edwards]") {
  CHECK(LeesEdwardsBox{10.0, 10.0, 0.0}.max_unique_separation() == Approx(5.0));
  // Offset Lx/2: reduced basis (10,0),(5,10): spacing 100/sqrt(125).
  CHECK(LeesEdwardsBox{10.0, 10.0, 5.0}.max_unique_separation() == Approx(0.5 * 100.0 / std::sqrt(125.0)));
  // An offset of almost Lx is almost unsheared.
  CHECK(LeesEdwardsBox{10.0, 10.0, 10.0 - 1e-9}.max_unique_separation() == Approx(5.0).epsilon(1e-6));
}

TEST_CASE("the offset stays wrapped and exact after very many steps", "[lees_edwards]") {
  LeesEdwardsBox box{37.0, 37.0, 0.0};
  const double rate = 1.0, dt = 1e-3;
  // 10^7 steps is 10^4 strain: the unwrapped offset would be 3.7e5 and lose ~6 digits of x precision
  // relative to the wrapped value; the wrapped one stays within [0, Lx).
  long double exact = 0.0L;
  for (int i = 0; i < 1000000; ++i) {
    box.advance(rate, dt);
    exact += static_cast<long double>(rate) * 37.0L * static_cast<long double>(dt);
  }
  const double ref = std::fmod(static_cast<double>(exact), 37.0);
  CHECK(box.offset >= 0.0);
  CHECK(box.offset < 37.0);
  // Each step adds one rounding of a number below 2·Lx (≤ 1e-14 relative): 1e6 steps stay below 1e-8.
  // Compared on the circle: the reference may sit just below Lx while the offset wrapped to ~0.
  const double diff = std::abs(box.offset - ref);
  CHECK(std::min(diff, 37.0 - diff) < 1e-8);
}

TEST_CASE("shortest_image is the shortest lattice image, also where box.minimum_image is not", "[lees_edwards]") {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  for (auto box : {LeesEdwardsBox{31, 24, 15.5}, LeesEdwardsBox{12, 2.5, 6}, LeesEdwardsBox{10, 10, 0},
                   LeesEdwardsBox{10, 13, 9.9}}) {
    for (int k = 0; k < 2000; ++k) {
      const double dx = u(rng), dy = u(rng);
      double best = 1e300;
      for (int a = -30; a <= 30; ++a)
        for (int b = -30; b <= 30; ++b) {
          const double x = dx + a * box.Lx + b * box.offset, y = dy + b * box.Ly;
          best = std::min(best, x * x + y * y);
        }
      const auto s = box.shortest_image(dx, dy);
      REQUIRE(s.x * s.x + s.y * s.y == Approx(best).epsilon(1e-12));
    }
  }
  // (0, 13) in the 31 × 24 box at Δ = Lx/2 is its own shortest image (|ℓ| = 13 < the box limit
  // 13.02), but box.minimum_image, taking the y image first, returns (−15.5, −11).
  const LeesEdwardsBox box{31, 24, 15.5};
  REQUIRE(box.max_unique_separation() > 13.0);
  CHECK(box.shortest_image(0.0, 13.0).y == 13.0);
  CHECK(box.minimum_image(0.0, 13.0).y == -11.0);
}

TEST_CASE("the reduced-lattice image is the shortest image wherever that is within the box limit", "[lees_edwards]") {
  // Against the brute-force shortest image (itself tested above). Boxes: unsheared, offsets near
  // 0, Lx/2 and Lx, flat and tall; separations up to several box lengths, and many of them within
  // the limit (the half of the draws scaled into it).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside = 0, outside = 0;
  for (auto box : {LeesEdwardsBox{31, 24, 15.5}, LeesEdwardsBox{12, 2.5, 6}, LeesEdwardsBox{10, 10, 0},
                   LeesEdwardsBox{10, 13, 9.9}, LeesEdwardsBox{140, 140, 1e-9}, LeesEdwardsBox{140, 140, 139.99},
                   LeesEdwardsBox{8, 40, 3.1}}) {
    const auto r = box.reduced_lattice();
    const double lim = box.max_unique_separation();
    // The basis is reduced and spans the same lattice (unimodular: same area).
    CHECK(r.a.x * r.a.x + r.a.y * r.a.y <= r.b.x * r.b.x + r.b.y * r.b.y);
    CHECK(std::fabs(r.a.x * r.b.x + r.a.y * r.b.y) <= 0.5 * (r.a.x * r.a.x + r.a.y * r.a.y) * (1 + 1e-12));
    CHECK(std::fabs(r.a.x * r.b.y - r.b.x * r.a.y) == Approx(box.area()).epsilon(1e-12));
    for (int k = 0; k < 4000; ++k) {
      const double scale = (k % 2) ? 3.0 * std::max(box.Lx, box.Ly) : lim;
      const double dx = scale * u(rng), dy = scale * u(rng);
      const auto v = r.image(dx, dy);
      // v − d is a lattice vector: integer fractional coordinates in h (to rounding of ~L·1e-15).
      const auto f = box.to_fractional(v.x - dx, v.y - dy);
      CHECK(std::fabs(f.x - std::nearbyint(f.x)) < 1e-9);
      CHECK(std::fabs(f.y - std::nearbyint(f.y)) < 1e-9);
      const auto s = box.shortest_image(dx, dy);
      const double ls = std::hypot(s.x, s.y), lv = std::hypot(v.x, v.y);
      if (ls < lim) {
        ++inside;
        CHECK(std::hypot(v.x - s.x, v.y - s.y) < 1e-9 * lim);
      } else {
        ++outside;
        CHECK(lv >= lim * (1 - 1e-12));
      }
    }
  }
  CHECK(inside > 5000);
  CHECK(outside > 5000);
}
