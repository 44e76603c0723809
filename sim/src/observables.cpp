#include "grancorr/sim/observables.hpp"

#include <algorithm>
#include <cmath>

namespace grancorr::sim {

Observables observe(const Grains& g, const formats::LeesEdwardsBox& box, const Contacts& c, double dt,
                    const SolveStats& solve, double max_overlap_start, std::vector<unsigned char>& touched) {
  Observables o;
  const double inv_area = 1.0 / box.area();
  double m_total = 0.0, mc2 = 0.0, ke = 0.0;
  double kin[2][2] = {{0, 0}, {0, 0}};
  for (std::size_t a = 0; a < g.size(); ++a) {
    const double m = g.mass[a], vx = g.cx[a], vy = g.cy[a];
    m_total += m;
    mc2 += m * (vx * vx + vy * vy);
    ke += 0.5 * m * (vx * vx + vy * vy) + 0.5 * g.omega[a] * g.omega[a] / g.inv_inertia[a];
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
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
    overlap = std::max(overlap, g.radius[a] + g.radius[b] - std::sqrt(d.x * d.x + d.y * d.y));
    if (!(c.pn[k] > 0.0)) continue;
    ++o.contact_count;
    touched[a] = touched[b] = 1;
    const double nx = c.nx[k], ny = c.ny[k];
    const double fx = (c.pn[k] * nx - c.pt[k] * ny) / dt, fy = (c.pn[k] * ny + c.pt[k] * nx) / dt;
    const double dx = c.dist[k] * nx, dy = c.dist[k] * ny;
    con[0][0] += dx * fx;
    con[0][1] += dx * fy;
    con[1][0] += dy * fx;
    con[1][1] += dy * fy;
  }
  const auto with_contact = std::count(touched.begin(), touched.end(), 1);
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) {
      o.stress_kinetic[p][q] = kin[p][q] * inv_area;
      o.stress_contact[p][q] = con[p][q] * inv_area;
      o.stress[p][q] = o.stress_kinetic[p][q] + o.stress_contact[p][q];
    }
  o.temperature = m_total > 0.0 ? 0.5 * mc2 / m_total : 0.0;
  o.kinetic_energy = ke;
  o.coordination = with_contact > 0 ? 2.0 * static_cast<double>(o.contact_count) / static_cast<double>(with_contact) : 0.0;
  o.solver_iterations = solve.iterations;
  o.solver_residual = solve.residual;
  o.capped_clusters = solve.capped_clusters;
  o.contact_updates = solve.contact_updates;
  o.rounds = solve.rounds;
  o.largest_cluster = solve.largest_cluster;
  o.candidates = static_cast<std::int64_t>(c.size());
  o.max_overlap = std::max(0.0, overlap);
  return o;
}

void grain_forces(const Grains& g, const Contacts& c, double dt, std::vector<double>& out) {
  out.assign(2 * g.size(), 0.0);
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.pn[k] == 0.0 && c.pt[k] == 0.0) continue;
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double fx = (c.pn[k] * c.nx[k] - c.pt[k] * c.ny[k]) / dt, fy = (c.pn[k] * c.ny[k] + c.pt[k] * c.nx[k]) / dt;
    out[2 * b] += fx;
    out[2 * b + 1] += fy;
    out[2 * a] -= fx;
    out[2 * a + 1] -= fy;
  }
}

}  // namespace grancorr::sim
