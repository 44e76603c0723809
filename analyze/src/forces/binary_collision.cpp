#include "grancorr/analyze/forces/binary_collision.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace grancorr::analyze {

std::vector<double> binary_collision_forces(const formats::FrameContacts& contacts, const std::vector<double>& mass,
                                            const CollisionParameters& p) {
  if (!(p.time_step > 0.0) || !std::isfinite(p.time_step)) {
    throw std::invalid_argument("binary-collision force: time_step must be > 0 (got " + std::to_string(p.time_step) +
                                ")");
  }
  if (!(p.restitution >= 0.0 && p.restitution <= 1.0)) {
    throw std::invalid_argument("binary-collision force: restitution_normal must lie in [0, 1] (got " +
                                std::to_string(p.restitution) + ")");
  }
  const std::size_t k = contacts.size();
  if (contacts.velocity_normal_pre.size() != k) {
    throw std::invalid_argument("binary-collision force: the contacts carry no pre-solve normal velocities");
  }
  if (contacts.pair.size() != 2 * k) throw std::invalid_argument("binary-collision force: pair array is not 2K long");
  std::vector<double> out(k, 0.0);
  const auto n = static_cast<std::int64_t>(mass.size());
  for (std::size_t c = 0; c < k; ++c) {
    const std::int64_t i = contacts.pair[2 * c];
    const std::int64_t j = contacts.pair[2 * c + 1];
    if (i < 0 || j < 0 || i >= n || j >= n) {
      throw std::invalid_argument("binary-collision force: contact " + std::to_string(c) + " names grain " +
                                  std::to_string(i < 0 || i >= n ? i : j) + " of " + std::to_string(n));
    }
    const double u = contacts.velocity_normal_pre[c];
    if (approaching(u)) {
      out[c] = binary_collision_force(mass[static_cast<std::size_t>(i)], mass[static_cast<std::size_t>(j)], u, p);
    }
  }
  return out;
}

}  // namespace grancorr::analyze
