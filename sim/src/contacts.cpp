#include "grancorr/sim/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>

namespace grancorr::sim {

void Contacts::clear() {
  for_each_column([](auto& v) { v.clear(); });
}

void Contacts::reserve(std::size_t k) {
  for_each_column([k](auto& v) { v.reserve(k); });
}

namespace {
template <class T>
std::vector<T>& buffer_of(Contacts::RowScratch& s) {
  if constexpr (std::is_same_v<T, double>) return s.reals;
  else return s.ints;
}
}  // namespace

void Contacts::permute(const std::vector<std::int32_t>& order, RowScratch& scratch) {
  // Four columns of a type per pass over `order`: each index is read once for the four, and their
  // loads are independent (one column per pass was bound by one gather at a time; measured ~1.5–2×
  // faster for the 19 columns). Each column is gathered into a buffer, which then becomes the
  // column; the old column becomes a buffer for the next block. Buffers: the scratch's one per
  // type and three more per thread (kept here: the scratch's layout is the header's).
  constexpr std::size_t kBlock = 4;
  const std::size_t m = order.size();
  const std::int32_t* __restrict idx = order.data();
  auto run = [&](auto* const* columns, std::size_t count) {
    using T = typename std::remove_pointer_t<std::decay_t<decltype(columns[0])>>::value_type;
    static thread_local std::vector<T> spare[kBlock - 1];
    std::vector<T>* buffers[kBlock] = {&buffer_of<T>(scratch), &spare[0], &spare[1], &spare[2]};
    for (std::size_t c0 = 0; c0 < count; c0 += kBlock) {
      const std::size_t nb = std::min(kBlock, count - c0);
      const T* in[kBlock] = {};
      T* out[kBlock] = {};
      for (std::size_t b = 0; b < nb; ++b) {
        std::vector<T>& v = *columns[c0 + b];
        std::vector<T>& buf = *buffers[b];
        buf.resize(v.size());
        std::copy(v.begin() + static_cast<std::ptrdiff_t>(m), v.end(), buf.begin() + static_cast<std::ptrdiff_t>(m));
        in[b] = v.data();
        out[b] = buf.data();
      }
      if (nb == kBlock) {
        for (std::size_t r = 0; r < m; ++r) {
          const auto k = static_cast<std::size_t>(idx[r]);
          out[0][r] = in[0][k];
          out[1][r] = in[1][k];
          out[2][r] = in[2][k];
          out[3][r] = in[3][k];
        }
      } else {
        for (std::size_t b = 0; b < nb; ++b)
          for (std::size_t r = 0; r < m; ++r) out[b][r] = in[b][static_cast<std::size_t>(idx[r])];
      }
      for (std::size_t b = 0; b < nb; ++b) columns[c0 + b]->swap(*buffers[b]);  // the old column: a buffer
    }
  };
  std::vector<std::vector<std::int32_t>*> ints;
  std::vector<std::vector<double>*> reals;
  for_each_column([&](auto& v) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, double>) reals.push_back(&v);
    else ints.push_back(&v);
  });
  run(ints.data(), ints.size());
  run(reals.data(), reals.size());
}

void Contacts::move_rows(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src,
                         RowScratch& scratch) {
  const std::size_t m = dst.size();
  for_each_column([&](auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<T>& tmp = buffer_of<T>(scratch);
    tmp.resize(m);
    for (std::size_t q = 0; q < m; ++q) tmp[q] = v[static_cast<std::size_t>(src[q])];
    for (std::size_t q = 0; q < m; ++q) v[static_cast<std::size_t>(dst[q])] = tmp[q];
  });
}

double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                      const NeighbourList& nl, Contacts& out) {
  out.clear();
  double max_overlap = 0.0;
  const double dt = law.dt, e = law.restitution_normal, et = law.restitution_tangential;
  const bool fric = law.frictional();
  for (std::size_t s = 0; s < nl.pairs.size(); ++s) {
    const auto a = static_cast<std::size_t>(nl.pairs.i[s]), b = static_cast<std::size_t>(nl.pairs.j[s]);
    const auto d = box.minimum_image(g.x[b] - g.x[a], g.y[b] - g.y[a]);
    const double dist = std::sqrt(d.x * d.x + d.y * d.y);
    const double gap = dist - g.radius[a] - g.radius[b];
    max_overlap = std::max(max_overlap, -gap);
    if (!(gap < alert)) continue;
    const double nx = d.x / dist, ny = d.y / dist;
    // Relative lab velocity of j's image w.r.t. i: Δc + γ̇ d_y x̂ (REFERENCES §2: the image across
    // the boundary gains −kγ̇Ly x̂, and y_j − kLy − y_i = d_y).
    const double ux = g.cx[b] - g.cx[a] + law.shear_rate * d.y, uy = g.cy[b] - g.cy[a];
    const double un = ux * nx + uy * ny;
    const double arm_a = g.radius[a] * dist / (g.radius[a] + g.radius[b]), arm_b = dist - arm_a;
    const double ut = -ux * ny + uy * nx - g.omega[a] * arm_a - g.omega[b] * arm_b;
    const bool impacting = gap + dt * un <= 0.0;
    const double tn = impacting ? std::max(-e * un, -gap / dt) : -gap / dt;
    const double wn = g.inv_mass[a] + g.inv_mass[b];
    out.i.push_back(static_cast<std::int32_t>(a));
    out.j.push_back(static_cast<std::int32_t>(b));
    out.slot.push_back(static_cast<std::int32_t>(s));
    out.nx.push_back(nx);
    out.ny.push_back(ny);
    out.dist.push_back(dist);
    out.gap.push_back(gap);
    out.dy.push_back(d.y);
    out.un_pre.push_back(un);
    out.ut_pre.push_back(ut);
    out.target_n.push_back(tn);
    out.target_t.push_back(et * ut);
    out.wnn.push_back(wn);
    out.arm_i.push_back(arm_a);
    out.arm_j.push_back(arm_b);
    out.wtt.push_back(wn + arm_a * arm_a * g.inv_inertia[a] + arm_b * arm_b * g.inv_inertia[b]);
    out.pn.push_back(nl.warm_n[s]);
    out.pt.push_back(fric ? nl.warm_t[s] : 0.0);
    out.round.push_back(-1);
  }
  return std::max(max_overlap, 0.0);
}

}  // namespace grancorr::sim
