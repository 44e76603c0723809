#include "grancorr/sim/clusters.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "grancorr/support/worker_team.hpp"
#include "branch_free.hpp"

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
                  std::vector<std::int32_t>& start) {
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
  start.assign(static_cast<std::size_t>(n_clusters) + 1, 0);
  for (std::size_t q = 0; q < k; ++q) ++start[static_cast<std::size_t>(label[q]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1), grouped(k);
  for (std::size_t q = 0; q < k; ++q) grouped[static_cast<std::size_t>(fill[label[q]]++)] = rows[q];
  std::copy(grouped.begin(), grouped.end(), rows.begin());
}

// solve_step's first-round grouping in one labelling: what cluster_rows gives on the live rows
// (row order), and with the network rule what a second cluster_rows gives on those rows as
// grouped followed by the near rows (row order). That second grouping keeps each first-pass
// cluster's rows together and in their order (they are contiguous there), puts a merged cluster
// where its first constituent was and clusters of near rows only after all others, by their first
// near row. So the live rows are united once, the near rows into the same forest, and each row
// is written once, into scratch kept in the work struct. Why: the two cluster_rows calls united
// and labelled the live rows twice, sorted and copied them twice, and allocated their arrays
// (sized by the grains and the rows) on every call: ~7 % of a step at 10⁴ grains, ν = 0.8.
class FirstRound {
 public:
  FirstRound(std::size_t n_grains, const Contacts& c, ActiveSetWork& w) : c_(c), w_(w), G_(n_grains) {}

  // Unites the live rows w_.layout (row order) and numbers their clusters by first row; returns
  // the largest one's size.
  std::int32_t live_clusters() {
    auto& uf = w_.uf;
    uf.resize(G_);
    std::iota(uf.begin(), uf.end(), 0);
    if (w_.id_of_root.size() < G_) w_.id_of_root.assign(G_, -1);  // −1 between calls
    const auto& live = w_.layout;
    for (const std::int32_t row : live) unite(row);
    auto& label = w_.live_label;
    label.resize(live.size());
    w_.pass_root.clear();
    w_.pass_size.clear();
    for (std::size_t q = 0; q < live.size(); ++q) {
      const std::int32_t r = find_root(uf, c_.i[u(live[q])]);
      std::int32_t id = w_.id_of_root[u(r)];
      if (id < 0) {
        id = static_cast<std::int32_t>(w_.pass_root.size());
        w_.id_of_root[u(r)] = id;
        w_.pass_root.push_back(r);
        w_.pass_size.push_back(0);
      }
      label[q] = id;
      ++w_.pass_size[u(id)];
    }
    for (const std::int32_t r : w_.pass_root) w_.id_of_root[u(r)] = -1;
    std::int32_t largest = 0;
    for (const std::int32_t size : w_.pass_size) largest = std::max(largest, size);
    return largest;
  }

  // With with_near, unites the near rows w_.near into the forest; then writes w_.layout (the
  // rows grouped) and w_.group_start (the clusters' boundaries).
  void finish(bool with_near) {
    auto& uf = w_.uf;
    auto& start = w_.group_start;
    auto& roots = w_.final_root;
    start.assign(1, 0);
    roots.clear();
    auto cluster_of_root = [&](std::int32_t r) {
      std::int32_t id = w_.id_of_root[u(r)];
      if (id < 0) {
        id = static_cast<std::int32_t>(roots.size());
        w_.id_of_root[u(r)] = id;
        roots.push_back(r);
        start.push_back(0);
      }
      return id;
    };
    const auto& near = w_.near;
    if (with_near)
      for (const std::int32_t row : near) unite(row);
    const std::size_t n_pass = w_.pass_root.size();
    auto& pass_label = w_.pass_label;
    pass_label.resize(n_pass);
    for (std::size_t t = 0; t < n_pass; ++t) {  // the first-pass clusters in order: a merged one at its first
      pass_label[t] = cluster_of_root(find_root(uf, w_.pass_root[t]));
      start[u(pass_label[t]) + 1] += w_.pass_size[t];
    }
    auto& near_label = w_.near_label;
    near_label.resize(with_near ? near.size() : 0);
    for (std::size_t q = 0; q < near_label.size(); ++q) {
      near_label[q] = cluster_of_root(find_root(uf, c_.i[u(near[q])]));
      ++start[u(near_label[q]) + 1];
    }
    for (const std::int32_t r : roots) w_.id_of_root[u(r)] = -1;
    std::partial_sum(start.begin(), start.end(), start.begin());
    // Each first-pass cluster's first row within its cluster, constituents in order; the near
    // rows then follow the constituents (roots becomes the fill of each cluster).
    auto& fill = roots;
    fill.assign(start.begin(), start.end() - 1);
    auto& pass_first = w_.pass_first;
    pass_first.resize(n_pass);
    for (std::size_t t = 0; t < n_pass; ++t) {
      pass_first[t] = fill[u(pass_label[t])];
      fill[u(pass_label[t])] += w_.pass_size[t];
    }
    const auto& live = w_.layout;
    auto& out = w_.grouped;
    out.resize(live.size() + near_label.size());
    for (std::size_t q = 0; q < live.size(); ++q) out[u(pass_first[u(w_.live_label[q])]++)] = live[q];
    for (std::size_t q = 0; q < near_label.size(); ++q) out[u(fill[u(near_label[q])]++)] = near[q];
    w_.layout.swap(out);
  }

 private:
  static std::size_t u(std::int32_t k) { return static_cast<std::size_t>(k); }
  void unite(std::int32_t row) {  // as cluster_rows: the smaller root wins
    const std::int32_t ra = find_root(w_.uf, c_.i[u(row)]), rb = find_root(w_.uf, c_.j[u(row)]);
    if (ra != rb) w_.uf[u(std::max(ra, rb))] = std::min(ra, rb);
  }

  const Contacts& c_;
  ActiveSetWork& w_;
  std::size_t G_;
};

}  // namespace

void group_clusters(std::size_t n_grains, Contacts& c, std::size_t count, Clusters& out) {
  std::vector<std::int32_t> rows(count);
  std::iota(rows.begin(), rows.end(), 0);
  cluster_rows(n_grains, c, rows, count, out.start);
  c.permute(rows);
}

namespace {
// Clusters of at least this many contacts get rooms in the active-set rounds (ActiveSet).
constexpr std::int32_t kRoomRows = 16;

// Below this many contacts in the small clusters of a call, one thread solves them (a team
// wake-up costs microseconds on a quiet machine, a time slice on a loaded one).
constexpr std::size_t kSerialContacts = 256;

// Solves the clusters ranges[q] = rows [first, last) (each one connected component), in this order
// for what is order-dependent (the measured split choice; results are not).
// scratch[t] is thread t's solve scratch (grown here to the team's size).
SolveStats solve_ranges(Grains& g, Contacts& c, const std::vector<std::pair<std::int32_t, std::int32_t>>& ranges,
                        const ContactLaw& law, const SolverSettings& settings, support::WorkerTeam& team, bool apply_warm,
                        std::vector<SolveScratch>& scratch) {
  if (scratch.size() < static_cast<std::size_t>(team.size())) scratch.resize(static_cast<std::size_t>(team.size()));
  const bool fric = law.frictional();
  const bool teamwork = team.size() > 1;
  auto big = [&](std::size_t q) {
    return teamwork && static_cast<std::size_t>(ranges[q].second - ranges[q].first) >= kTeamClusterContacts;
  };
  // On thread t (0: the caller; a whole team shares the caller's scratch).
  auto solve_one = [&](std::size_t q, SolveStats& st, int t, support::WorkerTeam* whole) {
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
    st.merge(solve_cluster(g, c, first, last, law, settings, scratch[static_cast<std::size_t>(t)], whole, apply_warm));
  };
  const std::size_t n = ranges.size();
  SolveStats total;
  if (team.size() <= 1) {
    for (std::size_t q = 0; q < n; ++q) solve_one(q, total, 0, nullptr);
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
      solve_one(q, one, 0, &team);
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
    for (const std::size_t q : queue) solve_one(q, total, 0, nullptr);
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
        solve_one(queue[r], part[tt], t, nullptr);
        continue;
      }
      const auto t0 = clock::now();
      const std::int64_t before = part[tt].contact_updates;
      solve_one(queue[r], part[tt], t, nullptr);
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

SolveStats solve_clusters(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law,
                          const SolverSettings& settings, support::WorkerTeam& team, bool apply_warm, std::int32_t only_round) {
  std::vector<std::pair<std::int32_t, std::int32_t>> ranges;
  for (std::size_t q = 0; q < cl.count(); ++q) {
    const std::int32_t first = cl.start[q], last = cl.start[q + 1];
    bool dirty = only_round < 0;
    for (auto k = first; k < last && !dirty; ++k) dirty = c.round[static_cast<std::size_t>(k)] == only_round;
    if (dirty) ranges.emplace_back(first, last);  // the others converged earlier, untouched since: left alone
  }
  return solve_ranges(g, c, ranges, law, settings, team, apply_warm, cl.work.solve);
}

namespace {
// The active-set rounds without regrouping every contact each round.
//
// Contact identity: the row as built (build_contacts' order), kept in id_of_row/row_of_id as
// rows move. Every cluster is a contiguous range of rows [first, last); a cluster of at least
// kRoomRows contacts also has rooms: the rows [lo, first) and [last, hi) hold dormant contacts
// only. Rows [f, n) are dormant (the free rows); below f lie clusters, their rooms and dormant
// rows filling places that clusters left. A round joins a set of dormant contacts: with the
// clusters their grains belong to (found through cluster_of_grain) they form new clusters
// (union–find over the joined contacts' grains and the touched clusters only). A new cluster
// grows in place when one of its constituents has room for the rows that go before it and
// after it (the largest such one stays; in a dense flow the giant cluster, and every other large
// cluster it or the joined contacts merge into); the others are written at f, with rooms when
// large. The dormant rows found where rows are written move into the places the touched clusters
// and joined contacts left. A round thus moves the rows of the joined contacts and of the
// constituents that do not stay; a full regrouping (which lays out the rooms anew) is left for
// when the free rows run out.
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

  // Joins the contacts w_.joined (identities, ascending; their round already set): merges them with the clusters they
  // touch, moves the rows, and leaves the new clusters in w_.solve_list, in key order.
  void join(std::int32_t round) {
    const std::int32_t stamp = base_ + round;
    w_.stamp_base = stamp + 1;
    find_components(stamp);
    place(stamp);
    for (const std::int32_t r : w_.comp_root) w_.comp_of_root[u(r)] = -1;
    for (const std::int32_t nd : w_.nodes) w_.parent[u(nd)] = nd;
  }

  // The step's first clusters at once, from a grouping of the live contacts (identities =
  // rows, nothing moved yet): cluster q holds w_.layout[start[q], start[q+1]) and has key q.
  // When at least half the rows are live (a network), laid out by one permutation of all rows
  // (regroup_all: rooms, the largest last); else written into the free rows as a round writes
  // new clusters (place), which moves only the live rows and the dormant ones they displace.
  void install(const std::vector<std::int32_t>& start) {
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
    if (2 * w_.layout.size() >= n_) regroup_all();
    else place(base_);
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
  // keys and sizes, the constituent that stays in place (comp_stay), and w_.layout: the rows of
  // the new clusters in key order, each cluster its constituents' rows in key order, then its
  // joined contacts by identity; the staying constituent's rows are not listed (regroup_all lists
  // them if it runs).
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
    const std::size_t m = w_.comp_root.size();
    auto& order = w_.comp_order;
    order.resize(m);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return w_.comp_key[u(a)] < w_.comp_key[u(b)]; });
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

  // Rooms of a cluster of `size` rows written at the free rows: before it and after it (the
  // giant cluster of a dense flow mostly absorbs clusters and contacts of larger key, after it).
  static std::int32_t front_room(std::int32_t size) { return size >= kRoomRows ? size / 4 : 0; }
  static std::int32_t back_room(std::int32_t size) { return size >= kRoomRows ? size / 2 : 0; }

  // Writes the rows of the new clusters: a component with a staying constituent into that one's
  // rooms, the others into the free rows [f, h), each with its rooms: the largest one at f as
  // the new bottom cluster (whose back room is all the free rows: in a dense flow the giant
  // cluster, which grows through the whole step) when it is larger than the bottom one, the
  // others from h down. The dormant rows found there move to the places the clusters and joined
  // contacts left.
  void place(std::int32_t stamp) {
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
        if (w_.comp_stay[k] < 0 && w_.comp_size[k] > now &&
            (bottom_k < 0 || w_.comp_size[k] > w_.comp_size[u(bottom_k)]))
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

  // All live clusters contiguous from row 0, each large one with its rooms, the dormant rows
  // after them. Their order among the rows does not matter: only the order inside each cluster
  // does, and that is kept.
  void regroup_all() {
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
    if (largest_new) emit_new(u(largest), true);
    else if (largest >= 0) emit_old(largest, true);
    f_ = static_cast<std::int32_t>(order.size());
    h_ = static_cast<std::int32_t>(n_);
    for (; dormant_row < n_; ++dormant_row)
      if (c_.round[dormant_row] < 0) order.push_back(static_cast<std::int32_t>(dormant_row));
    c_.permute(order, w_.rows);
    auto& ids = w_.rows.ints[0];
    ids.resize(n_);
    for (std::size_t r = 0; r < n_; ++r) ids[r] = w_.id_of_row[u(order[r])];
    w_.id_of_row.swap(ids);
    for (std::size_t r = 0; r < n_; ++r) w_.row_of_id[u(w_.id_of_row[r])] = static_cast<std::int32_t>(r);
    record_new_clusters();
    bottom_ = largest < 0 ? -1 : largest_new ? w_.comp_cluster[u(largest)] : largest;
  }

  // Rows dst[q] ← src[q] in every column and in the identity map.
  void move(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src) {
    c_.move_rows(dst, src, w_.rows);
    auto& tmp = w_.rows.ints[0];
    tmp.resize(dst.size());
    for (std::size_t q = 0; q < dst.size(); ++q) tmp[q] = w_.id_of_row[u(src[q])];
    for (std::size_t q = 0; q < dst.size(); ++q) {
      w_.id_of_row[u(dst[q])] = tmp[q];
      w_.row_of_id[u(tmp[q])] = dst[q];
    }
  }

  // The new clusters (first rows in comp_fill, rooms in comp_lo/comp_hi), in key order: their
  // records, their grains and the solve list. A cluster grown in place keeps its constituent's
  // record, and only its new rows name it to their grains.
  void record_new_clusters() {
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
  void relabel(std::int32_t q, std::int32_t first, std::int32_t last) {
    for (std::int32_t row = first; row < last; ++row) {
      w_.cluster_of_grain[u(c_.i[u(row)])] = q;
      w_.cluster_of_grain[u(c_.j[u(row)])] = q;
    }
  }

  Contacts& c_;
  ActiveSetWork& w_;
  std::size_t G_, n_;
  // Rows [f_, h_) are dormant (the free rows); bottom_ (−1: none) ends at f_, and its back room
  // is the free rows.
  std::int32_t f_ = 0, h_ = 0, bottom_ = -1;
  std::int32_t next_key_ = 0;
  std::int32_t base_ = 0;  // this step's stamps: base_ (install), base_ + round (a round's join)
};
}  // namespace

SolveStats solve_step(Grains& g, Contacts& c, Clusters& cl, const ContactLaw& law, const SolverSettings& settings,
                      support::WorkerTeam& team, double live_gap) {
  const std::size_t n = c.size();
  ActiveSetWork& w = cl.work;
  ActiveSet set(g, c, w);
  // Round 0: impacting contacts and those with a warm start; the others start dormant with P = 0.
  // Its clusters are grouped as group_clusters does (the rows are still as built: row =
  // identity), and with the network rule grouped again with the near contacts after them, as
  // two full regroupings would do; then the rows are permuted once into that layout (install).
  // Why: the incremental join of round 0 moved the live third of the rows, and the network
  // rule's join (another third) then ran out of free rows, so most steps permuted all rows again.
  // One pass classifies the rows: live, near (dormant, closing within live_gap: the network
  // rule's candidates, joined below if the rule fires) or dormant. Branch-free: which rows are
  // live follows no pattern, and the mispredicted branches were half of solve_step's own time.
  auto& grouped = w.layout;
  grouped.resize(n);
  w.near.resize(n);
  std::size_t n_live = 0, n_near = 0;
  {
    const double* __restrict gap = c.gap.data();
    const double* __restrict un_pre = c.un_pre.data();
    double* __restrict pn = c.pn.data();
    double* __restrict pt = c.pt.data();
    std::int32_t* __restrict round = c.round.data();
    std::int32_t* __restrict live_rows = grouped.data();
    std::int32_t* __restrict near_rows = w.near.data();
    const double dt = law.dt;
    const bool with_near = live_gap > 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const bool live = starts_live(gap[k], un_pre[k], pn[k], dt, 0.0);
      // Not live, so pn ≤ 0 and starts_live at live_gap is the closing test alone.
      const bool near = !live & with_near & starts_live(gap[k], un_pre[k], pn[k], dt, live_gap);
      // A live row joins round 0 and keeps its impulses; a dormant one keeps its round and starts
      // with P = +0. Without a branch on live (branch_free.hpp).
      round[k] = select(live, 0, round[k]);
      pn[k] = select(live, pn[k], 0.0);
      pt[k] = select(live, pt[k], 0.0);
      live_rows[n_live] = static_cast<std::int32_t>(k);
      near_rows[n_near] = static_cast<std::int32_t>(k);
      n_live += live;
      n_near += near;
    }
  }
  grouped.resize(n_live);
  w.near.resize(n_near);
  std::size_t dormant = n - n_live;
  FirstRound first_round(g.size(), c, w);
  const std::int32_t largest = first_round.live_clusters();
  // A network: the contacts closing within live_gap join the first round (clusters.hpp).
  const bool network = live_gap > 0.0 && largest >= kNetworkContacts && !w.near.empty();
  if (network) {
    for (const std::int32_t k : w.near) c.round[static_cast<std::size_t>(k)] = 0;
    dormant -= w.near.size();
  }
  first_round.finish(network);
  const auto& start = w.group_start;
  set.install(start);  // the solve list: every cluster, in key order
  SolveStats total = solve_ranges(g, c, w.solve_list, law, settings, team, true, w.solve);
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
    set.join(round);
    total.merge(solve_ranges(g, c, w.solve_list, law, settings, team, false, w.solve));
    total.rounds = round;
  }
  // cl spans every contact for the observers: the clusters, and each dormant row on its own.
  set.write_ranges(cl);
  return total;
}

}  // namespace grancorr::sim
