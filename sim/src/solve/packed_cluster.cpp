#include "solve/packed_cluster.hpp"

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"
#include "solve/contact_law.hpp"
#include "solve/impulses.hpp"

namespace grancorr::sim {

bool valid_unnumbered(const PackedCluster& p, const Contacts& c, std::size_t first, std::size_t last) {
  for (std::size_t k = first; k < last; ++k)
    for (const std::int32_t gi : {c.i[k], c.j[k]})
      if (gi < 0 || static_cast<std::size_t>(gi) >= p.local_of.size() || p.local_of[static_cast<std::size_t>(gi)] != -1)
        return false;
  return true;
}

void pack(PackedCluster& p, SweepOrder& o, const Grains& g, const Contacts& c, std::size_t first, std::size_t last,
          const ContactLaw& law, bool apply_warm) {
  if (p.local_of.size() < g.size()) p.local_of.assign(g.size(), -1);
  band_order(o, g, c, first, last);
  // The local grains in band order, the colours per part, then each record written once, at its
  // place among the colours (was: written in band order, then sorted into a copy and copied back).
  // The first-touch numbering is branch-free (whether a grain is new follows no pattern) and
  // through local pointers (through the scratch's vectors, their data was reloaded at each use).
  const std::size_t m = last - first;
  p.la.resize(m);
  p.lb.resize(m);
  p.global.resize(2 * m);
  {
    std::int32_t* __restrict local_of = p.local_of.data();
    std::int32_t* __restrict global = p.global.data();
    std::int32_t* __restrict la = p.la.data();
    std::int32_t* __restrict lb = p.lb.data();
    const std::int32_t* __restrict order = o.order.data();
    const std::int32_t* __restrict ci = c.i.data() + first;
    const std::int32_t* __restrict cj = c.j.data() + first;
    GRANCORR_ASSERT(valid_unnumbered(p, c, first, last), "the local numbers are all -1 between packed solves");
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
    p.global.resize(static_cast<std::size_t>(ng));
  }
  const std::size_t ng = p.global.size();
  colour_parts(o, p.la.data(), p.lb.data(), ng);
  p.pc.resize(m);
  o.tmp.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    const auto d = static_cast<std::size_t>(o.dest[r]);
    const std::size_t k = first + static_cast<std::size_t>(o.order[r]);
    PackedContact& q = p.pc[d];
    q.a = p.la[r];
    q.b = p.lb[r];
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
    o.tmp[d] = o.order[r];
  }
  o.order.swap(o.tmp);
  GRANCORR_ASSERT(valid_permutation(o.order), "the packed records are a permutation of the cluster's contacts");
  p.v.resize(2 * ng);
  p.im.resize(ng);
  for (std::size_t l = 0; l < ng; ++l) {
    const auto gi = static_cast<std::size_t>(p.global[l]);
    p.v[2 * l] = g.cx[gi];
    p.v[2 * l + 1] = g.cy[gi];
    p.im[l] = g.inv_mass[gi];
  }
  if (!apply_warm) return;
  // The warm start added to the packed velocities, as apply_impulses adds it to the grains' (row
  // order, the same expressions; frictionless: P_t = 0): the same sums, one pass less over the
  // grains' arrays.
  const double* __restrict pn = c.pn.data();
  const double* __restrict nx = c.nx.data();
  const double* __restrict ny = c.ny.data();
  const std::int32_t* __restrict local_of = p.local_of.data();
  double* __restrict v = p.v.data();
  const double* __restrict im = p.im.data();
  for (std::size_t k = first; k < last; ++k) {
    const double pk = pn[k], pt = 0.0;
    if (pk == 0.0 && pt == 0.0) continue;
    const auto a = static_cast<std::size_t>(local_of[c.i[k]]), b = static_cast<std::size_t>(local_of[c.j[k]]);
    push_pair<2>(v, v + 1, a, b, impulse_vector(pk, pt, nx[k], ny[k]), im[a], im[b]);
  }
}

void unpack(PackedCluster& p, const SweepOrder& o, Grains& g, Contacts& c, std::size_t first) {
  for (std::size_t r = 0; r < p.pc.size(); ++r) c.pn[first + static_cast<std::size_t>(o.order[r])] = p.pc[r].pn;
  for (std::size_t l = 0; l < p.global.size(); ++l) {
    const auto gi = static_cast<std::size_t>(p.global[l]);
    g.cx[gi] = p.v[2 * l];
    g.cy[gi] = p.v[2 * l + 1];
    p.local_of[gi] = -1;
  }
}

}  // namespace grancorr::sim
