#pragma once
// Lees–Edwards geometry shared by the simulator and the analyses: it is part of what a trajectory
// means, so it lives here once. Flow along x, gradient along y, the image above the cell shifted
// by +offset in x. The configuration is exactly periodic on the lattice h = [[Lx, offset],[0, Ly]]
// (columns are the lattice vectors).
#include <cmath>

namespace grancorr::formats {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// A Lagrange–Gauss-reduced basis (a, b) of a Lees–Edwards lattice (|a| ≤ |b|, |a·b| ≤ |a|²/2) and
// the inverse of the matrix [a b].
struct ReducedLattice {
  Vec2 a, b;
  double inv_xx = 0, inv_xy = 0, inv_yx = 0, inv_yy = 0;

  // The image of d whose coordinates in the reduced basis lie in [−1/2, 1/2]. Why it is enough for
  // |ℓ| < max_unique_separation() = area/(2|b|): an image v has reduced coordinates c_a = v·a*,
  // c_b = v·b* with |a*| = |b|/area and |b*| = |a|/area ≤ |a*|, so |v| below that limit forces
  // |c_a|, |c_b| < 1/2: the shortest image, when it is within the limit, is this one, found with
  // no search. When this image is at or beyond the limit, so is every image.
  [[nodiscard]] Vec2 image(double dx, double dy) const noexcept {
    double ca = inv_xx * dx + inv_xy * dy;
    double cb = inv_yx * dx + inv_yy * dy;
    ca -= std::nearbyint(ca);
    cb -= std::nearbyint(cb);
    return {ca * a.x + cb * b.x, ca * a.y + cb * b.y};
  }
};

struct LeesEdwardsBox {
  double Lx = 1.0;
  double Ly = 1.0;
  double offset = 0.0;  // Δ, kept in [0, Lx)

  // Minimum image of d = r_j − r_i (docs/references.md#simple-shear-sllod-and-lees-edwards): the y image first, then x
  // with its shift. It is the shortest lattice image whenever that image has |d_y| < Ly/2 and |d_x| < Lx/2 — always the
  // case for contacts and cell-list neighbours; for separations approaching max_unique_separation() in a flat or
  // strongly sheared box it may not be: use shortest_image().
  [[nodiscard]] Vec2 minimum_image(double dx, double dy) const noexcept {
    const double k = std::nearbyint(dy / Ly);
    dx -= k * offset;
    dx -= Lx * std::nearbyint(dx / Lx);
    dy -= k * Ly;
    return {dx, dy};
  }

  // The shortest lattice image of d (a search over the images near minimum_image()). Differs
  // from minimum_image() where |ℓ| nears max_unique_separation(), which can exceed Ly/2 (e.g.
  // Δ = Lx/2 in a 31 × 24 box: 13.02 > 12); the correlation analyses bin at this image.
  [[nodiscard]] Vec2 shortest_image(double dx, double dy) const noexcept;

  // Image index k (cells crossed in y) used by minimum_image; the lab relative velocity of the
  // image gains −k γ̇ Ly x̂.
  [[nodiscard]] double image_y(double dy) const noexcept { return std::nearbyint(dy / Ly); }

  // Wraps a position into [−Lx/2, Lx/2) × [−Ly/2, Ly/2). Returns the number of cells k crossed
  // in y (positive when the grain left through the top), so that callers can shift the lab
  // velocity by −k γ̇ Ly.
  int wrap(double& x, double& y) const noexcept {
    const double k = std::floor(y / Ly + 0.5);
    y -= k * Ly;
    x -= k * offset;
    x -= Lx * std::floor(x / Lx + 0.5);
    // Rounding can leave y == Ly/2 or x == Lx/2 exactly; fold them back into the half-open range.
    if (y >= 0.5 * Ly) y -= Ly;
    if (x >= 0.5 * Lx) x -= Lx;
    return static_cast<int>(k);
  }

  // Advances the offset by γ̇ Ly dt and keeps it wrapped in [0, Lx): an unbounded offset loses
  // precision after many steps.
  void advance(double shear_rate, double dt) noexcept { offset = wrap_offset(offset + shear_rate * Ly * dt); }

  [[nodiscard]] double wrap_offset(double d) const noexcept {
    d = std::fmod(d, Lx);
    if (d < 0.0) d += Lx;
    if (d >= Lx) d -= Lx;
    return d;
  }

  // Fractional coordinates s = h⁻¹ r (periodic on the unit square) and back.
  [[nodiscard]] Vec2 to_fractional(double x, double y) const noexcept {
    const double sy = y / Ly;
    return {(x - offset * sy) / Lx, sy};
  }
  [[nodiscard]] Vec2 from_fractional(double sx, double sy) const noexcept { return {Lx * sx + offset * sy, Ly * sy}; }

  [[nodiscard]] double area() const noexcept { return Lx * Ly; }

  // Largest |ℓ| for which every separation has a unique minimum image: half the smallest distance
  // between lattice planes of the reduced lattice. Computed from the Lagrange-reduced basis of h.
  [[nodiscard]] double max_unique_separation() const noexcept;

  // The Lagrange–Gauss reduction of h's columns, for image searches without a loop (see
  // ReducedLattice::image).
  [[nodiscard]] ReducedLattice reduced_lattice() const noexcept;
};

}  // namespace grancorr::formats
