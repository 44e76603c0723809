#include "solve/sweep_order.hpp"

#include <algorithm>

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"

namespace grancorr::sim {

namespace {
// Height strips of the band cut.
constexpr std::size_t kStrips = 64;

// part_begin from part_of (runs of 0, 1, 2).
void find_part_bounds(SweepOrder& w) {
  const std::size_t m = w.part_of.size();
  std::size_t r = 0;
  for (int p = 0; p < kParts; ++p) {
    w.part_begin[p] = r;
    while (r < m && w.part_of[r] == p) ++r;
  }
  w.part_begin[kParts] = m;
  GRANCORR_ASSERT(r == m, "the parts of a sweep are runs of 0, 1, 2");
}
}  // namespace

void band_order(SweepOrder& w, const Grains& g, const Contacts& c, std::size_t first, std::size_t last) {
  const std::size_t m = last - first;
  w.order.resize(m);
  if (m < kTeamClusterContacts) {
    w.part_of.assign(m, 2);
    for (std::size_t k = 0; k < m; ++k) w.order[k] = static_cast<std::int32_t>(k);
    find_part_bounds(w);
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
    std::fill(w.part_of.begin() + static_cast<std::ptrdiff_t>(fill[p]),
              w.part_of.begin() + static_cast<std::ptrdiff_t>(fill[p + 1]), p);
  std::int32_t* __restrict order = w.order.data();
  for (std::size_t k = 0; k < m; ++k) order[fill[part[k]]++] = static_cast<std::int32_t>(k);
  find_part_bounds(w);
  GRANCORR_ASSERT(valid_permutation(w.order), "the band order is a permutation of the cluster's contacts");
}

namespace {
// The colouring of rows [r0, r1) (one part): w.dest[r] = r0 + its place among the part's rows.
// Only the part's grains are cleared in w.used (not all of the cluster's, once per part).
void colour_range(SweepOrder& w, const std::int32_t* __restrict la, const std::int32_t* __restrict lb, std::size_t r0,
                  std::size_t r1) {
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
  GRANCORR_ASSERT(valid_offsets(w.count, r1 - r0), "the colours' offsets tile the part");
  std::int32_t* __restrict dest = w.dest.data();
  for (std::size_t k = r0; k < r1; ++k) dest[k] = static_cast<std::int32_t>(r0) + count[colour[k]]++;
}
}  // namespace

void colour_parts(SweepOrder& w, const std::int32_t* la, const std::int32_t* lb, std::size_t n_grains) {
  const std::size_t m = w.order.size();
  w.used.resize(n_grains);
  w.colour.resize(m);
  w.dest.resize(m);
  for (int p = 0; p < kParts; ++p)
    if (w.part_begin[p + 1] > w.part_begin[p]) colour_range(w, la, lb, w.part_begin[p], w.part_begin[p + 1]);
  GRANCORR_ASSERT(valid_permutation(w.dest), "the colour order is a permutation of the sweep rows");
}

}  // namespace grancorr::sim
