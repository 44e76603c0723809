#include "solve/active_set.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"

namespace grancorr::sim {

ActiveSet::ActiveSet(const Grains& g, Contacts& c, ActiveSetWork& w) : c_(c), w_(w), G_(g.size()), n_(c.size()) {
  w_.id_of_row.resize(n_);
  std::iota(w_.id_of_row.begin(), w_.id_of_row.end(), 0);
  w_.row_of_id = w_.id_of_row;
  w_.cluster_of_grain.assign(G_, -1);
  w_.parent.resize(G_ + n_);
  std::iota(w_.parent.begin(), w_.parent.begin() + static_cast<std::ptrdiff_t>(G_), 0);
  w_.comp_of_root.resize(G_ + n_, -1);  // −1 between joins (join clears what it set)
  // The marks keep the stamps of earlier steps, all below stamp_base: not cleared each step.
  if (w_.stamp_base > (std::numeric_limits<std::int32_t>::max() >> 1)) {
    w_.row_mark.clear();
    w_.cluster_mark.clear();
    w_.row_dst_mark.clear();
    w_.stamp_base = 0;
  }
  w_.row_mark.resize(n_, -1);
  w_.cluster_mark.resize(n_, -1);
  w_.row_dst_mark.resize(n_, -1);
  base_ = w_.stamp_base;
  w_.range.clear();
  h_ = static_cast<std::int32_t>(n_);
}

void ActiveSet::join(std::int32_t round) {
  const std::int32_t stamp = base_ + round;
  w_.stamp_base = stamp + 1;
  find_components(stamp);
  place(stamp);
  for (const std::int32_t r : w_.comp_root) w_.comp_of_root[u(r)] = -1;
  for (const std::int32_t nd : w_.nodes) w_.parent[u(nd)] = nd;
  GRANCORR_ASSERT(valid(), "the active set's layout after a round's join");
}

void ActiveSet::install(const std::vector<std::int32_t>& start) {
  const std::size_t m = start.size() - 1;
  w_.comp_size.resize(m);
  w_.comp_offset.assign(start.begin(), start.end() - 1);
  w_.comp_order.resize(m);
  std::iota(w_.comp_order.begin(), w_.comp_order.end(), 0);
  w_.comp_key = w_.comp_order;
  for (std::size_t q = 0; q < m; ++q) w_.comp_size[q] = start[q + 1] - start[q];
  w_.comp_stay.assign(m, -1);
  next_key_ = static_cast<std::int32_t>(m);
  w_.stamp_base = base_ + 1;
  if (2 * w_.layout.size() >= n_)
    regroup_all();
  else
    place(base_);
  GRANCORR_ASSERT(valid(), "the active set's layout after the first round's install");
}

void ActiveSet::write_ranges(Clusters& cl) const {
  auto& live = w_.solve_list;
  live.clear();
  for (const auto& r : w_.range)
    if (r.last > r.first) live.emplace_back(r.first, r.last);
  std::sort(live.begin(), live.end());
  cl.start.clear();
  cl.start.push_back(0);
  std::int32_t row = 0;
  for (const auto& [first, last] : live) {
    for (; row < first; ++row) cl.start.push_back(row + 1);
    cl.start.push_back(last);
    row = last;
  }
  for (; row < static_cast<std::int32_t>(n_); ++row) cl.start.push_back(row + 1);
  GRANCORR_ASSERT(valid_offsets(cl.start, n_), "the step's ranges tile the contacts");
  GRANCORR_ASSERT(valid_clusters(G_, c_, cl.start, false), "the step's clusters share no grain");
}

void ActiveSet::find_components(std::int32_t stamp) {
  w_.nodes.clear();
  w_.touched.clear();
  for (const std::int32_t id : w_.joined) {
    const auto row = u(w_.row_of_id[u(id)]);
    const std::int32_t na = grain_node(c_.i[row]), nb = grain_node(c_.j[row]);
    for (const std::int32_t nd : {na, nb}) {
      w_.nodes.push_back(nd);
      const std::int32_t q = nd - static_cast<std::int32_t>(G_);
      if (q >= 0 && w_.cluster_mark[u(q)] != stamp) {
        w_.cluster_mark[u(q)] = stamp;
        w_.touched.push_back(q);
      }
    }
    const std::int32_t ra = find(na), rb = find(nb);
    unite_roots(w_.parent, ra, rb);
  }
  w_.comp_root.clear();
  w_.comp_key.clear();
  w_.comp_size.clear();
  for (const std::int32_t id : w_.joined) {
    const std::int32_t r = find(grain_node(c_.i[u(w_.row_of_id[u(id)])]));
    if (w_.comp_of_root[u(r)] < 0) {
      w_.comp_of_root[u(r)] = static_cast<std::int32_t>(w_.comp_root.size());
      w_.comp_root.push_back(r);
      w_.comp_key.push_back(-1);
      w_.comp_size.push_back(0);
    }
    ++w_.comp_size[u(w_.comp_of_root[u(r)])];
  }
  for (const std::int32_t q : w_.touched) {
    const auto k = u(w_.comp_of_root[u(find(cluster_node(q)))]);
    const Range& rq = w_.range[u(q)];
    if (w_.comp_key[k] < 0 || rq.key < w_.comp_key[k]) w_.comp_key[k] = rq.key;
    w_.comp_size[k] += rq.last - rq.first;
  }
  for (auto& key : w_.comp_key)
    if (key < 0) key = next_key_++;  // joined contacts only: after every earlier cluster
  const std::size_t m = w_.comp_root.size();
  auto& order = w_.comp_order;
  order.resize(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::int32_t a, std::int32_t b) { return w_.comp_key[u(a)] < w_.comp_key[u(b)]; });
  w_.comp_offset.resize(m);
  std::int32_t offset = 0;
  for (const std::int32_t k : order) {
    w_.comp_offset[u(k)] = offset;
    offset += w_.comp_size[u(k)];
  }
  w_.layout.resize(u(offset));
  std::sort(w_.touched.begin(), w_.touched.end(),
            [&](std::int32_t a, std::int32_t b) { return w_.range[u(a)].key < w_.range[u(b)].key; });
  // The constituent that stays: the largest whose rooms take the rows before it (constituents
  // of smaller key) and after it (the others and the joined contacts).
  auto& fill = w_.comp_fill;
  fill.assign(m, 0);  // rows of the component's constituents so far, in key order
  w_.comp_stay.assign(m, -1);
  w_.comp_stay_pre.assign(m, 0);
  for (const std::int32_t q : w_.touched) {
    const auto k = u(w_.comp_of_root[u(find(cluster_node(q)))]);
    const Range& rq = w_.range[u(q)];
    const std::int32_t size = rq.last - rq.first, pre = fill[k], post = w_.comp_size[k] - pre - size;
    fill[k] += size;
    const std::int32_t hi = q == bottom_ ? h_ : rq.hi;  // the bottom cluster's room: the free rows
    if (pre > rq.first - rq.lo || post > hi - rq.last) continue;
    const std::int32_t s = w_.comp_stay[k];
    if (s < 0 || size > w_.range[u(s)].last - w_.range[u(s)].first) {
      w_.comp_stay[k] = q;
      w_.comp_stay_pre[k] = pre;
    }
  }
  fill = w_.comp_offset;
  w_.comp_stay_first.resize(m);
  w_.comp_stay_size.resize(m);
  for (const std::int32_t q : w_.touched) {
    const auto k = u(w_.comp_of_root[u(find(cluster_node(q)))]);
    Range& rq = w_.range[u(q)];
    if (q == w_.comp_stay[k]) {
      w_.comp_stay_first[k] = rq.first;
      w_.comp_stay_size[k] = rq.last - rq.first;
      fill[k] += rq.last - rq.first;
    } else {
      for (std::int32_t row = rq.first; row < rq.last; ++row) w_.layout[u(fill[k]++)] = row;
    }
    rq.last = rq.first;  // merged: no longer a cluster of its own (a staying one gets its record back)
  }
  for (const std::int32_t id : w_.joined) {
    const std::int32_t row = w_.row_of_id[u(id)];
    w_.layout[u(fill[u(comp_of_row(row))]++)] = row;
  }
}

void ActiveSet::place(std::int32_t stamp) {
  const std::size_t m = w_.comp_size.size();
  std::int32_t bottom_k = -1;  // component that holds the bottom cluster after this round
  const bool bottom_touched = bottom_ >= 0 && w_.cluster_mark[u(bottom_)] == stamp;
  for (std::size_t k = 0; k < m; ++k)
    if (w_.comp_stay[k] >= 0 && w_.comp_stay[k] == bottom_) bottom_k = static_cast<std::int32_t>(k);
  const bool bottom_stays = bottom_k >= 0;
  if (!bottom_stays) {
    const std::int32_t now =
        bottom_ >= 0 && !bottom_touched ? w_.range[u(bottom_)].last - w_.range[u(bottom_)].first : 0;
    for (std::size_t k = 0; k < m; ++k)
      if (w_.comp_stay[k] < 0 && w_.comp_size[k] > now && (bottom_k < 0 || w_.comp_size[k] > w_.comp_size[u(bottom_k)]))
        bottom_k = static_cast<std::int32_t>(k);
  }
  std::int32_t at_top = 0, bottom_end = f_;  // rows taken from h down; the bottom cluster's new end
  for (std::size_t k = 0; k < m; ++k)
    if (w_.comp_stay[k] < 0 && static_cast<std::int32_t>(k) != bottom_k)
      at_top += front_room(w_.comp_size[k]) + w_.comp_size[k] + back_room(w_.comp_size[k]);
  if (bottom_stays) {
    const auto k = u(bottom_k);
    bottom_end = w_.comp_stay_first[k] + w_.comp_size[k] - w_.comp_stay_pre[k];
  } else if (bottom_k >= 0) {
    bottom_end = f_ + front_room(w_.comp_size[u(bottom_k)]) + w_.comp_size[u(bottom_k)];
  }
  if (w_.always_regroup || bottom_end > h_ - at_top) {
    regroup_all();  // no free rows left: one full regrouping
    return;
  }
  w_.dst.clear();
  w_.src.clear();
  auto put = [&](std::size_t k, std::int32_t from, std::int32_t count, std::int32_t to) {
    const std::int32_t first = w_.comp_offset[k] + from;
    for (std::int32_t q = first; q < first + count; ++q) {
      w_.dst.push_back(to++);
      w_.src.push_back(w_.layout[u(q)]);
    }
  };
  auto& first_row = w_.comp_fill;  // each new cluster's first row, and its rooms
  first_row.resize(m);
  w_.comp_lo.resize(m);
  w_.comp_hi.resize(m);
  std::int32_t to = h_ - at_top;
  for (const std::int32_t kk : w_.comp_order) {
    const auto k = u(kk);
    const std::int32_t size = w_.comp_size[k];
    const std::int32_t s = w_.comp_stay[k];
    if (s >= 0) {
      const Range& rs = w_.range[u(s)];
      const std::int32_t pre = w_.comp_stay_pre[k], first = w_.comp_stay_first[k], kept = w_.comp_stay_size[k];
      first_row[k] = first - pre;
      w_.comp_lo[k] = rs.lo;
      w_.comp_hi[k] = s == bottom_ ? bottom_end : rs.hi;
      put(k, 0, pre, first - pre);
      put(k, pre + kept, size - pre - kept, first + kept);
    } else if (kk == bottom_k) {
      w_.comp_lo[k] = f_;
      first_row[k] = bottom_end - size;
      w_.comp_hi[k] = bottom_end;
      put(k, 0, size, first_row[k]);
    } else {
      w_.comp_lo[k] = to;
      to += front_room(size);
      first_row[k] = to;
      put(k, 0, size, to);
      to += size + back_room(size);
      w_.comp_hi[k] = to;
    }
  }
  // Rows written but not read held dormant contacts: they go to the rows read but not written.
  const std::size_t moved = w_.dst.size();
  for (std::size_t q = 0; q < moved; ++q) w_.row_mark[u(w_.src[q])] = stamp;
  for (std::size_t q = 0; q < moved; ++q) w_.row_dst_mark[u(w_.dst[q])] = stamp;
  std::size_t hole = 0;
  for (std::size_t q = 0; q < moved; ++q) {
    const std::int32_t row = w_.dst[q];
    if (w_.row_mark[u(row)] == stamp) continue;  // a joined contact already there: no dormant row
    while (w_.row_dst_mark[u(w_.src[hole])] == stamp) ++hole;
    w_.dst.push_back(w_.src[hole++]);
    w_.src.push_back(row);
  }
  move(w_.dst, w_.src);
  // An untouched bottom cluster that gives up its place keeps no back room (the free rows
  // after it are the new one's front room).
  if (!bottom_stays && bottom_k >= 0 && bottom_ >= 0 && !bottom_touched) {
    Range& r = w_.range[u(bottom_)];
    r.hi = r.last;
  }
  record_new_clusters();
  h_ -= at_top;
  if (bottom_k >= 0) {
    bottom_ = w_.comp_cluster[u(bottom_k)];
    f_ = bottom_end;
  } else if (bottom_touched) {
    bottom_ = -1;  // merged into a cluster placed at the top
  }
}

void ActiveSet::regroup_all() {
  const std::size_t m = w_.comp_size.size();
  for (std::size_t k = 0; k < m; ++k)
    if (w_.comp_stay[k] >= 0) {  // list the staying constituent's rows after all
      const std::int32_t first = w_.comp_stay_first[k], kept = w_.comp_stay_size[k];
      for (std::int32_t q = 0; q < kept; ++q) w_.layout[u(w_.comp_offset[k] + w_.comp_stay_pre[k] + q)] = first + q;
      w_.comp_stay[k] = -1;
    }
  auto& order = w_.src;
  order.clear();
  auto& live = w_.dst;  // live clusters before this round's: the merged ones are empty now
  live.clear();
  for (std::size_t q = 0; q < w_.range.size(); ++q)
    if (w_.range[q].last > w_.range[q].first) live.push_back(static_cast<std::int32_t>(q));
  // Rooms are dormant rows, taken in row order; at most half of the dormant rows go to rooms.
  std::size_t n_live = w_.layout.size();
  for (const std::int32_t q : live) n_live += u(w_.range[u(q)].last - w_.range[u(q)].first);
  std::int32_t spare = static_cast<std::int32_t>((n_ - n_live) / 2);
  std::size_t dormant_row = 0;
  auto take_dormant = [&](std::int32_t want) {
    want = std::min(want, spare);
    spare -= want;
    for (; want > 0; ++dormant_row)
      if (c_.round[dormant_row] < 0) {
        order.push_back(static_cast<std::int32_t>(dormant_row));
        --want;
      }
  };
  auto& first_row = w_.comp_fill;
  first_row.resize(m);
  w_.comp_lo.resize(m);
  w_.comp_hi.resize(m);
  // The largest cluster goes last, as the bottom cluster (its back room: the free rows).
  std::int32_t largest = -1, largest_size = 0;
  bool largest_new = false;
  for (const std::int32_t q : live)
    if (w_.range[u(q)].last - w_.range[u(q)].first > largest_size) {
      largest = q;
      largest_size = w_.range[u(q)].last - w_.range[u(q)].first;
    }
  for (std::size_t k = 0; k < m; ++k)
    if (w_.comp_size[k] > largest_size) {
      largest = static_cast<std::int32_t>(k);
      largest_new = true;
      largest_size = w_.comp_size[k];
    }
  auto emit_old = [&](std::int32_t q, bool last) {
    Range& r = w_.range[u(q)];
    const std::int32_t size = r.last - r.first;
    r.lo = static_cast<std::int32_t>(order.size());
    take_dormant(front_room(size));
    const auto first = static_cast<std::int32_t>(order.size());
    for (std::int32_t row = r.first; row < r.last; ++row) order.push_back(row);
    r.first = first;
    r.last = first + size;
    if (!last) take_dormant(back_room(size));
    r.hi = static_cast<std::int32_t>(order.size());
  };
  auto emit_new = [&](std::size_t k, bool last) {
    const std::int32_t size = w_.comp_size[k];
    w_.comp_lo[k] = static_cast<std::int32_t>(order.size());
    take_dormant(front_room(size));
    first_row[k] = static_cast<std::int32_t>(order.size());
    const auto begin = w_.layout.begin() + w_.comp_offset[k];
    order.insert(order.end(), begin, begin + size);
    if (!last) take_dormant(back_room(size));
    w_.comp_hi[k] = static_cast<std::int32_t>(order.size());
  };
  for (const std::int32_t q : live)
    if (largest_new || q != largest) emit_old(q, false);
  for (const std::int32_t kk : w_.comp_order)
    if (!largest_new || kk != largest) emit_new(u(kk), false);
  if (largest_new)
    emit_new(u(largest), true);
  else if (largest >= 0)
    emit_old(largest, true);
  f_ = static_cast<std::int32_t>(order.size());
  h_ = static_cast<std::int32_t>(n_);
  for (; dormant_row < n_; ++dormant_row)
    if (c_.round[dormant_row] < 0) order.push_back(static_cast<std::int32_t>(dormant_row));
  permute_rows(c_, order, w_.rows);
  auto& ids = w_.rows.ints[0];
  ids.resize(n_);
  for (std::size_t r = 0; r < n_; ++r) ids[r] = w_.id_of_row[u(order[r])];
  w_.id_of_row.swap(ids);
  for (std::size_t r = 0; r < n_; ++r) w_.row_of_id[u(w_.id_of_row[r])] = static_cast<std::int32_t>(r);
  record_new_clusters();
  bottom_ = largest < 0 ? -1 : largest_new ? w_.comp_cluster[u(largest)] : largest;
}

void ActiveSet::move(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src) {
  move_rows(c_, dst, src, w_.rows);
  auto& tmp = w_.rows.ints[0];
  tmp.resize(dst.size());
  for (std::size_t q = 0; q < dst.size(); ++q) tmp[q] = w_.id_of_row[u(src[q])];
  for (std::size_t q = 0; q < dst.size(); ++q) {
    w_.id_of_row[u(dst[q])] = tmp[q];
    w_.row_of_id[u(tmp[q])] = dst[q];
  }
}

void ActiveSet::record_new_clusters() {
  w_.solve_list.clear();
  w_.comp_cluster.resize(w_.comp_size.size());
  for (const std::int32_t kk : w_.comp_order) {
    const auto k = u(kk);
    const std::int32_t first = w_.comp_fill[k], last = first + w_.comp_size[k];
    std::int32_t q = w_.comp_stay[k];
    Range r{first, last, w_.comp_key[k], w_.comp_lo[k], w_.comp_hi[k]};
    if (q >= 0) {
      const std::int32_t kept_first = w_.comp_stay_first[k], kept_last = kept_first + w_.comp_stay_size[k];
      w_.range[u(q)] = r;
      relabel(q, first, kept_first);
      relabel(q, kept_last, last);
    } else {
      q = static_cast<std::int32_t>(w_.range.size());
      w_.range.push_back(r);
      w_.parent[u(cluster_node(q))] = cluster_node(q);
      relabel(q, first, last);
    }
    w_.comp_cluster[k] = q;
    w_.solve_list.emplace_back(first, last);
  }
}

void ActiveSet::relabel(std::int32_t q, std::int32_t first, std::int32_t last) {
  for (std::int32_t row = first; row < last; ++row) {
    w_.cluster_of_grain[u(c_.i[u(row)])] = q;
    w_.cluster_of_grain[u(c_.j[u(row)])] = q;
  }
}

bool ActiveSet::valid() const {
  if (!valid_inverse(w_.id_of_row, w_.row_of_id)) return false;
  for (const auto* marks : {&w_.row_mark, &w_.row_dst_mark, &w_.cluster_mark})
    for (const std::int32_t m : *marks)
      if (m >= w_.stamp_base) return false;
  for (const std::int32_t k : w_.comp_of_root)
    if (k != -1) return false;
  const auto n = static_cast<std::int32_t>(n_);
  if (!(0 <= f_ && f_ <= h_ && h_ <= n)) return false;
  std::vector<unsigned char> taken(n_, 0);  // rows of a cluster, its rooms or the free rows
  auto dormant_span = [&](std::int32_t lo, std::int32_t hi) {
    for (std::int32_t row = lo; row < hi; ++row) {
      if (taken[u(row)] || c_.round[u(row)] >= 0) return false;
      taken[u(row)] = 1;
    }
    return true;
  };
  if (!dormant_span(f_, h_)) return false;
  for (std::size_t q = 0; q < w_.range.size(); ++q) {
    const Range& r = w_.range[q];
    if (r.last == r.first) continue;  // merged into another
    if (!(0 <= r.lo && r.lo <= r.first && r.first < r.last && r.last <= r.hi && r.hi <= n)) return false;
    for (std::int32_t row = r.first; row < r.last; ++row) {
      if (taken[u(row)] || c_.round[u(row)] < 0) return false;
      taken[u(row)] = 1;
      if (w_.cluster_of_grain[u(c_.i[u(row)])] != static_cast<std::int32_t>(q) ||
          w_.cluster_of_grain[u(c_.j[u(row)])] != static_cast<std::int32_t>(q))
        return false;
    }
    if (!dormant_span(r.lo, r.first) || !dormant_span(r.last, r.hi)) return false;
  }
  return true;
}

}  // namespace grancorr::sim
