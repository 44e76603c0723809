#include "grancorr/sim/observables.hpp"

#include "detect/cell_list.hpp"
#include "solve/impulses.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace grancorr::sim {

Observables observe(const Grains& g, const formats::LeesEdwardsBox& box, const Contacts& c, double dt,
                    double max_overlap_start, std::vector<unsigned char>& touched) {
  Observables o;
  const double inv_area = 1.0 / box.area();
  double m_total = 0.0, mc2 = 0.0, ke = 0.0;
  double kin[2][2] = {{0, 0}, {0, 0}};
  for (std::size_t a = 0; a < g.size(); ++a) {
    const double m = g.mass[a], vx = g.cx[a], vy = g.cy[a], w = g.omega[a];
    m_total += m;
    mc2 += m * (vx * vx + vy * vy);
    // The rotational term only where ω ≠ 0 (never when μ = 0): for ω = 0 it is +0, and adding +0
    // leaves the sum as it is, so the bits are those of the unconditional sum without a division.
    const double trans = 0.5 * m * (vx * vx + vy * vy);
    ke += w != 0.0 ? trans + 0.5 * w * w / g.inv_inertia[a] : trans;
    kin[0][0] += m * vx * vx;
    kin[0][1] += m * vx * vy;
    kin[1][1] += m * vy * vy;
    o.momentum[0] += m * vx;
    o.momentum[1] += m * vy;
  }
  kin[1][0] = kin[0][1];
  double con[2][2] = {{0, 0}, {0, 0}};
  touched.assign(g.size(), 0);
  double overlap = max_overlap_start;
  // Over the candidates without a branch on the impulse (about half carry none, in no
  // predictable pattern): an open contact (P_n = P_t = +0) adds d·(±0) to each sum, which leaves
  // it as it is. The sums are of d·P, divided by dt once at the end (a division per candidate
  // and component was the loop's cost). Local pointers: the byte stores into `touched` may alias
  // anything, and the columns' data pointers were reloaded at every candidate.
  const std::int32_t* __restrict ci = c.i.data();
  const std::int32_t* __restrict cj = c.j.data();
  const double* __restrict pn = c.pn.data();
  const double* __restrict pt = c.pt.data();
  const double* __restrict cnx = c.nx.data();
  const double* __restrict cny = c.ny.data();
  const double* __restrict cdist = c.dist.data();
  const double* __restrict x = g.x.data();
  const double* __restrict y = g.y.data();
  const double* __restrict rad = g.radius.data();
  unsigned char* __restrict tch = touched.data();
  std::int64_t carrying = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto a = static_cast<std::size_t>(ci[k]), b = static_cast<std::size_t>(cj[k]);
    const auto d = near_image(box, x[b] - x[a], y[b] - y[a]);
    // The end-of-step overlap r_a + r_b − |d| can raise the running maximum only if |d| <
    // r_a + r_b − overlap; the square root is taken where |d|² is not clearly above that bound
    // squared (a relative margin of 10⁻⁹, far above rounding), so the maximum is exactly the one
    // over every candidate, without a square root for the (almost all) candidates that cannot
    // change it.
    const double d2 = d.x * d.x + d.y * d.y, bound = rad[a] + rad[b] - overlap;
    if (bound > 0.0 && d2 <= bound * bound * (1.0 + 1e-9)) overlap = std::max(overlap, rad[a] + rad[b] - std::sqrt(d2));
    const unsigned char on = pn[k] > 0.0;
    carrying += on;
    tch[a] |= on;
    tch[b] |= on;
    const double nx = cnx[k], ny = cny[k];
    const ImpulseVector p = impulse_vector(pn[k], pt[k], nx, ny);
    const double dx = cdist[k] * nx, dy = cdist[k] * ny;
    con[0][0] += dx * p.x;
    con[0][1] += dx * p.y;
    con[1][0] += dy * p.x;
    con[1][1] += dy * p.y;
  }
  o.contact_count = carrying;
  const auto with_contact = std::count(touched.begin(), touched.end(), 1);
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) {
      o.stress_kinetic[p][q] = kin[p][q] * inv_area;
      o.stress_contact[p][q] = con[p][q] / dt * inv_area;
      o.stress[p][q] = o.stress_kinetic[p][q] + o.stress_contact[p][q];
    }
  o.temperature = m_total > 0.0 ? 0.5 * mc2 / m_total : 0.0;
  o.kinetic_energy = ke;
  o.contacting = static_cast<std::int64_t>(with_contact);
  o.coordination =
      with_contact > 0 ? 2.0 * static_cast<double>(o.contact_count) / static_cast<double>(with_contact) : 0.0;
  o.candidates = static_cast<std::int64_t>(c.size());
  o.max_overlap = std::max(0.0, overlap);
  return o;
}

void grain_forces(const Grains& g, const Contacts& c, double dt, std::vector<double>& out) {
  out.assign(2 * g.size(), 0.0);
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.pn[k] == 0.0 && c.pt[k] == 0.0) continue;
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const ImpulseVector p = impulse_vector(c.pn[k], c.pt[k], c.nx[k], c.ny[k]);
    push_pair<2>(out.data(), out.data() + 1, a, b, {p.x / dt, p.y / dt}, 1.0, 1.0);
  }
}

Coordination pooled_coordination(const std::vector<double>& z, const std::vector<double>& fraction) {
  if (z.size() != fraction.size())
    throw std::invalid_argument("pooled_coordination: " + std::to_string(z.size()) + " coordinations for " +
                                std::to_string(fraction.size()) + " contacting fractions");
  Coordination c;
  if (z.empty()) return c;
  double zf = 0.0, f = 0.0, with = 0.0;
  for (std::size_t t = 0; t < z.size(); ++t) {
    zf += z[t] * fraction[t];
    f += fraction[t];
    with += fraction[t] > 0.0 ? 1.0 : 0.0;
  }
  const auto n = static_cast<double>(z.size());
  c.z = f > 0.0 ? zf / f : 0.0;
  c.contacting_fraction = f / n;
  c.frames_with_contacts = with / n;
  return c;
}

}  // namespace grancorr::sim
