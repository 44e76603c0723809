#include "grancorr/sim/nlgs.hpp"

#include <algorithm>
#include <cmath>

namespace grancorr::sim {

void SolveStats::merge(const SolveStats& o) noexcept {
  iterations = std::max(iterations, o.iterations);
  contact_updates += o.contact_updates;
  capped_clusters += o.capped_clusters;
  residual = std::max(residual, o.residual);
  overlap = std::max(overlap, o.overlap);
  rounds = std::max(rounds, o.rounds);
  largest_cluster = std::max(largest_cluster, o.largest_cluster);
}

LocalImpulse local_solve_normal(double u0n, double target_n, double wnn) noexcept {
  return {std::max(0.0, (target_n - u0n) / wnn), 0.0};
}

LocalImpulse local_solve_coulomb(double u0n, double u0t, double target_n, double target_t, double wnn, double wnt,
                                 double wtt, double mu) noexcept {
  // No contact: the pair reaches its normal target without any impulse.
  if (u0n >= target_n) return {0.0, 0.0};
  const double rn = target_n - u0n, rt = target_t - u0t;
  // Stick: both targets reached, inside the Coulomb cone.
  const double det = wnn * wtt - wnt * wnt;
  const double spn = (wtt * rn - wnt * rt) / det, spt = (wnn * rt - wnt * rn) / det;
  if (spn >= 0.0 && std::abs(spt) <= mu * spn) return {spn, spt};
  // Slip: P_t = s μ P_n, normal target reached, sliding (relative to the target) opposite to P_t.
  for (const double s : {1.0, -1.0}) {
    const double pn = rn / (wnn + s * mu * wnt);
    if (!(pn >= 0.0)) continue;
    const double pt = s * mu * pn;
    const double ut = u0t + wnt * pn + wtt * pt;
    if (s * (ut - target_t) <= 0.0) return {pn, pt};
  }
  // Unreachable for a positive definite W with W_nt = 0 (two discs); kept as a safe projection.
  const double pn = std::max(0.0, rn / wnn);
  return {pn, std::clamp(rt / wtt, -mu * pn, mu * pn)};
}

void apply_impulses(Grains& g, const Contacts& c, std::size_t first, std::size_t last, bool frictional) {
  for (std::size_t k = first; k < last; ++k) {
    const double pn = c.pn[k], pt = frictional ? c.pt[k] : 0.0;
    if (pn == 0.0 && pt == 0.0) continue;
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double px = pn * c.nx[k] - pt * c.ny[k], py = pn * c.ny[k] + pt * c.nx[k];
    g.cx[b] += px * g.inv_mass[b];
    g.cy[b] += py * g.inv_mass[b];
    g.cx[a] -= px * g.inv_mass[a];
    g.cy[a] -= py * g.inv_mass[a];
    if (frictional) {
      g.omega[a] -= c.arm_i[k] * pt * g.inv_inertia[a];
      g.omega[b] -= c.arm_j[k] * pt * g.inv_inertia[b];
    }
  }
}

namespace {

struct SweepNorms {
  double sum_dp2 = 0.0, max_dp = 0.0, sum_p = 0.0;
  double overlap = 0.0;  // largest predicted end-of-step overlap −(g + dt u_n) met in the sweep
  std::int64_t active = 0;
};

// The stopping rule of nlgs.hpp on one sweep's norms over n contacts.
bool sweep_converged(const SweepNorms& s, double n, double tol, double overlap_tol) {
  if (!(s.overlap <= overlap_tol)) return false;
  return s.active > 0 ? (std::sqrt(s.sum_dp2 / n) <= tol * (s.sum_p / static_cast<double>(s.active)) &&
                         s.max_dp <= 16.0 * tol * (s.sum_p / static_cast<double>(s.active)))
                      : s.max_dp == 0.0;
}

// One Gauss–Seidel sweep, frictionless: only normal impulses and translations.
SweepNorms sweep_normal(Grains& g, Contacts& c, std::size_t first, std::size_t last, double shear_rate, double dt,
                        bool backward) {
  SweepNorms s;
  double* __restrict cx = g.cx.data();
  double* __restrict cy = g.cy.data();
  const double* __restrict im = g.inv_mass.data();
  const std::size_t count = last - first;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t k = backward ? last - 1 - q : first + q;
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double nx = c.nx[k], ny = c.ny[k];
    const double un = (cx[b] - cx[a] + shear_rate * c.dy[k]) * nx + (cy[b] - cy[a]) * ny;
    s.overlap = std::max(s.overlap, -(c.gap[k] + dt * un));
    const double old = c.pn[k];
    const double pn = std::max(0.0, old + (c.target_n[k] - un) / c.wnn[k]);
    const double dp = pn - old;
    if (dp != 0.0) {
      c.pn[k] = pn;
      cx[b] += dp * nx * im[b];
      cy[b] += dp * ny * im[b];
      cx[a] -= dp * nx * im[a];
      cy[a] -= dp * ny * im[a];
    }
    s.sum_dp2 += dp * dp;
    s.max_dp = std::max(s.max_dp, std::abs(dp));
    s.sum_p += pn;
    s.active += pn > 0.0;
  }
  return s;
}

// One Gauss–Seidel sweep with Coulomb friction (2D local solves, rotations).
SweepNorms sweep_coulomb(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                         bool backward) {
  SweepNorms s;
  const std::size_t count = last - first;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t k = backward ? last - 1 - q : first + q;
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double un = normal_velocity(g, c, k, law.shear_rate), ut = tangential_velocity(g, c, k, law.shear_rate);
    s.overlap = std::max(s.overlap, -(c.gap[k] + law.dt * un));
    const double oldn = c.pn[k], oldt = c.pt[k];
    const LocalImpulse p = local_solve_coulomb(un - c.wnn[k] * oldn, ut - c.wtt[k] * oldt, c.target_n[k],
                                               c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction);
    const double dpn = p.pn - oldn, dpt = p.pt - oldt;
    if (dpn != 0.0 || dpt != 0.0) {
      c.pn[k] = p.pn;
      c.pt[k] = p.pt;
      const double nx = c.nx[k], ny = c.ny[k];
      const double px = dpn * nx - dpt * ny, py = dpn * ny + dpt * nx;
      g.cx[b] += px * g.inv_mass[b];
      g.cy[b] += py * g.inv_mass[b];
      g.cx[a] -= px * g.inv_mass[a];
      g.cy[a] -= py * g.inv_mass[a];
      g.omega[a] -= c.arm_i[k] * dpt * g.inv_inertia[a];
      g.omega[b] -= c.arm_j[k] * dpt * g.inv_inertia[b];
    }
    const double d2 = dpn * dpn + dpt * dpt;
    s.sum_dp2 += d2;
    s.max_dp = std::max(s.max_dp, std::sqrt(d2));
    s.sum_p += p.pn;
    s.active += p.pn > 0.0;
  }
  return s;
}

// Largest change a Jacobi pass of exact local solves would make (nothing is applied), and the
// largest predicted end-of-step overlap −(g + dt u_n) of the current velocities.
struct Residual {
  double impulse = 0.0, overlap = 0.0;
};
Residual jacobi_residual(const Grains& g, const Contacts& c, std::size_t first, std::size_t last,
                         const ContactLaw& law) {
  double r = 0.0, ov = 0.0;
  const bool fric = law.frictional();
  for (std::size_t k = first; k < last; ++k) {
    const double un = normal_velocity(g, c, k, law.shear_rate);
    ov = std::max(ov, -(c.gap[k] + law.dt * un));
    if (!fric) {
      const double pn = local_solve_normal(un - c.wnn[k] * c.pn[k], c.target_n[k], c.wnn[k]).pn;
      r = std::max(r, std::abs(pn - c.pn[k]));
    } else {
      const double ut = tangential_velocity(g, c, k, law.shear_rate);
      const LocalImpulse p = local_solve_coulomb(un - c.wnn[k] * c.pn[k], ut - c.wtt[k] * c.pt[k], c.target_n[k],
                                                 c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction);
      r = std::max(r, std::hypot(p.pn - c.pn[k], p.pt - c.pt[k]));
    }
  }
  return {r, ov};
}

}  // namespace

namespace {

// Frictionless clusters of some size are solved on a packed copy: one contiguous record per
// contact (grain slots, normal, affine bias γ̇ d_y n_x, 1/W_nn, target, impulse) and the cluster's
// grain velocities gathered into one interleaved array, so a sweep streams one array and touches
// one cache line per grain instead of two. The arithmetic is the same local solve.
struct PackedContact {
  std::int32_t a, b;
  double nx, ny, bias, inv_w, target, pn, gap;  // 64 bytes: one cache line per contact
};
struct PackedScratch {
  std::vector<std::int32_t> local_of, global;
  std::vector<double> v, im;
  std::vector<PackedContact> pc, sorted;
  std::vector<std::int32_t> order;  // sorted[r] is the cluster's contact first + order[r]
  std::vector<std::uint64_t> used;  // per local grain: colours of its contacts so far
  std::vector<std::int32_t> colour, count;
};

// Sweep order: contacts grouped by a greedy edge colouring (no two contacts of a colour share a
// grain), each colour in the cluster's order. Gauss–Seidel stays sequential and exact; what
// changes is that consecutive contacts rarely touch the same grain, so a local solve no longer
// waits for the previous one's velocity store (the sweep was latency-bound on that chain).
// Deterministic: depends only on the cluster's contact order.
void colour_order(PackedScratch& w, std::size_t ng) {
  const std::size_t m = w.pc.size();
  w.used.assign(ng, 0);
  w.colour.resize(m);
  int n_colours = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const auto a = static_cast<std::size_t>(w.pc[k].a), b = static_cast<std::size_t>(w.pc[k].b);
    const std::uint64_t free = ~(w.used[a] | w.used[b]);
    // A grain with > 63 contacts cannot occur for discs; the last colour then takes the rest.
    const int col = free == 0 ? 63 : std::min(63, __builtin_ctzll(free));
    w.used[a] |= std::uint64_t{1} << col;
    w.used[b] |= std::uint64_t{1} << col;
    w.colour[k] = col;
    n_colours = std::max(n_colours, col + 1);
  }
  w.count.assign(static_cast<std::size_t>(n_colours) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++w.count[static_cast<std::size_t>(w.colour[k]) + 1];
  for (int c = 0; c < n_colours; ++c) w.count[static_cast<std::size_t>(c) + 1] += w.count[static_cast<std::size_t>(c)];
  w.order.resize(m);
  w.sorted.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto r = static_cast<std::size_t>(w.count[static_cast<std::size_t>(w.colour[k])]++);
    w.order[r] = static_cast<std::int32_t>(k);
    w.sorted[r] = w.pc[k];
  }
  w.pc.swap(w.sorted);
}
thread_local PackedScratch scratch;

SweepNorms sweep_packed(PackedContact* __restrict pc, std::size_t m, double* __restrict v,
                        const double* __restrict im, double dt) {
  SweepNorms s;
  for (std::size_t k = 0; k < m; ++k) {
    PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny + q.bias;
    s.overlap = std::max(s.overlap, -(q.gap + dt * un));
    const double old = q.pn;
    const double pn = std::max(0.0, old + (q.target - un) * q.inv_w);
    const double dp = pn - old;
    if (dp != 0.0) {
      q.pn = pn;
      v[2 * b] += dp * q.nx * im[b];
      v[2 * b + 1] += dp * q.ny * im[b];
      v[2 * a] -= dp * q.nx * im[a];
      v[2 * a + 1] -= dp * q.ny * im[a];
    }
    s.sum_dp2 += dp * dp;
    s.max_dp = std::max(s.max_dp, std::abs(dp));
    s.sum_p += pn;
    s.active += pn > 0.0;
  }
  return s;
}

Residual residual_packed(const PackedContact* pc, std::size_t m, const double* v, double dt) {
  double r = 0.0, ov = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny + q.bias;
    r = std::max(r, std::abs(std::max(0.0, q.pn + (q.target - un) * q.inv_w) - q.pn));
    ov = std::max(ov, -(q.gap + dt * un));
  }
  return {r, ov};
}

SolveStats solve_packed(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                        const SolverSettings& settings) {
  PackedScratch& w = scratch;
  if (w.local_of.size() < g.size()) w.local_of.assign(g.size(), -1);
  w.global.clear();
  w.pc.clear();
  auto slot = [&](std::int32_t gi) {
    std::int32_t& l = w.local_of[static_cast<std::size_t>(gi)];
    if (l < 0) {
      l = static_cast<std::int32_t>(w.global.size());
      w.global.push_back(gi);
    }
    return l;
  };
  for (std::size_t k = first; k < last; ++k) {
    PackedContact q{};
    q.a = slot(c.i[k]);
    q.b = slot(c.j[k]);
    q.nx = c.nx[k];
    q.ny = c.ny[k];
    q.bias = law.shear_rate * c.dy[k] * c.nx[k];
    q.inv_w = 1.0 / c.wnn[k];
    q.target = c.target_n[k];
    q.pn = c.pn[k];
    q.gap = c.gap[k];
    w.pc.push_back(q);
  }
  const std::size_t ng = w.global.size(), m = w.pc.size();
  colour_order(w, ng);
  w.v.resize(2 * ng);
  w.im.resize(ng);
  for (std::size_t l = 0; l < ng; ++l) {
    const auto gi = static_cast<std::size_t>(w.global[l]);
    w.v[2 * l] = g.cx[gi];
    w.v[2 * l + 1] = g.cy[gi];
    w.im[l] = g.inv_mass[gi];
  }
  SolveStats st;
  st.largest_cluster = static_cast<std::int64_t>(m);
  const double tol = settings.tolerance, n = static_cast<double>(m), dt = law.dt;
  bool done = false;
  double mean_p = 0.0;
  for (std::int64_t it = 1; it <= settings.max_iterations && !done; ++it) {
    const SweepNorms s = sweep_packed(w.pc.data(), m, w.v.data(), w.im.data(), dt);
    st.iterations = it;
    st.contact_updates += static_cast<std::int64_t>(m);
    if (!sweep_converged(s, n, tol, law.overlap_tolerance)) continue;
    mean_p = s.active > 0 ? s.sum_p / static_cast<double>(s.active) : 0.0;
    const Residual res = residual_packed(w.pc.data(), m, w.v.data(), dt);
    st.residual = s.active > 0 ? res.impulse / mean_p : (res.impulse == 0.0 ? 0.0 : 1.0);
    st.overlap = res.overlap;
    done = (s.active > 0 ? res.impulse <= 16.0 * tol * mean_p : res.impulse == 0.0) &&
           res.overlap <= law.overlap_tolerance;
  }
  if (!done) {
    double sum_p = 0.0;
    std::int64_t active = 0;
    for (const auto& q : w.pc) {
      sum_p += q.pn;
      active += q.pn > 0.0;
    }
    const Residual res = residual_packed(w.pc.data(), m, w.v.data(), dt);
    st.residual = active > 0 ? res.impulse / (sum_p / static_cast<double>(active)) : (res.impulse == 0.0 ? 0.0 : 1.0);
    st.overlap = res.overlap;
    st.capped_clusters = 1;
  }
  // Scatter back and clear the map entries used (the scratch stays all −1 between calls).
  for (std::size_t r = 0; r < m; ++r) c.pn[first + static_cast<std::size_t>(w.order[r])] = w.pc[r].pn;
  for (std::size_t l = 0; l < ng; ++l) {
    const auto gi = static_cast<std::size_t>(w.global[l]);
    g.cx[gi] = w.v[2 * l];
    g.cy[gi] = w.v[2 * l + 1];
    w.local_of[gi] = -1;
  }
  return st;
}

}  // namespace

SolveStats solve_cluster(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                         const SolverSettings& settings) {
  if (!law.frictional() && last - first >= 16) return solve_packed(g, c, first, last, law, settings);
  SolveStats st;
  st.largest_cluster = static_cast<std::int64_t>(last - first);
  const bool fric = law.frictional();
  const double tol = settings.tolerance;
  const double n = static_cast<double>(last - first);
  for (std::int64_t it = 1; it <= settings.max_iterations; ++it) {
    // Forward sweeps only: alternating directions (symmetric Gauss–Seidel) was measured to need
    // ~50 % more sweeps on sheared dense states (ν = 0.8, tol 1e-4).
    const bool backward = false;
    const SweepNorms s = fric ? sweep_coulomb(g, c, first, last, law, backward)
                              : sweep_normal(g, c, first, last, law.shear_rate, law.dt, backward);
    st.iterations = it;
    st.contact_updates += static_cast<std::int64_t>(last - first);
    if (!sweep_converged(s, n, tol, law.overlap_tolerance)) continue;
    const double mean_p = s.active > 0 ? s.sum_p / static_cast<double>(s.active) : 0.0;
    const Residual res = jacobi_residual(g, c, first, last, law);
    st.residual = s.active > 0 ? res.impulse / mean_p : (res.impulse == 0.0 ? 0.0 : 1.0);
    st.overlap = res.overlap;
    if ((s.active > 0 ? res.impulse <= 16.0 * tol * mean_p : res.impulse == 0.0) &&
        res.overlap <= law.overlap_tolerance)
      return st;
  }
  // Capped: report the residual of the state we stop at.
  double sum_p = 0.0;
  std::int64_t active = 0;
  for (std::size_t k = first; k < last; ++k) {
    sum_p += c.pn[k];
    active += c.pn[k] > 0.0;
  }
  const Residual res = jacobi_residual(g, c, first, last, law);
  st.residual = active > 0 ? res.impulse / (sum_p / static_cast<double>(active)) : (res.impulse == 0.0 ? 0.0 : 1.0);
  st.overlap = res.overlap;
  st.capped_clusters = 1;
  return st;
}

}  // namespace grancorr::sim
