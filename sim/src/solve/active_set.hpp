#pragma once
// The active-set rounds of solve_step (solve/solve_step.hpp) without regrouping every contact
// each round.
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
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "solve/clusters.hpp"
#include "solve/contact_rows.hpp"
#include "solve/union_find.hpp"

namespace grancorr::sim {

// Working memory of the active-set rounds, kept across rounds and steps so that a round
// allocates nothing once the sizes have been reached.
struct ActiveSetWork {
  struct Range {
    std::int32_t first, last;  // rows [first, last) of the contacts
    std::int32_t key;          // rank of the cluster in the order of a full regrouping (above)
    std::int32_t lo, hi;       // its rooms: rows [lo, first) and [last, hi) hold dormant contacts only
  };
  std::vector<Range> range;                    // clusters of the step so far; merged ones get last = first
  std::vector<std::int32_t> cluster_of_grain;  // live cluster holding a grain, −1: none
  std::vector<std::int32_t> parent;            // union–find: grains, then one node per cluster
  std::vector<std::int32_t> comp_of_root;
  std::vector<std::int32_t> id_of_row, row_of_id;      // contact identity = its row as built
  std::vector<std::int32_t> joined;                    // the round's joining contacts (identities, ascending)
  std::vector<std::int32_t> layout;                    // the rows of the new clusters, in key order
  std::vector<std::int32_t> touched, nodes, dst, src;  // one round's lists
  std::vector<std::int32_t> comp_root, comp_key, comp_size, comp_order, comp_offset, comp_fill, comp_lo, comp_hi,
      comp_cluster;
  std::vector<std::int32_t> comp_stay, comp_stay_pre, comp_stay_first, comp_stay_size;  // the constituent kept in place
  std::vector<std::int32_t> row_mark, row_dst_mark, cluster_mark;
  std::int32_t stamp_base = 0;  // the marks of earlier steps are below it (so they need no clearing)
  std::vector<std::pair<std::int32_t, std::int32_t>> solve_list;  // the clusters to solve, [first, last)
  RowScratch rows;
  bool always_regroup = false;  // tests: take the full-regrouping path every round (same result)
};

// Clusters of at least this many contacts get rooms.
inline constexpr std::int32_t kRoomRows = 16;

class ActiveSet {
 public:
  using Range = ActiveSetWork::Range;

  // Starts a step's rounds on the contacts c as built (row = identity).
  ActiveSet(const Grains& g, Contacts& c, ActiveSetWork& w);

  // Joins the contacts w_.joined (identities, ascending; their round already set): merges them with the clusters they
  // touch, moves the rows, and leaves the new clusters in w_.solve_list, in key order.
  void join(std::int32_t round);

  // The step's first clusters at once, from a grouping of the live contacts (identities =
  // rows, nothing moved yet): cluster q holds w_.layout[start[q], start[q+1]) and has key q.
  // When at least half the rows are live (a network), laid out by one permutation of all rows
  // (regroup_all: rooms, the largest last); else written into the free rows as a round writes
  // new clusters (place), which moves only the live rows and the dormant ones they displace.
  void install(const std::vector<std::int32_t>& start);

  // cl.start: the clusters in row order, each dormant row a range of its own.
  void write_ranges(Clusters& cl) const;

  // Whether the layout is consistent (checked after install and each join in debug and sanitize
  // builds): id_of_row and row_of_id inverse permutations; every live cluster a range of live
  // rows whose grains name it (cluster_of_grain), its rooms and the free rows dormant, no two
  // of them overlapping; every mark below stamp_base and comp_of_root all −1 (the marks of
  // earlier rounds and steps can never equal a new stamp).
  [[nodiscard]] bool valid() const;

 private:
  static std::size_t u(std::int32_t k) { return static_cast<std::size_t>(k); }
  std::int32_t grain_node(std::int32_t grain) const {
    const std::int32_t q = w_.cluster_of_grain[u(grain)];
    return q < 0 ? grain : cluster_node(q);
  }
  std::int32_t cluster_node(std::int32_t q) const { return static_cast<std::int32_t>(G_) + q; }
  std::int32_t find(std::int32_t a) { return find_root(w_.parent, a); }
  std::int32_t comp_of_row(std::int32_t row) { return w_.comp_of_root[u(find(grain_node(c_.i[u(row)])))]; }

  // The components of the round (comp_root, in the order of their first joined contact), their
  // keys and sizes, the constituent that stays in place (comp_stay), and w_.layout: the rows of
  // the new clusters in key order, each cluster its constituents' rows in key order, then its
  // joined contacts by identity; the staying constituent's rows are not listed (regroup_all lists
  // them if it runs).
  void find_components(std::int32_t stamp);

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
  void place(std::int32_t stamp);

  // All live clusters contiguous from row 0, each large one with its rooms, the dormant rows
  // after them. Their order among the rows does not matter: only the order inside each cluster
  // does, and that is kept.
  void regroup_all();

  // Rows dst[q] ← src[q] in every column and in the identity map.
  void move(const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src);

  // The new clusters (first rows in comp_fill, rooms in comp_lo/comp_hi), in key order: their
  // records, their grains and the solve list. A cluster grown in place keeps its constituent's
  // record, and only its new rows name it to their grains.
  void record_new_clusters();
  void relabel(std::int32_t q, std::int32_t first, std::int32_t last);

  Contacts& c_;
  ActiveSetWork& w_;
  std::size_t G_, n_;
  // Rows [f_, h_) are dormant (the free rows); bottom_ (−1: none) ends at f_, and its back room
  // is the free rows.
  std::int32_t f_ = 0, h_ = 0, bottom_ = -1;
  std::int32_t next_key_ = 0;
  std::int32_t base_ = 0;  // this step's stamps: base_ (install), base_ + round (a round's join)
};

}  // namespace grancorr::sim
