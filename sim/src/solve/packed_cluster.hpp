#pragma once
// The packed copy of a frictionless cluster: one contiguous record per contact (grain slots,
// normal, 1/W_nn, target and gap with the affine part γ̇ d_y n_x of u_n folded in, impulse: 56
// bytes; a separate bias field cost ~5 % at 10⁴ grains) and the cluster's grain velocities
// gathered into one interleaved array, so a sweep streams one array and touches one cache line
// per grain instead of two. The arithmetic of a sweep on it is the same local solve.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "solve/sweep_order.hpp"

namespace grancorr::sim {

struct PackedContact {
  std::int32_t a, b;
  double nx, ny, inv_w, target, pn, gap;  // 56 bytes
  // target is τ_n − b and gap is g + dt b, with b = γ̇ d_y n_x the affine part of u_n, so that a
  // sweep compares them with u_n − b = (c_j − c_i)·n, from the velocities alone. With compliance
  // (ContactLaw::compliance > 0), target holds τ_imp − b and gap holds τ_gap − b (τ_gap = −g/dt).
};

struct PackedCluster {
  std::vector<PackedContact> pc;       // in sweep order: pc[r] is the contact first + order.order[r]
  std::vector<double> v, im;           // local grain l: velocity (v[2l], v[2l+1]), inverse mass
  std::vector<std::int32_t> global;    // local grain l is grain global[l]
  std::vector<std::int32_t> local_of;  // per grain: its local number during a solve, −1 between solves
  std::vector<std::int32_t> la, lb;    // in band order, each contact's local grains
};

// Gathers contacts [first, last) into p in the order of o (band_order, then colour_parts; o.order
// becomes the records' order). Local grain numbers follow the first touch in part order, so the
// bands' velocities sit in separate ranges of p.v (two threads then rarely write the same cache
// line). With apply_warm, the contacts' impulses are added to the packed velocities.
void pack(PackedCluster& p, SweepOrder& o, const Grains& g, const Contacts& c, std::size_t first, std::size_t last,
          const ContactLaw& law, bool apply_warm);

// Whether the grains of contacts [first, last) have no local number (local_of −1), as between
// solves: pack numbers a grain only once per solve through that mark.
[[nodiscard]] bool valid_unnumbered(const PackedCluster& p, const Contacts& c, std::size_t first, std::size_t last);

// Scatters impulses and velocities back and clears the map entries used (local_of stays all −1
// between calls).
void unpack(PackedCluster& p, const SweepOrder& o, Grains& g, Contacts& c, std::size_t first);

}  // namespace grancorr::sim
