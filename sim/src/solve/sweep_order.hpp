#pragma once
// The order in which a cluster's contacts are swept (cf. Box2D's constraint_graph.c: colours of
// constraints that share no body).
//
// Large clusters (≥ kTeamClusterContacts contacts) are cut at a height y_s into two bands of
// about equal contact counts; a grain belongs to the band of its y. A sweep is then: the contacts
// inside band 0, those inside band 1, the seam contacts (one grain in each band, including those
// across the periodic y boundary). The two bands share no grain, so their sweeps commute: two
// threads sweep them at once and the result is that of one thread sweeping band 0 then band 1;
// the seam (a few % of the contacts) is swept by one thread after a barrier. Two barriers per
// sweep: a split of every colour over the threads needed one per colour (~8 per sweep) and,
// measured, lost badly on a loaded machine where each barrier may wait for a descheduled
// partner. Smaller clusters are one range (part 2). Within each part, contacts are grouped by a
// greedy edge colouring (no two contacts of a colour share a grain), each colour in contact
// order: still sequential Gauss–Seidel, but consecutive solves rarely touch the same grain, so
// one does not wait for the previous one's velocity store (latency-bound otherwise).
// Deterministic: depends only on the cluster's contacts and positions, not on the thread count.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

// Clusters of at least this many contacts are cut into two bands of grains and a seam; with a
// team, two threads sweep the bands at once, then one the seam, with a barrier between
// (measured: docs/physics.md, "Two threads"). Smaller ones: one thread each.
inline constexpr std::size_t kTeamClusterContacts = 1024;

// The parts of a sweep: band 0, band 1, seam.
inline constexpr int kParts = 3;

struct SweepOrder {
  std::vector<std::int32_t> order;          // sweep row r is the cluster's contact order[r]
  std::vector<std::int32_t> part_of;        // the part of row r (band order: runs of 0, 1, 2)
  std::size_t part_begin[kParts + 1] = {};  // part p holds rows [part_begin[p], part_begin[p+1])
  std::vector<std::int32_t> colour, dest;   // colour_parts: each row's colour and its place
  // Working memory of band_order and colour_parts (nothing carried from call to call).
  std::vector<double> yi;  // grain i's height per contact
  std::vector<std::int32_t> count, tmp;
  std::vector<std::uint64_t> used;  // per local grain: colours of its contacts so far
};

// Orders the cluster's contacts [first, last) by part (band 0, band 1, seam), stable: order[r] is
// row r's index in the cluster, part_of[r] its part, and part_begin the parts' bounds.
void band_order(SweepOrder& w, const Grains& g, const Contacts& c, std::size_t first, std::size_t last);

// Greedy edge colouring of each part's rows (in band order, la[r], lb[r] the local grain numbers
// < n_grains of row r's contact) and their stable grouping by colour within the part: dest[r] is
// row r's place.
void colour_parts(SweepOrder& w, const std::int32_t* la, const std::int32_t* lb, std::size_t n_grains);

}  // namespace grancorr::sim
