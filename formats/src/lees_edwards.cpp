#include "grancorr/formats/lees_edwards.hpp"

#include <algorithm>
#include <utility>

namespace grancorr::formats {

double LeesEdwardsBox::max_unique_separation() const noexcept {
  // Lagrange–Gauss reduction of the basis a = (Lx, 0), b = (Δ, Ly). Half the smallest lattice-plane
  // spacing bounds |ℓ| so that no pair has two images within it (conservative: it is below half
  // the shortest lattice vector), and it is what a cell list of the reduced lattice can cover.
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
  // The reduced basis has |a| <= |b|; the smallest plane spacing is area/|b|.
  return 0.5 * area() / std::sqrt(std::max(norm2(a), norm2(b)));
}

}  // namespace grancorr::formats
