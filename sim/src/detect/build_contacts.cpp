#include "detect/build_contacts.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "solve/contact_law.hpp"

namespace grancorr::sim {

namespace {
// The geometry of every listed pair: separation, |d| and gap (pass 1 of build_contacts).
void pair_geometry(const Grains& g, const formats::LeesEdwardsBox& box, const PairList& pairs, ContactScratch& pg) {
  const std::size_t np = pairs.size();
  pg.dx.resize(np), pg.dy.resize(np), pg.dist.resize(np), pg.gap.resize(np), pg.close.resize(np);
  const std::int32_t* pi = pairs.i.data();
  const std::int32_t* pj = pairs.j.data();
  const double *x = g.x.data(), *y = g.y.data(), *rad = g.radius.data();
  double *gx = pg.dx.data(), *gy = pg.dy.data(), *gd = pg.dist.data(), *gg = pg.gap.data();
  for (std::size_t s = 0; s < np; ++s) {
    const auto a = static_cast<std::size_t>(pi[s]), b = static_cast<std::size_t>(pj[s]);
    const auto d = near_image(box, x[b] - x[a], y[b] - y[a]);
    const double dist = std::sqrt(d.x * d.x + d.y * d.y);
    gx[s] = d.x;
    gy[s] = d.y;
    gd[s] = dist;
    gg[s] = dist - rad[a] - rad[b];
  }
}
}  // namespace

double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                      const NeighbourList& nl, Contacts& out, ContactScratch& pg) {
  // Two passes giving the rows and values of a one-pass loop (same expressions, same order): the
  // geometry of every listed pair, then the law of the pairs within the alert distance (~70 % of
  // the listed ones at ν = 0.8), each column written once into rows sized once (a push_back per
  // column and contact, 19 capacity checks, cost more than the law itself).
  const std::size_t np = nl.pairs.size();
  pair_geometry(g, box, nl.pairs, pg);
  // The largest overlap and the pairs within the alert distance (branch-free compaction). −min g
  // is max(−g) exactly: max and min are exact in any order.
  double min_gap = 0.0;
  std::size_t m = 0;
  for (std::size_t s = 0; s < np; ++s) {
    const double gap = pg.gap[s];
    min_gap = std::min(min_gap, gap);
    pg.close[m] = static_cast<std::int32_t>(s);
    m += gap < alert ? 1 : 0;
  }
  // Resizing without a clear keeps the rows of the last step: only rows beyond its size are
  // value-initialised, and every row below m is overwritten. A frictionless law has no
  // tangential columns (Contacts::tangential): they are emptied, not filled.
  const bool fric = law.frictional();
  if (!fric) out.tangential_columns([](auto& v) { v.clear(); });
  out.tangential = fric;
  out.for_each_column([m](auto& v) { v.resize(m); });
  const double dt = law.dt, e = law.restitution_normal, et = law.restitution_tangential;
  auto fill = [&](auto frictional) {
    constexpr bool Fric = decltype(frictional)::value;
    for (std::size_t r = 0; r < m; ++r) {
      const auto s = static_cast<std::size_t>(pg.close[r]);
      const auto a = static_cast<std::size_t>(nl.pairs.i[s]), b = static_cast<std::size_t>(nl.pairs.j[s]);
      const double dx = pg.dx[s], dy = pg.dy[s], dist = pg.dist[s], gap = pg.gap[s];
      const double nx = dx / dist, ny = dy / dist;
      // Relative lab velocity of j's image w.r.t. i: Δc + γ̇ d_y x̂
      // (docs/references.md#simple-shear-sllod-and-lees-edwards: the image across the boundary gains −kγ̇Ly x̂, and y_j −
      // kLy − y_i = d_y).
      const double ux = g.cx[b] - g.cx[a] + law.shear_rate * dy, uy = g.cy[b] - g.cy[a];
      const double un = ux * nx + uy * ny;
      const double tn = normal_target(normal_targets(gap, un, e, dt));
      const double wn = g.inv_mass[a] + g.inv_mass[b];
      out.i[r] = static_cast<std::int32_t>(a);
      out.j[r] = static_cast<std::int32_t>(b);
      out.slot[r] = static_cast<std::int32_t>(s);
      out.nx[r] = nx;
      out.ny[r] = ny;
      out.dist[r] = dist;
      out.gap[r] = gap;
      out.dy[r] = dy;
      out.un_pre[r] = un;
      out.target_n[r] = tn;
      out.wnn[r] = wn;
      out.pn[r] = nl.warm_n[s];
      out.round[r] = -1;
      if constexpr (Fric) {
        const double arm_a = g.radius[a] * dist / (g.radius[a] + g.radius[b]), arm_b = dist - arm_a;
        const double ut = -ux * ny + uy * nx - g.omega[a] * arm_a - g.omega[b] * arm_b;
        out.ut_pre[r] = ut;
        out.target_t[r] = et * ut;
        out.arm_i[r] = arm_a;
        out.arm_j[r] = arm_b;
        out.wtt[r] = wn + arm_a * arm_a * g.inv_inertia[a] + arm_b * arm_b * g.inv_inertia[b];
        out.pt[r] = nl.warm_t[s];
      } else {
        // Without friction no grain spins (no torque acts), so u_t is Δc·t alone; it is kept
        // for the recorded pre-solve velocities. No tangential impulse, so no warm start.
        out.ut_pre[r] = -ux * ny + uy * nx;
        out.pt[r] = 0.0;
      }
    }
  };
  if (fric)
    fill(std::true_type{});
  else
    fill(std::false_type{});
  return std::max(0.0, -min_gap);  // +0 when nothing overlaps, as the one-pass max from +0 gave
}

}  // namespace grancorr::sim
