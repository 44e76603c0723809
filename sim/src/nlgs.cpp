#include "grancorr/sim/nlgs.hpp"

#include "grancorr/support/worker_team.hpp"
#include "branch_free.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>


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

LocalImpulse local_solve_normal_compliant(double u0n, NormalTargets t, double wnn, double eta) noexcept {
  return {std::max({0.0, (t.impact - u0n) / wnn, (t.gap - u0n) / (wnn * (1.0 + eta))}), 0.0};
}

LocalImpulse local_solve(const Contacts& c, std::size_t k, const ContactLaw& law, double u0n, double u0t) noexcept {
  if (law.compliance == 0.0) {
    return law.frictional() ? local_solve_coulomb(u0n, u0t, c.target_n[k], c.target_t[k], c.wnn[k], 0.0, c.wtt[k],
                                                  law.friction)
                            : local_solve_normal(u0n, c.target_n[k], c.wnn[k]);
  }
  const NormalTargets t = normal_targets(c, k, law);
  if (!law.frictional()) return local_solve_normal_compliant(u0n, t, c.wnn[k], law.compliance);
  LocalImpulse p = local_solve_coulomb(u0n, u0t, t.gap, c.target_t[k], c.wnn[k] * (1.0 + law.compliance), 0.0,
                                       c.wtt[k], law.friction);
  if (t.impact > t.gap - law.compliance * c.wnn[k] * p.pn) {  // the impact part binds at this P_n
    const LocalImpulse q =
        local_solve_coulomb(u0n, u0t, t.impact, c.target_t[k], c.wnn[k], 0.0, c.wtt[k], law.friction);
    if (q.pn > p.pn) p = q;
  }
  return p;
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

// The over-relaxed compliant update of one frictionless contact: rA, rB the exact local solve's
// steps for the impact and the gap part, P ← max(0, P + ω max(rA, rB)); the violation of the
// compliant gap condition, dt (τ_gap − u_n − η W P), is the "overlap" of the stopping rule.
struct CompliantStep {
  double step, violation;
};
inline CompliantStep compliant_step(double impact, double gap_target, double un, double old, double inv_w, double eta,
                                    double dt) {
  const double xb = (gap_target - un) * inv_w - eta * old;  // (τ_gap − u_n − η W P)/W
  return {std::max((impact - un) * inv_w, xb / (1.0 + eta)), dt * xb / inv_w};
}

// One Gauss–Seidel sweep, frictionless: only normal impulses and translations.
template <bool Compliant>
SweepNorms sweep_normal(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                        double relax, bool backward) {
  const double shear_rate = law.shear_rate, dt = law.dt;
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
    const double old = c.pn[k];
    double pn;
    if constexpr (Compliant) {
      const NormalTargets t = normal_targets(c, k, law);
      const CompliantStep st = compliant_step(t.impact, t.gap, un, old, 1.0 / c.wnn[k], law.compliance, dt);
      s.overlap = std::max(s.overlap, st.violation);
      pn = std::max(0.0, old + relax * st.step);
    } else {
      s.overlap = std::max(s.overlap, -(c.gap[k] + dt * un));
      pn = std::max(0.0, old + relax * (c.target_n[k] - un) / c.wnn[k]);
    }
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

// One Gauss–Seidel sweep with Coulomb friction (2D local solves, rotations) over the contacts
// row(0), …, row(count − 1).
template <class Row>
SweepNorms sweep_coulomb(Grains& g, Contacts& c, std::size_t count, Row row, const ContactLaw& law) {
  SweepNorms s;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t k = row(q);
    const auto a = static_cast<std::size_t>(c.i[k]), b = static_cast<std::size_t>(c.j[k]);
    const double un = normal_velocity(g, c, k, law.shear_rate), ut = tangential_velocity(g, c, k, law.shear_rate);
    const double oldn = c.pn[k], oldt = c.pt[k];
    s.overlap = std::max(s.overlap, -(c.gap[k] + law.dt * (un + law.compliance * c.wnn[k] * oldn)));
    const LocalImpulse p = local_solve(c, k, law, un - c.wnn[k] * oldn, ut - c.wtt[k] * oldt);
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
    if (law.compliance == 0.0)
      ov = std::max(ov, -(c.gap[k] + law.dt * un));
    else
      ov = std::max(ov, -(c.gap[k] + law.dt * (un + law.compliance * c.wnn[k] * c.pn[k])));
    if (!fric) {
      const double pn = local_solve(c, k, law, un - c.wnn[k] * c.pn[k], 0.0).pn;
      r = std::max(r, std::abs(pn - c.pn[k]));
    } else {
      const double ut = tangential_velocity(g, c, k, law.shear_rate);
      const LocalImpulse p = local_solve(c, k, law, un - c.wnn[k] * c.pn[k], ut - c.wtt[k] * c.pt[k]);
      r = std::max(r, std::hypot(p.pn - c.pn[k], p.pt - c.pt[k]));
    }
  }
  return {r, ov};
}

}  // namespace

namespace {

// Frictionless clusters of some size are solved on a packed copy: one contiguous record per
// contact (grain slots, normal, 1/W_nn, target and gap with the affine part γ̇ d_y n_x of u_n
// folded in, impulse: 56 bytes; a separate bias field cost ~5 % at 10⁴ grains) and the cluster's
// grain velocities gathered into one interleaved array, so a sweep streams one array and touches
// one cache line per grain instead of two. The arithmetic is the same local solve.
struct PackedContact {
  std::int32_t a, b;
  double nx, ny, inv_w, target, pn, gap;  // 56 bytes
  // target is τ_n − b and gap is g + dt b, with b = γ̇ d_y n_x the affine part of u_n, so that a
  // sweep compares them with u_n − b = (c_j − c_i)·n, from the velocities alone. With compliance
  // (ContactLaw::compliance > 0), target holds τ_imp − b and gap holds τ_gap − b (τ_gap = −g/dt).
};

// Sweep order of a packed cluster. Large clusters (≥ kTeamClusterContacts contacts) are cut at a
// height y_s into two bands of about equal contact counts; a grain belongs to the band of its y.
// A sweep is then: the contacts inside band 0, those inside band 1, the seam contacts (one grain
// in each band, including those across the periodic y boundary). The two bands share no grain, so
// their sweeps commute: two threads sweep them at once and the result is that of one thread
// sweeping band 0 then band 1; the seam (a few % of the contacts) is swept by one thread after a
// barrier. Two barriers per sweep: a split of every colour over the threads needed one per colour
// (~8 per sweep) and, measured, lost badly on a loaded machine where each barrier may wait for a
// descheduled partner. Smaller clusters are one range (part 2). Within each part, contacts are
// grouped by a greedy edge colouring (no two contacts of a colour share a grain), each colour in
// contact order: still sequential Gauss–Seidel, but consecutive solves rarely touch the same
// grain, so one does not wait for the previous one's velocity store (latency-bound otherwise).
// Deterministic: depends only on the cluster's contacts and positions, not on the thread count.
constexpr int kParts = 3;

}  // namespace

// The scratch of a packed or banded solve (solve_packed, solve_banded_coulomb).
struct SolveScratch::Impl {
  std::vector<std::int32_t> local_of, global;
  std::vector<double> v, im;
  std::vector<PackedContact> pc;
  std::vector<std::int32_t> order, tmp;  // pc[r] is the cluster's contact first + order[r]
  std::vector<std::uint64_t> used;       // per local grain: colours of its contacts so far
  std::vector<std::int32_t> colour, count, part_of;
  std::vector<std::int32_t> la, lb, dest;  // pack: in band order, the local grains and the record's place
  std::vector<double> yi;                  // band_order: grain i's height per contact
  std::size_t part_begin[kParts + 1] = {};  // part p holds the contacts [part_begin[p], part_begin[p+1])
  SweepNorms norms[2][kParts];     // per part, of the sweeps of odd/even parity
  std::vector<Residual> res_part;  // per thread
};

SolveScratch::SolveScratch() noexcept = default;
SolveScratch::~SolveScratch() = default;
SolveScratch::SolveScratch(SolveScratch&&) noexcept = default;
SolveScratch& SolveScratch::operator=(SolveScratch&&) noexcept = default;
SolveScratch::Impl& SolveScratch::impl() {
  if (!impl_) impl_ = std::make_unique<Impl>();
  return *impl_;
}

namespace {
using PackedScratch = SolveScratch::Impl;

// Height strips of the band cut.
constexpr std::size_t kStrips = 64;

// Orders the cluster's contacts by part (band 0, band 1, seam), stable; w.order[r] = contact r's
// index in the cluster, w.part_of[r] its part.
void band_order(PackedScratch& w, const Grains& g, const Contacts& c, std::size_t first, std::size_t last) {
  const std::size_t m = last - first;
  w.order.resize(m);
  if (m < kTeamClusterContacts) {
    w.part_of.assign(m, 2);
    for (std::size_t k = 0; k < m; ++k) w.order[k] = static_cast<std::int32_t>(k);
    return;
  }
  // Grain i's height gathered once (was: three times, for the range, the strips and the parts).
  w.yi.resize(m);
  double* __restrict yi = w.yi.data();
  const double* __restrict y = g.y.data();
  const std::int32_t* __restrict ci = c.i.data() + first;
  const std::int32_t* __restrict cj = c.j.data() + first;
  for (std::size_t k = 0; k < m; ++k) yi[k] = y[ci[k]];
  double lo = yi[0], hi = lo;
  for (std::size_t k = 0; k < m; ++k) {
    lo = std::min(lo, yi[k]);
    hi = std::max(hi, yi[k]);
  }
  // The cut: the strip boundary where the contacts (by grain i's height) reach half.
  const double scale = hi > lo ? static_cast<double>(kStrips) / (hi - lo) : 0.0;
  w.count.assign(kStrips, 0);
  for (std::size_t k = 0; k < m; ++k)
    ++w.count[std::min<std::size_t>(kStrips - 1, static_cast<std::size_t>((yi[k] - lo) * scale))];
  std::size_t cut = 0, below = 0;
  while (cut < kStrips && 2 * below < m) below += static_cast<std::size_t>(w.count[cut++]);
  const double ys = scale > 0.0 ? lo + static_cast<double>(cut) / scale : hi;
  w.tmp.resize(m);
  std::int32_t* __restrict part = w.tmp.data();
  std::size_t fill[kParts + 1] = {};
  for (std::size_t k = 0; k < m; ++k) {
    const bool a_up = yi[k] >= ys;
    const bool b_up = y[cj[k]] >= ys;
    part[k] = a_up != b_up ? 2 : (a_up ? 1 : 0);
    ++fill[part[k] + 1];
  }
  for (int p = 0; p < kParts; ++p) fill[p + 1] += fill[p];
  // Stable by part; part_of in that order is then the parts' runs.
  w.part_of.resize(m);
  for (int p = 0; p < kParts; ++p)
    std::fill(w.part_of.begin() + static_cast<std::ptrdiff_t>(fill[p]), w.part_of.begin() + static_cast<std::ptrdiff_t>(fill[p + 1]), p);
  std::int32_t* __restrict order = w.order.data();
  for (std::size_t k = 0; k < m; ++k) order[fill[part[k]]++] = static_cast<std::int32_t>(k);
}

// Greedy edge colouring of the contacts [r0, r1) in band order (local grains w.la, w.lb) and
// their stable grouping by colour: w.dest[r] is contact r's place. Only the part's grains are
// cleared in w.used (not all of the cluster's, once per part).
void colour_range(PackedScratch& w, std::size_t r0, std::size_t r1) {
  const std::int32_t* __restrict la = w.la.data();
  const std::int32_t* __restrict lb = w.lb.data();
  std::uint64_t* __restrict used = w.used.data();
  std::int32_t* __restrict colour = w.colour.data();
  for (std::size_t k = r0; k < r1; ++k) used[la[k]] = used[lb[k]] = 0;
  int n_colours = 0;
  for (std::size_t k = r0; k < r1; ++k) {
    const std::int32_t a = la[k], b = lb[k];
    const std::uint64_t free = ~(used[a] | used[b]);
    // A grain with > 63 contacts cannot occur for discs; the last colour then takes the rest
    // (only the order of a sequential sweep, so sharing a grain there is harmless).
    const int col = free == 0 ? 63 : std::min(63, __builtin_ctzll(free));
    used[a] |= std::uint64_t{1} << col;
    used[b] |= std::uint64_t{1} << col;
    colour[k] = col;
    n_colours = std::max(n_colours, col + 1);
  }
  w.count.assign(static_cast<std::size_t>(n_colours) + 1, 0);
  std::int32_t* __restrict count = w.count.data();
  for (std::size_t k = r0; k < r1; ++k) ++count[colour[k] + 1];
  for (int c = 0; c < n_colours; ++c) count[c + 1] += count[c];
  std::int32_t* __restrict dest = w.dest.data();
  for (std::size_t k = r0; k < r1; ++k) dest[k] = static_cast<std::int32_t>(r0) + count[colour[k]]++;
}

template <bool Compliant>
SweepNorms sweep_packed(PackedContact* __restrict pc, std::size_t m, double* __restrict v,
                        const double* __restrict im, double dt, double relax, double eta) {
  SweepNorms s;
  for (std::size_t k = 0; k < m; ++k) {
    PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny;
    const double old = q.pn;
    double pn;
    if constexpr (Compliant) {
      const CompliantStep st = compliant_step(q.target, q.gap, un, old, q.inv_w, eta, dt);
      s.overlap = std::max(s.overlap, st.violation);
      pn = max0(old + relax * st.step);
    } else {
      s.overlap = std::max(s.overlap, -(q.gap + dt * un));
      pn = max0(old + relax * (q.target - un) * q.inv_w);
    }
    const double dp = pn - old;
    // Branch-free: about half the candidates of a dense step stay open (dp = 0), in no
    // predictable pattern, and a mispredicted branch cost more than the four updates (adding a
    // zero leaves a velocity unchanged).
    q.pn = pn;
    v[2 * b] += dp * q.nx * im[b];
    v[2 * b + 1] += dp * q.ny * im[b];
    v[2 * a] -= dp * q.nx * im[a];
    v[2 * a + 1] -= dp * q.ny * im[a];
    s.sum_dp2 += dp * dp;
    s.max_dp = std::max(s.max_dp, std::abs(dp));
    s.sum_p += pn;
    // pn is +0.0 or positive (max0), so pn > 0 iff its bits are not all zero: a test the compiler
    // does not turn back into a branch.
    s.active += std::bit_cast<std::uint64_t>(pn) != 0;
  }
  return s;
}

template <bool Compliant>
Residual residual_packed(const PackedContact* pc, std::size_t m, const double* v, double dt, double eta) {
  double r = 0.0, ov = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const PackedContact& q = pc[k];
    const auto a = static_cast<std::size_t>(q.a), b = static_cast<std::size_t>(q.b);
    const double un = (v[2 * b] - v[2 * a]) * q.nx + (v[2 * b + 1] - v[2 * a + 1]) * q.ny;
    if constexpr (Compliant) {
      const CompliantStep st = compliant_step(q.target, q.gap, un, q.pn, q.inv_w, eta, dt);
      r = std::max(r, std::abs(std::max(0.0, q.pn + st.step) - q.pn));
      ov = std::max(ov, st.violation);
    } else {
      r = std::max(r, std::abs(std::max(0.0, q.pn + (q.target - un) * q.inv_w) - q.pn));
      ov = std::max(ov, -(q.gap + dt * un));
    }
  }
  return {r, ov};
}

// Gathers contacts [first, last) into the scratch: parts and colours. Local grain numbers
// follow the first touch in part order, so the bands' velocities sit in separate ranges of w.v
// (two threads then rarely write the same cache line).
void pack(PackedScratch& w, const Grains& g, const Contacts& c, std::size_t first, std::size_t last,
          const ContactLaw& law, bool apply_warm) {
  if (w.local_of.size() < g.size()) w.local_of.assign(g.size(), -1);
  band_order(w, g, c, first, last);
  // The local grains in band order, the colours per part, then each record written once, at its
  // place among the colours (was: written in band order, then sorted into a copy and copied back).
  // The first-touch numbering is branch-free (whether a grain is new follows no pattern) and
  // through local pointers (through the scratch's vectors, their data was reloaded at each use).
  const std::size_t m = last - first;
  w.la.resize(m);
  w.lb.resize(m);
  w.global.resize(2 * m);
  {
    std::int32_t* __restrict local_of = w.local_of.data();
    std::int32_t* __restrict global = w.global.data();
    std::int32_t* __restrict la = w.la.data();
    std::int32_t* __restrict lb = w.lb.data();
    const std::int32_t* __restrict order = w.order.data();
    const std::int32_t* __restrict ci = c.i.data() + first;
    const std::int32_t* __restrict cj = c.j.data() + first;
    std::int32_t ng = 0;
    auto slot = [&](std::int32_t gi) {  // in integer arithmetic, as the compiler kept a branch
      const std::int32_t l = local_of[gi];
      const std::int32_t fresh = l >> 31;  // −1 for a grain not yet numbered, else 0
      global[ng] = gi;                     // kept only when fresh
      const std::int32_t s = l + (fresh & (ng - l));
      local_of[gi] = s;
      ng -= fresh;
      return s;
    };
    for (std::size_t r = 0; r < m; ++r) {
      const auto k = static_cast<std::size_t>(order[r]);
      la[r] = slot(ci[k]);
      lb[r] = slot(cj[k]);
    }
    w.global.resize(static_cast<std::size_t>(ng));
  }
  const std::size_t ng = w.global.size();
  w.used.resize(ng);
  w.colour.resize(m);
  w.dest.resize(m);
  std::size_t r0 = 0;
  for (int p = 0; p < kParts; ++p) {
    std::size_t r1 = r0;
    while (r1 < m && w.part_of[r1] == p) ++r1;
    w.part_begin[p] = r0;
    if (r1 > r0) colour_range(w, r0, r1);
    r0 = r1;
  }
  w.part_begin[kParts] = m;
  w.pc.resize(m);
  w.tmp.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    const auto d = static_cast<std::size_t>(w.dest[r]);
    const std::size_t k = first + static_cast<std::size_t>(w.order[r]);
    PackedContact& q = w.pc[d];
    q.a = w.la[r];
    q.b = w.lb[r];
    q.nx = c.nx[k];
    q.ny = c.ny[k];
    const double bias = law.shear_rate * c.dy[k] * c.nx[k];
    q.inv_w = 1.0 / c.wnn[k];
    if (law.compliance == 0.0) {
      q.target = c.target_n[k] - bias;
      q.gap = c.gap[k] + law.dt * bias;
    } else {  // the two parts of the target (PackedContact)
      const NormalTargets t = normal_targets(c, k, law);
      q.target = t.impact - bias;
      q.gap = t.gap - bias;
    }
    q.pn = c.pn[k];
    w.tmp[d] = w.order[r];
  }
  w.order.swap(w.tmp);
  w.v.resize(2 * ng);
  w.im.resize(ng);
  for (std::size_t l = 0; l < ng; ++l) {
    const auto gi = static_cast<std::size_t>(w.global[l]);
    w.v[2 * l] = g.cx[gi];
    w.v[2 * l + 1] = g.cy[gi];
    w.im[l] = g.inv_mass[gi];
  }
  if (!apply_warm) return;
  // The warm start added to the packed velocities, as apply_impulses adds it to the grains' (row
  // order, the same expressions; frictionless: P_t = 0): the same sums, one pass less over the
  // grains' arrays.
  const double* __restrict pn = c.pn.data();
  const double* __restrict nx = c.nx.data();
  const double* __restrict ny = c.ny.data();
  const std::int32_t* __restrict local_of = w.local_of.data();
  double* __restrict v = w.v.data();
  const double* __restrict im = w.im.data();
  for (std::size_t k = first; k < last; ++k) {
    const double p = pn[k], pt = 0.0;
    if (p == 0.0 && pt == 0.0) continue;
    const auto a = static_cast<std::size_t>(local_of[c.i[k]]), b = static_cast<std::size_t>(local_of[c.j[k]]);
    const double px = p * nx[k] - pt * ny[k], py = p * ny[k] + pt * nx[k];
    v[2 * b] += px * im[b];
    v[2 * b + 1] += py * im[b];
    v[2 * a] -= px * im[a];
    v[2 * a + 1] -= py * im[a];
  }
}

// Scatters impulses and velocities back and clears the map entries used (the scratch stays all −1
// between calls).
void unpack(PackedScratch& w, Grains& g, Contacts& c, std::size_t first) {
  for (std::size_t r = 0; r < w.pc.size(); ++r) c.pn[first + static_cast<std::size_t>(w.order[r])] = w.pc[r].pn;
  for (std::size_t l = 0; l < w.global.size(); ++l) {
    const auto gi = static_cast<std::size_t>(w.global[l]);
    g.cx[gi] = w.v[2 * l];
    g.cy[gi] = w.v[2 * l + 1];
    w.local_of[gi] = -1;
  }
}

// The largest Jacobi change and predicted overlap over the m contacts, computed in contiguous
// shares by every thread of the team (residual(k0, k1) of rows [k0, k1)) and combined by max
// (exact in any order; std::max(acc, x) from 0 skips a NaN the same way whatever the split).
template <class ResidualRange>
Residual residual_team(PackedScratch& w, std::size_t m, support::WorkerTeam* team, int t, ResidualRange residual) {
  const int T = team ? team->size() : 1;
  const std::size_t k0 = m * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
  const std::size_t k1 = m * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
  const Residual mine = residual(k0, k1);
  if (T == 1) return mine;
  w.res_part[static_cast<std::size_t>(t)] = mine;
  team->sync();
  Residual r;
  for (const Residual& p : w.res_part) {
    r.impulse = std::max(r.impulse, p.impulse);
    r.overlap = std::max(r.overlap, p.overlap);
  }
  team->sync();  // res_part may be rewritten by the next call only after everyone has read it
  return r;
}

// The sweeps of one cluster cut into parts (band 0, band 1, seam) to the stopping rule, run by
// every thread t of the team (or by one thread with team == nullptr): band 0 on thread 0, band 1
// on thread 1 (or 0), barrier, the seam on thread 0, barrier. sweep_part(p) sweeps part p and
// returns its norms; residual(k0, k1) is that of rows [k0, k1) of the m; capped_sums() the sum
// and count of positive normal impulses in a fixed order. The norms are summed per part, then over
// the parts in order, by every thread alike: the same sums, hence the same decisions and the same
// result, for any team size. norms[] alternates between sweeps, so a thread may start sweep k+1
// while another still reads the sums of sweep k (it cannot reach sweep k+2 before that one passes
// a barrier).
template <class SweepPart, class ResidualRange, class CappedSums>
SolveStats iterate_parts(PackedScratch& w, std::size_t m, const ContactLaw& law, const SolverSettings& settings,
                         support::WorkerTeam* team, int t, SweepPart sweep_part, ResidualRange residual,
                         CappedSums capped_sums) {
  const int T = team ? team->size() : 1;
  SolveStats st;
  st.largest_cluster = static_cast<std::int64_t>(m);
  const double tol = settings.tolerance, n = static_cast<double>(m);
  bool done = false;
  for (std::int64_t it = 1; it <= settings.max_iterations && !done; ++it) {
    SweepNorms* norms = w.norms[it & 1];
    if (T == 1) {
      for (int p = 0; p < kParts; ++p) norms[p] = sweep_part(p);
    } else {
      if (t < 2) norms[t] = sweep_part(t);
      team->sync();
      if (t == 0) norms[2] = sweep_part(2);
      team->sync();
    }
    // One running sum per part, combined in part order: for a cluster of one part this is the
    // plain running sum over the sweep (0 + x is exact).
    SweepNorms s;
    for (int p = 0; p < kParts; ++p) {
      s.sum_dp2 += norms[p].sum_dp2;
      s.max_dp = std::max(s.max_dp, norms[p].max_dp);
      s.sum_p += norms[p].sum_p;
      s.overlap = std::max(s.overlap, norms[p].overlap);
      s.active += norms[p].active;
    }
    st.iterations = it;
    st.contact_updates += static_cast<std::int64_t>(m);
    if (!sweep_converged(s, n, tol, law.overlap_tolerance)) continue;
    const double mean_p = s.active > 0 ? s.sum_p / static_cast<double>(s.active) : 0.0;
    const Residual res = residual_team(w, m, team, t, residual);
    st.residual = s.active > 0 ? res.impulse / mean_p : (res.impulse == 0.0 ? 0.0 : 1.0);
    st.overlap = res.overlap;
    done = (s.active > 0 ? res.impulse <= 16.0 * tol * mean_p : res.impulse == 0.0) &&
           res.overlap <= law.overlap_tolerance;
  }
  if (!done) {
    const Residual res = residual_team(w, m, team, t, residual);
    const auto [sum_p, active] = capped_sums();
    st.residual = active > 0 ? res.impulse / (sum_p / static_cast<double>(active)) : (res.impulse == 0.0 ? 0.0 : 1.0);
    st.overlap = res.overlap;
    st.capped_clusters = 1;
  }
  return st;
}

// Runs iterate(team, t) on every thread of the team (or once without one); returns thread 0's.
template <class Iterate>
SolveStats on_team(PackedScratch& w, support::WorkerTeam* team, Iterate iterate) {
  if (!team || team->size() == 1) return iterate(nullptr, 0);
  SolveStats st;
  w.res_part.assign(static_cast<std::size_t>(team->size()), Residual{});
  team->run([&](int t) {
    const SolveStats mine = iterate(team, t);
    if (t == 0) st = mine;
  });
  return st;
}

SolveStats solve_packed(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                        const SolverSettings& settings, PackedScratch& w, support::WorkerTeam* team, bool apply_warm) {
  pack(w, g, c, first, last, law, apply_warm);
  const std::size_t m = w.pc.size();
  const double dt = law.dt, eta = law.compliance;
  const bool compliant = eta > 0.0;
  const SolveStats st = on_team(w, team, [&](support::WorkerTeam* tm, int t) {
    return iterate_parts(
        w, m, law, settings, tm, t,
        [&](int p) {
          const std::size_t k0 = w.part_begin[p], k1 = w.part_begin[p + 1];
          return compliant ? sweep_packed<true>(w.pc.data() + k0, k1 - k0, w.v.data(), w.im.data(), dt,
                                                settings.relaxation, eta)
                           : sweep_packed<false>(w.pc.data() + k0, k1 - k0, w.v.data(), w.im.data(), dt,
                                                 settings.relaxation, eta);
        },
        [&](std::size_t k0, std::size_t k1) {
          return compliant ? residual_packed<true>(w.pc.data() + k0, k1 - k0, w.v.data(), dt, eta)
                           : residual_packed<false>(w.pc.data() + k0, k1 - k0, w.v.data(), dt, eta);
        },
        [&] {
          double sum_p = 0.0;
          std::int64_t active = 0;
          for (const auto& q : w.pc) {
            sum_p += q.pn;
            active += q.pn > 0.0;
          }
          return std::pair{sum_p, active};
        });
  });
  unpack(w, g, c, first);
  return st;
}

// Frictional clusters of ≥ kTeamClusterContacts contacts: the same bands and seam (band_order),
// swept in place over the contact rows (no packed copy; within a part, contact order).
SolveStats solve_banded_coulomb(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                                const SolverSettings& settings, PackedScratch& w, support::WorkerTeam* team) {
  band_order(w, g, c, first, last);
  const std::size_t m = last - first;
  for (int p = 0, r = 0; p <= kParts; ++p) {
    while (static_cast<std::size_t>(r) < m && w.part_of[static_cast<std::size_t>(r)] < p) ++r;
    w.part_begin[p] = static_cast<std::size_t>(r);
  }
  w.part_begin[kParts] = m;
  const std::int32_t* rows = w.order.data();
  return on_team(w, team, [&](support::WorkerTeam* tm, int t) {
    return iterate_parts(
        w, m, law, settings, tm, t,
        [&](int p) {
          const std::size_t k0 = w.part_begin[p];
          return sweep_coulomb(g, c, w.part_begin[p + 1] - k0,
                               [&](std::size_t q) { return first + static_cast<std::size_t>(rows[k0 + q]); }, law);
        },
        [&](std::size_t k0, std::size_t k1) { return jacobi_residual(g, c, first + k0, first + k1, law); },
        [&] {
          double sum_p = 0.0;
          std::int64_t active = 0;
          for (std::size_t k = first; k < last; ++k) {
            sum_p += c.pn[k];
            active += c.pn[k] > 0.0;
          }
          return std::pair{sum_p, active};
        });
  });
}

}  // namespace

SolveStats solve_cluster(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                         const SolverSettings& settings, SolveScratch& scratch, support::WorkerTeam* team,
                         bool apply_warm) {
  const bool large = last - first >= kTeamClusterContacts;
  if (!law.frictional() && last - first >= 16)
    return solve_packed(g, c, first, last, law, settings, scratch.impl(), large ? team : nullptr, apply_warm);
  if (apply_warm) apply_impulses(g, c, first, last, law.frictional());
  if (law.frictional() && large)
    return solve_banded_coulomb(g, c, first, last, law, settings, scratch.impl(), team);
  SolveStats st;
  st.largest_cluster = static_cast<std::int64_t>(last - first);
  const bool fric = law.frictional();
  const double tol = settings.tolerance;
  const double n = static_cast<double>(last - first);
  for (std::int64_t it = 1; it <= settings.max_iterations; ++it) {
    // Forward sweeps only: alternating directions (symmetric Gauss–Seidel) was measured to need
    // ~50 % more sweeps on sheared dense states (ν = 0.8, tol 1e-4).
    const bool backward = false;
    const SweepNorms s = fric ? sweep_coulomb(g, c, last - first,
                                              [=](std::size_t q) { return backward ? last - 1 - q : first + q; }, law)
                              : law.compliance > 0.0 ? sweep_normal<true>(g, c, first, last, law, settings.relaxation, backward)
                                                     : sweep_normal<false>(g, c, first, last, law, settings.relaxation, backward);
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
