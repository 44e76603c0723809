#include "detect/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>

namespace grancorr::sim {

namespace {

using formats::LeesEdwardsBox;

struct Candidate {
  std::int32_t i, j;
};

// Candidates are found cell by cell, so they come in no index order. The list must be sorted by
// (i, j); a counting sort by i, then an insertion sort of each i's few j's (≈ 3 at ν = 0.8),
// gives the same list as a comparison sort of all pairs at a fraction of its cost.
void sort_into(const std::vector<std::vector<Candidate>>& parts, std::int32_t n, PairList& out) {
  std::vector<std::int32_t> first(static_cast<std::size_t>(n) + 1, 0);
  for (const auto& part : parts)
    for (const Candidate c : part) ++first[static_cast<std::size_t>(c.i) + 1];
  std::partial_sum(first.begin(), first.end(), first.begin());
  const auto total = static_cast<std::size_t>(first.back());
  out.i.resize(total);
  out.j.resize(total);
  {
    std::vector<std::int32_t> fill(first.begin(), first.end() - 1);
    for (const auto& part : parts)
      for (const Candidate c : part) out.j[static_cast<std::size_t>(fill[static_cast<std::size_t>(c.i)]++)] = c.j;
  }
  for (std::int32_t a = 0; a < n; ++a) {
    const auto lo = static_cast<std::size_t>(first[static_cast<std::size_t>(a)]);
    const auto hi = static_cast<std::size_t>(first[static_cast<std::size_t>(a) + 1]);
    for (std::size_t k = lo; k < hi; ++k) {
      out.i[k] = a;
      const std::int32_t v = out.j[k];
      std::size_t q = k;
      for (; q > lo && out.j[q - 1] > v; --q) out.j[q] = out.j[q - 1];
      out.j[q] = v;
    }
  }
}

// The pair test: writes the candidate (i < j) at out and says whether it is one, so that the
// callers append without a branch (the test is true for ~1 in 4 pairs of a stencil: a branch on it
// was mispredicted often).
[[gnu::always_inline]] inline bool close_pair(const Grains& g, const LeesEdwardsBox& box, double extra, double scale,
                                              std::int32_t a, std::int32_t b, Candidate& out) {
  const auto d = near_image(box, g.x[b] - g.x[a], g.y[b] - g.y[a]);
  const double cut = scale * (g.radius[a] + g.radius[b]) + extra;
  out = a < b ? Candidate{a, b} : Candidate{b, a};
  return d.x * d.x + d.y * d.y < cut * cut;
}

}  // namespace

void find_pairs(const Grains& g, const LeesEdwardsBox& box, double extra, PairList& out, int threads, double scale) {
  const auto n = static_cast<std::int32_t>(g.size());
  const double r_max = n > 0 ? *std::max_element(g.radius.begin(), g.radius.end()) : 0.0;
  const double w_min = 2.0 * scale * r_max + extra;
  const int ncx = static_cast<int>(std::floor(box.Lx / w_min));
  const int ncy = static_cast<int>(std::floor(box.Ly / w_min));
  // Candidates per thread (one part unless the rows are split), sorted into `out` at the end.
  std::vector<std::vector<Candidate>> parts(1);

  if (ncx < 4 || ncy < 3) {
    // Too few cells for a duplicate-free stencil: all pairs (small systems only).
    for (std::int32_t a = 0; a < n; ++a)
      for (std::int32_t b = a + 1; b < n; ++b) {
        Candidate c{};
        if (close_pair(g, box, extra, scale, a, b, c)) parts[0].push_back(c);
      }
  } else {
    const double wx = box.Lx / ncx, wy = box.Ly / ncy;
    // Counting sort of grains into cells; within a cell grains stay in index order.
    const int ncell = ncx * ncy;
    std::vector<std::int32_t> start(static_cast<std::size_t>(ncell) + 1, 0), item(static_cast<std::size_t>(n));
    std::vector<std::int32_t> cell_of(static_cast<std::size_t>(n));
    for (std::int32_t a = 0; a < n; ++a) {
      int ix = static_cast<int>(std::floor((g.x[a] + 0.5 * box.Lx) / wx));
      int iy = static_cast<int>(std::floor((g.y[a] + 0.5 * box.Ly) / wy));
      ix = std::clamp(ix, 0, ncx - 1);
      iy = std::clamp(iy, 0, ncy - 1);
      cell_of[a] = iy * ncx + ix;
      ++start[cell_of[a] + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    {
      std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
      for (std::int32_t a = 0; a < n; ++a) item[fill[cell_of[a]]++] = a;
    }
    const double shift = box.offset / wx;  // Δ in cell widths, in [0, ncx)

    auto cell_pairs = [&](int c0, int c1, std::vector<Candidate>& acc) {
      // Room for every pair of the two cells, then cut back to the candidates found.
      std::size_t m = acc.size();
      acc.resize(m + static_cast<std::size_t>(start[c0 + 1] - start[c0]) *
                         static_cast<std::size_t>(start[c1 + 1] - start[c1]));
      Candidate* to = acc.data();
      for (std::int32_t p = start[c0]; p < start[c0 + 1]; ++p) {
        const std::int32_t a = item[p];
        for (std::int32_t q = (c0 == c1 ? p + 1 : start[c1]); q < start[c1 + 1]; ++q)
          m += close_pair(g, box, extra, scale, a, item[q], to[m]) ? 1 : 0;
      }
      acc.resize(m);
    };
    auto do_rows = [&](int row0, int row1, std::vector<Candidate>& acc) {
      for (int iy = row0; iy < row1; ++iy) {
        for (int ix = 0; ix < ncx; ++ix) {
          const int c = iy * ncx + ix;
          cell_pairs(c, c, acc);
          cell_pairs(c, iy * ncx + (ix + 1) % ncx, acc);
          if (iy + 1 < ncy) {
            for (int dx = -1; dx <= 1; ++dx) cell_pairs(c, (iy + 1) * ncx + (ix + dx + ncx) % ncx, acc);
          } else {
            // Row 0's image is shifted by +Δ: column c' overlaps when c' ∈ (ix − 2 − s, ix + 2 − s).
            const int lo = static_cast<int>(std::floor(ix - 2 - shift)) + 1;
            const int hi = static_cast<int>(std::ceil(ix + 2 - shift)) - 1;
            for (int cc = lo; cc <= hi; ++cc) cell_pairs(c, ((cc % ncx) + ncx) % ncx, acc);
          }
        }
      }
    };
    const int nt = std::max(1, std::min(threads, ncy / 2));
    parts.resize(static_cast<std::size_t>(nt));
    std::vector<std::thread> pool;
    for (int t = 1; t < nt; ++t) pool.emplace_back([&, t] { do_rows(ncy * t / nt, ncy * (t + 1) / nt, parts[t]); });
    do_rows(0, ncy / nt, parts[0]);
    for (auto& th : pool) th.join();
  }
  sort_into(parts, n, out);
}

double max_norm2(const std::vector<double>& x, const std::vector<double>& y) noexcept {
  const std::size_t n = x.size();
  double m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0;
  std::size_t a = 0;
  for (; a + 4 <= n; a += 4) {
    m0 = std::max(m0, x[a] * x[a] + y[a] * y[a]);
    m1 = std::max(m1, x[a + 1] * x[a + 1] + y[a + 1] * y[a + 1]);
    m2 = std::max(m2, x[a + 2] * x[a + 2] + y[a + 2] * y[a + 2]);
    m3 = std::max(m3, x[a + 3] * x[a + 3] + y[a + 3] * y[a + 3]);
  }
  for (; a < n; ++a) m0 = std::max(m0, x[a] * x[a] + y[a] * y[a]);
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

bool NeighbourList::needs_rebuild(const Grains& g, double d_max, double alert) const {
  if (builds == 0) return true;
  const double p = std::sqrt(max_norm2(g.px, g.py));
  const double moved = 2.0 * p + strain_since_build * (d_max + alert + 2.0 * p);
  return moved >= built_skin - alert;
}

void NeighbourList::rebuild(Grains& g, const formats::LeesEdwardsBox& box, int threads) {
  PairList fresh;
  find_pairs(g, box, skin, fresh, threads);
  std::vector<double> wn(fresh.size(), 0.0), wt(fresh.size(), 0.0);
  // Both lists are sorted by (i, j): a merge carries the warm start of persisting pairs.
  std::size_t o = 0;
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    while (o < pairs.size() && (pairs.i[o] < fresh.i[k] || (pairs.i[o] == fresh.i[k] && pairs.j[o] < fresh.j[k]))) ++o;
    if (o < pairs.size() && pairs.i[o] == fresh.i[k] && pairs.j[o] == fresh.j[k]) {
      wn[k] = warm_n[o];
      wt[k] = warm_t[o];
    }
  }
  pairs = std::move(fresh);
  warm_n = std::move(wn);
  warm_t = std::move(wt);
  built_skin = skin;
  strain_since_build = 0.0;
  std::fill(g.px.begin(), g.px.end(), 0.0);
  std::fill(g.py.begin(), g.py.end(), 0.0);
  ++builds;
}

}  // namespace grancorr::sim
