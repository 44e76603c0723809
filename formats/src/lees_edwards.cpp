#include "grancorr/formats/lees_edwards.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace grancorr::formats {

ReducedLattice LeesEdwardsBox::reduced_lattice() const noexcept {
  Vec2 a{Lx, 0.0};
  Vec2 b{offset, Ly};
  auto norm2 = [](Vec2 v) { return v.x * v.x + v.y * v.y; };
  if (norm2(a) > norm2(b)) std::swap(a, b);
  for (int it = 0; it < 64; ++it) {
    const double mu = std::nearbyint((a.x * b.x + a.y * b.y) / norm2(a));
    b = {b.x - mu * a.x, b.y - mu * a.y};
    if (norm2(b) >= norm2(a)) break;
    std::swap(a, b);
  }
  ReducedLattice r;
  r.a = a;
  r.b = b;
  const double det = a.x * b.y - b.x * a.y;  // ± area: the reduction is unimodular
  r.inv_xx = b.y / det;
  r.inv_xy = -b.x / det;
  r.inv_yx = -a.y / det;
  r.inv_yy = a.x / det;
  return r;
}

double LeesEdwardsBox::max_unique_separation() const noexcept {
  // Half the smallest lattice-plane spacing of the reduced lattice bounds |ℓ| so that no pair has
  // two images within it (conservative: it is below half the shortest lattice vector), and it is
  // what a cell list of the reduced lattice can cover. The reduced basis has |a| ≤ |b|; the
  // smallest plane spacing is area/|b|.
  const ReducedLattice r = reduced_lattice();
  return 0.5 * area() / std::sqrt(std::max(r.a.x * r.a.x + r.a.y * r.a.y, r.b.x * r.b.x + r.b.y * r.b.y));
}

Vec2 LeesEdwardsBox::shortest_image(double dx, double dy) const noexcept {
  const Vec2 d0 = minimum_image(dx, dy);
  Vec2 best = d0;
  double best2 = d0.x * d0.x + d0.y * d0.y;
  // Images d0 + n2·(Δ, Ly) + n1·(Lx, 0). A shorter image has |y| < |d0|, so |n2| Ly ≤ |d0| + Ly/2;
  // for each row n2 the nearest x images are the rounding of −x0/Lx and its two neighbours.
  const int K2 = static_cast<int>(std::ceil(std::sqrt(best2) / Ly)) + 1;
  for (int n2 = -K2; n2 <= K2; ++n2) {
    const double y = d0.y + n2 * Ly;
    const double x0 = d0.x + n2 * offset;
    const double n1c = std::nearbyint(-x0 / Lx);
    for (double n1 = n1c - 1; n1 <= n1c + 1; n1 += 1.0) {
      const double x = x0 + n1 * Lx;
      const double r2 = x * x + y * y;
      if (r2 < best2) {
        best2 = r2;
        best = {x, y};
      }
    }
  }
  return best;
}

}  // namespace grancorr::formats
