#include "solve/nlgs.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "grancorr/support/worker_team.hpp"
#include "solve/impulses.hpp"
#include "solve/nncg.hpp"
#include "solve/packed_cluster.hpp"
#include "solve/stopping_rule.hpp"
#include "solve/sweep_order.hpp"
#include "solve/sweeps.hpp"

namespace grancorr::sim {

// The scratch of a packed or banded solve.
struct SolveScratch::Impl {
  SweepOrder order;
  PackedCluster packed;
  SweepNorms norms[2][kParts];     // per part, of the sweeps of odd/even parity
  std::vector<Residual> res_part;  // per thread
  Momentum momentum;               // SolverMethod::nncg
};

SolveScratch::SolveScratch() noexcept = default;
SolveScratch::~SolveScratch() = default;
SolveScratch::SolveScratch(SolveScratch&&) noexcept = default;
SolveScratch& SolveScratch::operator=(SolveScratch&&) noexcept = default;
SolveScratch::Impl& SolveScratch::impl() {
  if (!impl_) impl_ = std::make_unique<Impl>();
  return *impl_;
}

namespace {
using Scratch = SolveScratch::Impl;

// The largest Jacobi change and predicted overlap over the m contacts, computed in contiguous
// shares by every thread of the team (residual(k0, k1) of rows [k0, k1)) and combined by max
// (exact in any order; std::max(acc, x) from 0 skips a NaN the same way whatever the split).
template <class ResidualRange>
Residual residual_team(Scratch& w, std::size_t m, support::WorkerTeam* team, int t, ResidualRange residual) {
  const int T = team ? team->size() : 1;
  const std::size_t k0 = m * static_cast<std::size_t>(t) / static_cast<std::size_t>(T);
  const std::size_t k1 = m * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
  const Residual mine = residual(k0, k1);
  if (T == 1) return mine;
  w.res_part[static_cast<std::size_t>(t)] = mine;
  team->sync();
  Residual r;
  for (const Residual& p : w.res_part) {
    r.impulse = std::max(r.impulse, p.impulse);
    r.overlap = std::max(r.overlap, p.overlap);
  }
  team->sync();  // res_part may be rewritten by the next call only after everyone has read it
  return r;
}

// The sweeps of one cluster cut into parts (band 0, band 1, seam) to the stopping rule, run by
// every thread t of the team (or by one thread with team == nullptr): band 0 on thread 0, band 1
// on thread 1 (or 0), barrier, the seam on thread 0, barrier. sweep_part(p) sweeps part p and
// returns its norms; residual(k0, k1) is that of rows [k0, k1) of the m; impulse_sums() the sum
// and count of positive normal impulses in a fixed order. The norms are summed per part, then over
// the parts in order, by every thread alike: the same sums, hence the same decisions and the same
// result, for any team size. norms[] alternates between sweeps, so a thread may start sweep k+1
// while another still reads the sums of sweep k (it cannot reach sweep k+2 before that one passes
// a barrier). accelerate_part(p, β) is part p's momentum pass (nncg), run by the same threads
// with the same barriers as the sweep (the passes over the bands touch disjoint grains).
template <class SweepPart, class ResidualRange, class ImpulseSums, class AcceleratePart>
SolveStats iterate_parts(Scratch& w, std::size_t m, const ContactLaw& law, const SolverSettings& settings,
                         support::WorkerTeam* team, int t, SweepPart sweep_part, ResidualRange residual,
                         ImpulseSums impulse_sums, AcceleratePart accelerate_part) {
  const int T = team ? team->size() : 1;
  auto sweep = [&](std::int64_t it) {
    SweepNorms* norms = w.norms[it & 1];
    if (T == 1) {
      for (int p = 0; p < kParts; ++p) norms[p] = sweep_part(p);
    } else {
      if (t < 2) norms[t] = sweep_part(t);
      team->sync();
      if (t == 0) norms[2] = sweep_part(2);
      team->sync();
    }
    // One running sum per part, combined in part order: for a cluster of one part this is the
    // plain running sum over the sweep (0 + x is exact).
    SweepNorms s;
    for (int p = 0; p < kParts; ++p) accumulate(s, norms[p]);
    return s;
  };
  auto accelerate = [&](double beta) {
    if (T == 1) {
      for (int p = 0; p < kParts; ++p) accelerate_part(p, beta);
    } else {
      if (t < 2) accelerate_part(t, beta);
      team->sync();
      if (t == 0) accelerate_part(2, beta);
      team->sync();
    }
  };
  return iterate_to_rule(
      m, law, settings, sweep, [&] { return residual_team(w, m, team, t, residual); }, impulse_sums, accelerate);
}

// Runs iterate(team, t) on every thread of the team (or once without one); returns thread 0's.
template <class Iterate>
SolveStats on_team(Scratch& w, support::WorkerTeam* team, Iterate iterate) {
  if (!team || team->size() == 1) return iterate(nullptr, 0);
  SolveStats st;
  w.res_part.assign(static_cast<std::size_t>(team->size()), Residual{});
  team->run([&](int t) {
    const SolveStats mine = iterate(team, t);
    if (t == 0) st = mine;
  });
  return st;
}

// Σ P_n and the count of P_n > 0 over rows [first, last), in row order.
std::pair<double, std::int64_t> impulse_sums(const Contacts& c, std::size_t first, std::size_t last) {
  double sum_p = 0.0;
  std::int64_t active = 0;
  for (std::size_t k = first; k < last; ++k) {
    sum_p += c.pn[k];
    active += c.pn[k] > 0.0;
  }
  return {sum_p, active};
}

// Frictionless clusters of ≥ kPackedContacts contacts: on the packed copy, in colour order.
SolveStats solve_packed(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                        const SolverSettings& settings, Scratch& w, support::WorkerTeam* team, bool apply_warm) {
  PackedCluster& pk = w.packed;
  pack(pk, w.order, g, c, first, last, law, apply_warm);
  const std::size_t m = pk.pc.size();
  const double dt = law.dt, eta = law.compliance;
  const bool compliant = eta > 0.0;
  if (uses_momentum(settings, law)) momentum_begin_packed(w.momentum, pk.pc.data(), m);
  const SolveStats st = on_team(w, team, [&](support::WorkerTeam* tm, int t) {
    return iterate_parts(
        w, m, law, settings, tm, t,
        [&](int p) {
          const std::size_t k0 = w.order.part_begin[p], k1 = w.order.part_begin[p + 1];
          return compliant ? sweep_packed<true>(pk.pc.data() + k0, k1 - k0, pk.v.data(), pk.im.data(), dt,
                                                settings.relaxation, eta)
                           : sweep_packed<false>(pk.pc.data() + k0, k1 - k0, pk.v.data(), pk.im.data(), dt,
                                                 settings.relaxation, eta);
        },
        [&](std::size_t k0, std::size_t k1) {
          return compliant ? residual_packed<true>(pk.pc.data() + k0, k1 - k0, pk.v.data(), dt, eta)
                           : residual_packed<false>(pk.pc.data() + k0, k1 - k0, pk.v.data(), dt, eta);
        },
        [&] {
          double sum_p = 0.0;
          std::int64_t active = 0;
          for (const auto& q : pk.pc) {
            sum_p += q.pn;
            active += q.pn > 0.0;
          }
          return std::pair{sum_p, active};
        },
        [&](int p, double beta) {
          momentum_packed(w.momentum, pk.pc.data(), w.order.part_begin[p], w.order.part_begin[p + 1], pk.v.data(),
                          pk.im.data(), beta);
        });
  });
  unpack(pk, w.order, g, c, first);
  return st;
}

// Frictional clusters of ≥ kTeamClusterContacts contacts: the same bands and seam (band_order),
// swept in place over the contact rows (no packed copy; within a part, contact order).
SolveStats solve_banded_coulomb(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                                const SolverSettings& settings, Scratch& w, support::WorkerTeam* team) {
  band_order(w.order, g, c, first, last);
  const std::size_t m = last - first;
  const std::int32_t* rows = w.order.order.data();
  auto row = [&](std::size_t r) { return first + static_cast<std::size_t>(rows[r]); };
  if (uses_momentum(settings, law)) momentum_begin_rows(w.momentum, c, m, row);
  return on_team(w, team, [&](support::WorkerTeam* tm, int t) {
    return iterate_parts(
        w, m, law, settings, tm, t,
        [&](int p) {
          const std::size_t k0 = w.order.part_begin[p];
          return sweep_coulomb(
              g, c, w.order.part_begin[p + 1] - k0,
              [&](std::size_t q) { return first + static_cast<std::size_t>(rows[k0 + q]); }, law);
        },
        [&](std::size_t k0, std::size_t k1) { return jacobi_residual(g, c, first + k0, first + k1, law); },
        [&] { return impulse_sums(c, first, last); },
        [&](int p, double beta) {
          momentum_rows(w.momentum, g, c, w.order.part_begin[p], w.order.part_begin[p + 1], row, law.friction, beta);
        });
  });
}

// The others: in row order, in place, on the calling thread.
SolveStats solve_in_place(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                          const SolverSettings& settings, Scratch& w) {
  const bool fric = law.frictional(), compliant = law.compliance > 0.0;
  auto row = [=](std::size_t q) { return first + q; };
  if (uses_momentum(settings, law)) momentum_begin_rows(w.momentum, c, last - first, row);
  return iterate_to_rule(
      last - first, law, settings,
      [&](std::int64_t) {
        return fric ? sweep_coulomb(
                          g, c, last - first, [=](std::size_t q) { return first + q; }, law)
               : compliant ? sweep_normal<true>(g, c, first, last, law, settings.relaxation)
                           : sweep_normal<false>(g, c, first, last, law, settings.relaxation);
      },
      [&] { return jacobi_residual(g, c, first, last, law); }, [&] { return impulse_sums(c, first, last); },
      [&](double beta) { momentum_rows(w.momentum, g, c, 0, last - first, row, law.friction, beta); });
}

}  // namespace

SolveStats solve_cluster(Grains& g, Contacts& c, std::size_t first, std::size_t last, const ContactLaw& law,
                         const SolverSettings& settings, SolveScratch& scratch, support::WorkerTeam* team,
                         bool apply_warm) {
  const bool large = last - first >= kTeamClusterContacts;
  if (!law.frictional() && last - first >= kPackedContacts)
    return solve_packed(g, c, first, last, law, settings, scratch.impl(), large ? team : nullptr, apply_warm);
  if (apply_warm) apply_impulses(g, c, first, last, law.frictional());
  if (law.frictional() && large) return solve_banded_coulomb(g, c, first, last, law, settings, scratch.impl(), team);
  return solve_in_place(g, c, first, last, law, settings, scratch.impl());
}

}  // namespace grancorr::sim
