#include "grancorr/sim/clusters.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <limits>
#include <numeric>
#include <vector>

#include "grancorr/sim/worker_team.hpp"

namespace grancorr::sim {

namespace {
std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

// The grouping of group_clusters on a virtual arrangement: row q is the contact rows[q]. Rewrites
// rows[0, count) so that each cluster is contiguous (clusters in the order of their first row,
// rows in their order within a cluster), so that the caller permutes the contacts only once.
void cluster_rows(std::size_t n_grains, const Contacts& c, std::vector<std::int32_t>& rows, std::size_t count,
                  Clusters& out) {
  const std::size_t k = count;
  std::vector<std::int32_t> parent(n_grains);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t q = 0; q < k; ++q) {
    const auto r = static_cast<std::size_t>(rows[q]);
    const std::int32_t ra = find_root(parent, c.i[r]), rb = find_root(parent, c.j[r]);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);  // smaller index wins: deterministic
  }
  // Number the clusters in the order of their first contact, then a stable counting sort.
  std::vector<std::int32_t> id_of_root(n_grains, -1), label(k);
  std::int32_t n_clusters = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::int32_t r = find_root(parent, c.i[static_cast<std::size_t>(rows[q])]);
    if (id_of_root[r] < 0) id_of_root[r] = n_clusters++;
    label[q] = id_of_root[r];
  }
  out.start.assign(static_cast<std::size_t>(n_clusters) + 1, 0);
  for (std::size_t q = 0; q < k; ++q) ++out.start[static_cast<std::size_t>(label[q]) + 1];
  std::partial_sum(out.start.begin(), out.start.end(), out.start.begin());
  std::vector<std::int32_t> fill(out.start.begin(), out.start.end() - 1), grouped(k);
  for (std::size_t q = 0; q < k; ++q) grouped[static_cast<std::size_t>(fill[label[q]]++)] = rows[q];
  std::copy(grouped.begin(), grouped.end(), rows.begin());
}

}  // namespace

void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out) {
  std::vector<std::int32_t> rows(count);
  std::iota(rows.begin(), rows.end(), 0);
  cluster_rows(n_grains, c, rows, count, out);
  c.permute(rows);
}

namespace {
// Below this many contacts in the small clusters of a call, one thread solves them (a team
// wake-up costs microseconds on a quiet machine, a time slice on a loaded one).
constexpr std::size_t kSerialContacts = 256;

// Solves the clusters ranges[q] = rows [first, last) (each one connected component), in this order
// for what is order-dependent (the measured split choice; results are not).
SolveStats solve_ranges(Grains& g, Contacts& c, const std::vector<std::pair<std::int32_t, std::int32_t>>& ranges,
                        const ContactLaw& law, const SolverSettings& settings, WorkerTeam& team, bool apply_warm) {
  const bool fric = law.frictional();
  const bool teamwork = team.size() > 1;
  auto big = [&](std::size_t q) {
    return teamwork && static_cast<std::size_t>(ranges[q].second - ranges[q].first) >= kTeamClusterContacts;
  };
  auto solve_one = [&](std::size_t q, SolveStats& st, WorkerTeam* whole) {
    const auto first = static_cast<std::size_t>(ranges[q].first), last = static_cast<std::size_t>(ranges[q].second);
    if (last - first == 1 && (apply_warm || c.pn[first] == 0.0)) {
      // Isolated pair: the local solve is the exact solution of the cluster (closed form).
      const std::size_t k = first;
      if (!apply_warm) {  // its impulse is in the velocities: take it out first
        c.pn[k] = -c.pn[k];
        c.pt[k] = -c.pt[k];
        apply_impulses(g, c, k, k + 1, fric);
      }
      const double un = normal_velocity(g, c, k, law.shear_rate);
      const LocalImpulse p = local_solve(c, k, law, un, fric ? tangential_velocity(g, c, k, law.shear_rate) : 0.0);
      c.pn[k] = p.pn;
      c.pt[k] = p.pt;
      apply_impulses(g, c, k, k + 1, fric);
      SolveStats one;
      one.iterations = 1;
      one.contact_updates = 1;
      st.merge(one);
      return;
    }
    if (apply_warm) apply_impulses(g, c, first, last, fric);
    st.merge(solve_cluster(g, c, first, last, law, settings, whole));
  };
  const std::size_t n = ranges.size();
  SolveStats total;
  if (team.size() <= 1) {
    for (std::size_t q = 0; q < n; ++q) solve_one(q, total, nullptr);
    return total;
  }
  // A large cluster (the giant cluster of a dense flow) goes either to the whole team, before the
  // others, or first into the queue for one thread while the rest take the small clusters; which
  // is faster is measured (split_choice.hpp: the result is the same bit for bit either way).
  using clock = std::chrono::steady_clock;
  std::vector<std::size_t> queue;
  queue.reserve(n);
  std::vector<double> alone_s(static_cast<std::size_t>(team.size()), 0.0);
  std::vector<std::int64_t> alone_updates(static_cast<std::size_t>(team.size()), 0);
  for (std::size_t q = 0; q < n; ++q) {
    if (!big(q)) continue;
    if (team.split.team_next()) {
      const auto t0 = clock::now();
      SolveStats one;
      solve_one(q, one, &team);
      if (one.contact_updates > 0)
        team.split.record(true, std::chrono::duration<double>(clock::now() - t0).count(), one.contact_updates);
      total.merge(one);
    } else {
      queue.push_back(q);
    }
  }
  const std::size_t n_alone = queue.size();
  std::size_t queued_contacts = 0;
  for (std::size_t q = 0; q < n; ++q)
    if (!big(q)) {
      queue.push_back(q);
      queued_contacts += static_cast<std::size_t>(ranges[q].second - ranges[q].first);
    }
  // A few small clusters (dilute flows, late active-set rounds) are not worth waking the team.
  if (n_alone == 0 && queued_contacts < kSerialContacts) {
    for (const std::size_t q : queue) solve_one(q, total, nullptr);
    return total;
  }
  // Clusters are independent, so dynamic scheduling cannot change any result; the statistics
  // are maxima and integer sums, which do not depend on the order either.
  std::atomic<std::size_t> next{0};
  std::vector<SolveStats> part(static_cast<std::size_t>(team.size()));
  team.run([&](int t) {
    const auto tt = static_cast<std::size_t>(t);
    for (std::size_t r = next.fetch_add(1); r < queue.size(); r = next.fetch_add(1)) {
      if (r >= n_alone) {
        solve_one(queue[r], part[tt], nullptr);
        continue;
      }
      const auto t0 = clock::now();
      const std::int64_t before = part[tt].contact_updates;
      solve_one(queue[r], part[tt], nullptr);
      alone_s[tt] += std::chrono::duration<double>(clock::now() - t0).count();
      alone_updates[tt] += part[tt].contact_updates - before;
    }
  });
  for (std::size_t t = 0; t < part.size(); ++t) {
    total.merge(part[t]);
    if (alone_updates[t] > 0) team.split.record(false, alone_s[t], alone_updates[t]);
  }
  return total;
}

}  // namespace

SolveStats solve_clusters(Grains& g, Contacts& c, const Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, WorkerTeam& team, bool apply_warm, std::int32_t only_round) {
  std::vector<std::pair<std::int32_t, std::int32_t>> ranges;
  for (std::size_t q = 0; q < cl.count(); ++q) {
    const std::int32_t first = cl.start[q], last = cl.start[q + 1];
    bool dirty = only_round < 0;
    for (auto k = first; k < last && !dirty; ++k) dirty = c.round[static_cast<std::size_t>(k)] == only_round;
    if (dirty) ranges.emplace_back(first, last);  // the others converged earlier, untouched since: left alone
  }
  return solve_ranges(g, c, ranges, law, settings, team, apply_warm);
}

namespace {
// The active-set rounds without regrouping every contact each round.
//
// Contact identity: the row as built (build_contacts' order), kept in id_of_row/row_of_id as
// rows move. Every cluster is a contiguous range of rows. Rows [f, h) are dormant; below f and
// from h on lie clusters and dormant rows filling places that clusters left. A round joins a set
// of dormant contacts: with the clusters their grains belong to (found through cluster_of_grain)
// they form new clusters (union–find over the joined contacts' grains and the touched clusters
// only). One new cluster is written at f (the bottom: the cluster ending at f extended in place
// when it comes first in the new one, as the giant cluster of a dense flow does), the others
// below h; the dormant rows found there move into the places the touched clusters and joined
// contacts left. A round thus moves the rows of the touched clusters and joined contacts only,
// less the bottom cluster's; a full regrouping is left for when f and h meet.
//
// Bit for bit the step of a full regrouping each round (stable by current position, joined
// contacts after, clusters in the order of their first row): that regrouping keeps the clusters
// in an order that a key reproduces — a merged cluster takes the place of its first constituent,
// so its key is the smallest of theirs; a cluster of joined contacts only comes after all
// earlier ones, in the order of its first contact, so it takes the next new key. Inside a merged
// cluster the rows are its constituents' rows in key order, then the joined contacts by identity
// (the regrouping never changes the relative order of dormant contacts). Each cluster's solve
// therefore sees the same rows in the same order; clusters are independent and untouched ones
// are not solved again, so impulses and velocities are the same to the bit. Only where whole
// clusters sit among the rows differs (lists and sums over all contacts see another order).
class ActiveSet {
 public:
  using Range = ActiveSetWork::Range;

  ActiveSet(const Grains& g, Contacts& c, ActiveSetWork& w) : c_(c), w_(w), G_(g.size()), n_(c.size()) {
    w_.id_of_row.resize(n_);
    std::iota(w_.id_of_row.begin(), w_.id_of_row.end(), 0);
    w_.row_of_id = w_.id_of_row;
    w_.cluster_of_grain.assign(G_, -1);
    w_.parent.resize(G_ + n_);
    std::iota(w_.parent.begin(), w_.parent.begin() + static_cast<std::ptrdiff_t>(G_), 0);
    w_.comp_of_root.assign(G_ + n_, -1);
    w_.row_mark.assign(n_, -1);
    w_.cluster_mark.assign(n_, -1);
    w_.row_dst_mark.assign(n_, -1);
    w_.range.clear();
    h_ = static_cast<std::int32_t>(n_);
  }

  // Joins the contacts w_.joined (identities, ascending; their round already set): merges them with the clusters they
  // touch, moves the rows, and leaves the new clusters in w_.solve_list, in key order.
  void join(std::int32_t stamp) {
    find_components(stamp);
    place(stamp);
    for (const std::int32_t r : w_.comp_root) w_.comp_of_root[u(r)] = -1;
    for (const std::int32_t nd : w_.nodes) w_.parent[u(nd)] = nd;
  }

  // Every live cluster, in key order.
  void live_list(std::vector<std::pair<std::int32_t, std::int32_t>>& out) const {
    auto& keyed = w_.keyed;
    keyed.clear();
    for (std::size_t q = 0; q < w_.range.size(); ++q)
      if (w_.range[q].last > w_.range[q].first) keyed.push_back(static_cast<std::int32_t>(q));
    std::sort(keyed.begin(), keyed.end(),
              [&](std::int32_t a, std::int32_t b) { return w_.range[u(a)].key < w_.range[u(b)].key; });
    out.clear();
    for (const std::int32_t q : keyed) out.emplace_back(w_.range[u(q)].first, w_.range[u(q)].last);
  }

  // cl.start: the clusters in row order, each dormant row a range of its own.
  void write_ranges(Clusters& cl) const {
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
  }

 private:
  static std::size_t u(std::int32_t k) { return static_cast<std::size_t>(k); }
  std::int32_t grain_node(std::int32_t grain) const {
    const std::int32_t q = w_.cluster_of_grain[u(grain)];
    return q < 0 ? grain : cluster_node(q);
  }
  std::int32_t cluster_node(std::int32_t q) const { return static_cast<std::int32_t>(G_) + q; }
  std::int32_t find(std::int32_t a) {
    auto& p = w_.parent;
    while (p[u(a)] != a) {
      p[u(a)] = p[u(p[u(a)])];  // path halving
      a = p[u(a)];
    }
    return a;
  }
  std::int32_t comp_of_row(std::int32_t row) { return w_.comp_of_root[u(find(grain_node(c_.i[u(row)])))]; }

  // The components of the round (comp_root, in the order of their first joined contact), their
  // keys and sizes, and w_.layout: the rows of the new clusters in key order, each cluster its
  // constituents' rows in key order, then its joined contacts by identity.
  void find_components(std::int32_t stamp) {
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
      if (ra != rb) w_.parent[u(std::max(ra, rb))] = std::min(ra, rb);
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
    auto& order = w_.comp_order;
    order.resize(w_.comp_root.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return w_.comp_key[u(a)] < w_.comp_key[u(b)]; });
    w_.comp_offset.resize(order.size());
    std::int32_t offset = 0;
    for (const std::int32_t k : order) {
      w_.comp_offset[u(k)] = offset;
      offset += w_.comp_size[u(k)];
    }
    w_.layout.resize(u(offset));
    // The bottom cluster heads its new cluster (the smallest key): it can grow in place, and its
    // rows, first in the layout, need not be listed (regroup_all lists them if it runs).
    extend_ = -1;
    if (bottom_ >= 0 && w_.cluster_mark[u(bottom_)] == stamp) {
      const std::int32_t k = w_.comp_of_root[u(find(cluster_node(bottom_)))];
      if (w_.range[u(bottom_)].key == w_.comp_key[u(k)]) extend_ = k;
    }
    auto& fill = w_.comp_fill;
    fill = w_.comp_offset;
    std::sort(w_.touched.begin(), w_.touched.end(),
              [&](std::int32_t a, std::int32_t b) { return w_.range[u(a)].key < w_.range[u(b)].key; });
    for (const std::int32_t q : w_.touched) {
      const auto k = u(w_.comp_of_root[u(find(cluster_node(q)))]);
      Range& rq = w_.range[u(q)];
      if (q == bottom_ && extend_ >= 0) fill[k] += rq.last - rq.first;
      else
        for (std::int32_t row = rq.first; row < rq.last; ++row) w_.layout[u(fill[k]++)] = row;
      rq.last = rq.first;  // merged: no longer a cluster of its own
    }
    for (const std::int32_t id : w_.joined) {
      const std::int32_t row = w_.row_of_id[u(id)];
      w_.layout[u(fill[u(comp_of_row(row))]++)] = row;
    }
  }

  // Writes the new clusters into the dormant rows [f, h): the one that goes on growing at the
  // bottom (from f up), the others at the top (from h down); the dormant rows found there move to
  // the places the clusters and joined contacts left. The bottom one is the cluster that ends at
  // f, extended in place when it heads its new cluster (its rows first in key order: the giant
  // cluster of a dense flow, whose rows then never move), else the largest new cluster when it is
  // larger than that one.
  void place(std::int32_t stamp) {
    const std::int32_t f = f_, h = h_;
    std::int32_t bottom = extend_;  // new cluster at the bottom
    const std::int32_t keep = extend_ >= 0 ? f - bottom_first_ : 0;  // its rows already in place
    if (bottom < 0) {
      const std::int32_t now = bottom_ >= 0 && w_.cluster_mark[u(bottom_)] != stamp ? f - bottom_first_ : 0;
      for (std::size_t k = 0; k < w_.comp_size.size(); ++k)
        if (w_.comp_size[k] > now && (bottom < 0 || w_.comp_size[k] > w_.comp_size[u(bottom)]))
          bottom = static_cast<std::int32_t>(k);
    }
    const std::int32_t R = static_cast<std::int32_t>(w_.layout.size());
    const std::int32_t at_bottom = bottom >= 0 ? w_.comp_size[u(bottom)] - keep : 0;
    const std::int32_t at_top = R - (bottom >= 0 ? w_.comp_size[u(bottom)] : 0);
    if (w_.always_regroup || f + at_bottom > h - at_top) {
      regroup_all();  // no room left between the frontiers: one full regrouping
      return;
    }
    w_.dst.clear();
    w_.src.clear();
    auto put = [&](std::int32_t k, std::int32_t skip, std::int32_t to) {
      const std::int32_t first = w_.comp_offset[u(k)];
      for (std::int32_t q = first + skip; q < first + w_.comp_size[u(k)]; ++q) {
        w_.dst.push_back(to++);
        w_.src.push_back(w_.layout[u(q)]);
      }
    };
    auto& first_row = w_.comp_fill;  // each new cluster's first row
    first_row.resize(w_.comp_size.size());
    if (bottom >= 0) {
      first_row[u(bottom)] = keep > 0 ? bottom_first_ : f;
      put(bottom, keep, f);
    }
    std::int32_t to = h - at_top;
    for (const std::int32_t k : w_.comp_order) {
      if (k == bottom) continue;
      first_row[u(k)] = to;
      put(k, 0, to);
      to += w_.comp_size[u(k)];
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
    record_new_clusters(extend_);
    if (extend_ >= 0) {
      f_ = f + at_bottom;  // bottom_ grew in place
    } else if (bottom >= 0) {
      bottom_ = static_cast<std::int32_t>(w_.range.size() - w_.comp_order.size()) + position_in_order(bottom);
      bottom_first_ = first_row[u(bottom)];
      f_ = f + at_bottom;
    } else if (bottom_ >= 0 && w_.cluster_mark[u(bottom_)] == stamp) {
      bottom_ = -1;  // merged into a cluster placed at the top
    }
    h_ = h - at_top;
  }

  std::int32_t position_in_order(std::int32_t k) const {
    const auto it = std::find(w_.comp_order.begin(), w_.comp_order.end(), k);
    return static_cast<std::int32_t>(it - w_.comp_order.begin());
  }

  // All live clusters contiguous from row 0, the largest last (the bottom cluster, at f), the
  // dormant rows after it. Their order among the rows does not matter: only the
  // order inside each cluster does, and that is kept.
  void regroup_all() {
    if (extend_ >= 0) {
      for (std::int32_t q = 0; q < f_ - bottom_first_; ++q) w_.layout[u(w_.comp_offset[u(extend_)] + q)] = bottom_first_ + q;
      extend_ = -1;
    }
    auto& order = w_.src;
    order.clear();
    auto& live = w_.dst;  // live clusters before this round's: the merged ones are empty now
    live.clear();
    for (std::size_t q = 0; q < w_.range.size(); ++q)
      if (w_.range[q].last > w_.range[q].first) live.push_back(static_cast<std::int32_t>(q));
    // The largest cluster: an old one (largest_new false) or a new one (index into the components).
    std::int32_t largest = -1, largest_size = 0;
    bool largest_new = false;
    for (const std::int32_t q : live)
      if (w_.range[u(q)].last - w_.range[u(q)].first > largest_size) {
        largest = q;
        largest_size = w_.range[u(q)].last - w_.range[u(q)].first;
      }
    for (std::size_t k = 0; k < w_.comp_size.size(); ++k)
      if (w_.comp_size[k] > largest_size) {
        largest = static_cast<std::int32_t>(k);
        largest_new = true;
        largest_size = w_.comp_size[k];
      }
    auto& first_row = w_.comp_fill;
    first_row.resize(w_.comp_size.size());
    auto emit_old = [&](std::int32_t q) {
      Range& r = w_.range[u(q)];
      const auto first = static_cast<std::int32_t>(order.size());
      for (std::int32_t row = r.first; row < r.last; ++row) order.push_back(row);
      r.first = first;
      r.last = static_cast<std::int32_t>(order.size());
    };
    auto emit_new = [&](std::int32_t k) {
      first_row[u(k)] = static_cast<std::int32_t>(order.size());
      const auto begin = w_.layout.begin() + w_.comp_offset[u(k)];
      order.insert(order.end(), begin, begin + w_.comp_size[u(k)]);
    };
    for (const std::int32_t q : live)
      if (largest_new || q != largest) emit_old(q);
    for (std::size_t k = 0; k < w_.comp_size.size(); ++k)
      if (!largest_new || static_cast<std::int32_t>(k) != largest) emit_new(static_cast<std::int32_t>(k));
    if (largest_new) emit_new(largest);
    else if (largest >= 0) emit_old(largest);
    const auto n_live = static_cast<std::int32_t>(order.size());
    for (std::size_t row = 0; row < n_; ++row)
      if (c_.round[row] < 0) order.push_back(static_cast<std::int32_t>(row));
    c_.permute(order, w_.rows);
    auto& ids = w_.rows.ints;
    ids.resize(n_);
    for (std::size_t r = 0; r < n_; ++r) ids[r] = w_.id_of_row[u(order[r])];
    w_.id_of_row.swap(ids);
    for (std::size_t r = 0; r < n_; ++r) w_.row_of_id[u(w_.id_of_row[r])] = static_cast<std::int32_t>(r);
    record_new_clusters(-1);
    bottom_ = !largest_new ? largest
                           : static_cast<std::int32_t>(w_.range.size() - w_.comp_order.size()) + position_in_order(largest);
    if (bottom_ >= 0) bottom_first_ = w_.range[u(bottom_)].first;
    f_ = n_live;
    h_ = static_cast<std::int32_t>(n_);
  }

  // Rows dst[q] ← src[q] in every column and in the identity map.
  void move(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src) {
    c_.move_rows(dst, src, w_.rows);
    auto& tmp = w_.rows.ints;
    tmp.resize(dst.size());
    for (std::size_t q = 0; q < dst.size(); ++q) tmp[q] = w_.id_of_row[u(src[q])];
    for (std::size_t q = 0; q < dst.size(); ++q) {
      w_.id_of_row[u(dst[q])] = tmp[q];
      w_.row_of_id[u(tmp[q])] = dst[q];
    }
  }

  // The new clusters (first rows in comp_fill), in key order: their records, their grains and
  // the solve list. The bottom cluster grown in place (component `grown`, −1: none) keeps its
  // record, and only its new rows from f_ on name it to their grains.
  void record_new_clusters(std::int32_t grown) {
    w_.solve_list.clear();
    for (const std::int32_t k : w_.comp_order) {
      const std::int32_t first = w_.comp_fill[u(k)], last = first + w_.comp_size[u(k)];
      std::int32_t q = bottom_, relabel = f_;
      if (k == grown) {
        w_.range[u(q)] = {first, last, w_.comp_key[u(k)]};
      } else {
        q = static_cast<std::int32_t>(w_.range.size());
        w_.range.push_back({first, last, w_.comp_key[u(k)]});
        w_.parent[u(cluster_node(q))] = cluster_node(q);
        relabel = first;
      }
      for (std::int32_t row = relabel; row < last; ++row) {
        w_.cluster_of_grain[u(c_.i[u(row)])] = q;
        w_.cluster_of_grain[u(c_.j[u(row)])] = q;
      }
      w_.solve_list.emplace_back(first, last);
    }
  }

  Contacts& c_;
  ActiveSetWork& w_;
  std::size_t G_, n_;
  // Rows [f_, h_) are dormant; bottom_ (−1: none) is the cluster [bottom_first_, f_).
  std::int32_t f_ = 0, h_ = 0, bottom_ = -1, bottom_first_ = 0;
  std::int32_t extend_ = -1;  // this round's component that grows bottom_ in place (−1: none)
  std::int32_t next_key_ = 0;
};
}  // namespace

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      WorkerTeam& team, double live_gap) {
  const std::size_t n = c.size();
  ActiveSetWork& w = cl.work;
  ActiveSet set(g, c, w);
  // Round 0: impacting contacts and those with a warm start; the others start dormant with P = 0.
  w.joined.clear();
  std::size_t dormant = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (starts_live(c, k, law, 0.0)) {
      c.round[k] = 0;
      w.joined.push_back(static_cast<std::int32_t>(k));
    } else {
      c.pn[k] = c.pt[k] = 0.0;
      ++dormant;
    }
  }
  set.join(0);
  std::int32_t stamp = 1;  // of each join (the marks of a join must differ from the earlier ones')
  std::int32_t largest = 0;
  for (const auto& [first, last] : w.solve_list) largest = std::max(largest, last - first);
  if (live_gap > 0.0 && dormant > 0 && largest >= kNetworkContacts) {
    // A network: the contacts closing within live_gap join the first round (clusters.hpp).
    w.joined.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (c.round[k] < 0 && starts_live(c, k, law, live_gap)) {
        c.round[k] = 0;
        w.joined.push_back(w.id_of_row[k]);
      }
    if (!w.joined.empty()) {
      std::sort(w.joined.begin(), w.joined.end());
      dormant -= w.joined.size();
      set.join(stamp++);
      set.live_list(w.solve_list);  // every cluster is new to this step's solve
    }
  }
  SolveStats total = solve_ranges(g, c, w.solve_list, law, settings, team, true);
  for (std::int32_t round = 1; dormant > 0; ++round) {
    // Every dormant contact is checked, in row order (the columns read in sequence); the joined
    // ones are then taken by identity.
    w.joined.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (c.round[k] < 0 && normal_velocity(g, c, k, law.shear_rate) < c.target_n[k]) {
        c.round[k] = round;
        w.joined.push_back(w.id_of_row[k]);
      }
    if (w.joined.empty()) break;  // no dormant contact violated: done
    std::sort(w.joined.begin(), w.joined.end());
    dormant -= w.joined.size();
    set.join(stamp++);
    total.merge(solve_ranges(g, c, w.solve_list, law, settings, team, false));
    total.rounds = round;
  }
  // cl spans every contact for the observers: the clusters, and each dormant row on its own.
  set.write_ranges(cl);
  return total;
}

}  // namespace grancorr::sim
