// Simulator benchmarks: time per step and per grain-step against N at ν = 0.8, contact
// updates per second in the Gauss–Seidel sweeps, the 2-thread speed-up, and (--errors) run time
// against error for the solver tolerance and the time step over long windows, per state (ν, e, μ, η)
// of the state diagram, against the smallest dt or the extrapolated dt → 0 limit. Prints tables and
// the command that made them.
// Sizes above --max-pack grains are built by tiling a packed state of N/k² grains k × k times
// (the periodic packing tiles exactly at the same ν; fresh Maxwellian velocities per grain break
// the copies' symmetry during the warm-up): packing 10⁵ grains directly takes longer than the
// benchmark itself, and the packing is not what is measured.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <unistd.h>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "grancorr/sim/stepper.hpp"
#include "grancorr/support/block_statistics.hpp"
#include "grancorr/support/progress_line.hpp"

using namespace grancorr::sim;
using grancorr::support::block_mean;
using grancorr::support::MeanWithError;
using grancorr::support::pooled_mean;
using grancorr::support::scatter_error;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double thread_cpu_seconds() { return grancorr::bench::cpu_seconds(CLOCK_THREAD_CPUTIME_ID); }

struct Timing {
  double pack_s = 0, cpu_s = 0, wall_s = 0, us_per_grain_step = 0, updates_per_s = 0;
  double mean_sweeps = 0;          // per step: the step's largest sweep count, mean over the window
  std::int64_t max_sweeps = 0;     // its largest value in the window
  double mean_rounds = 0;          // active-set rounds per step (sim/src/solve/active_set.hpp, solve_step)
  double sweep_updates_per_s = 0;  // local solves per CPU second of the solve stage alone (1 thread)
  MeanWithError T, p;              // block means of the timed window
  double tau = 0;
  std::int64_t capped = 0, tile = 1, steps = 0;
  double team_share = 0;  // share of the giant-cluster solves done by the whole team (≥ 2 threads)
  // The warm-up (see WarmupRule): its strain, whether p reached a plateau, and p of its last two windows.
  double warm_strain = 0;
  bool steady = false;
  MeanWithError p_before, p_last;
  // CPU ns per grain-step of each stage of Simulation::step(), on the calling thread (--stages).
  static constexpr int kStages = 6;
  double stage_ns[kStages] = {};
};
constexpr const char* kStageNames[Timing::kStages] = {"free_flight", "detect", "solve", "update", "wrap", "observe"};

// How the timing rows warm up to the steady state before they are timed. A fresh packing starts
// cold and its pressure rises over a strain of order 1 (the 10⁵-grain row of 2026-12-20 timed a state
// 40 steps old: p = 59 against ≈ 90 at steady state), and the sweep count grows with the force
// network, so timing a young state flatters the solver. Rule: run min_strain, then windows of
// `window` strain each; stop when the mean p of the last two windows agree within z combined
// standard errors (block errors, `blocks` per window), else add a window, up to max_strain (then the
// row is marked not steady).
struct WarmupRule {
  double min_strain = 0.5, window = 0.5, max_strain = 10.0;
  std::int64_t min_steps = 0;  // --warm: at least this many steps as well
  std::size_t blocks = 5;
  double z = 2.0;
};

// The initial state of scene s: packed directly when N ≤ max_pack, else tiled k × k from a packing
// of N/k² grains (k the smallest integer with k² | N and N/k² ≤ max_pack).
Simulation make_simulation(const Scene& s, std::int64_t max_pack, std::int64_t& tile) {
  tile = 1;
  while (s.grains / (tile * tile) > max_pack || s.grains % (tile * tile) != 0) {
    ++tile;
    if (tile * tile > s.grains) throw std::invalid_argument("cannot tile " + std::to_string(s.grains) + " grains");
  }
  if (tile == 1) return Simulation(s);
  Scene s0 = s;
  s0.grains = s.grains / (tile * tile);
  const Simulation base(s0);
  const Grains& g0 = base.grains();
  const double L0 = base.box().Lx;
  const auto n0 = g0.size();
  std::vector<double> diameter;
  for (std::int64_t t = 0; t < tile * tile; ++t)
    for (std::size_t a = 0; a < n0; ++a) diameter.push_back(2.0 * g0.radius[a]);
  Grains g;
  g.resize_from_diameters(diameter);
  const double L = L0 * static_cast<double>(tile);
  const double T0 = *base.scene().initial_temperature;
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> maxwell(0.0, std::sqrt(T0));
  double px = 0, py = 0, m = 0;
  std::size_t q = 0;
  for (std::int64_t ty = 0; ty < tile; ++ty)
    for (std::int64_t tx = 0; tx < tile; ++tx)
      for (std::size_t a = 0; a < n0; ++a, ++q) {
        g.x[q] = g0.x[a] + L0 * (static_cast<double>(tx) + 0.5) - 0.5 * L;
        g.y[q] = g0.y[a] + L0 * (static_cast<double>(ty) + 0.5) - 0.5 * L;
        g.cx[q] = maxwell(rng);
        g.cy[q] = maxwell(rng);
        px += g.mass[q] * g.cx[q];
        py += g.mass[q] * g.cy[q];
        m += g.mass[q];
      }
  for (std::size_t a = 0; a < g.size(); ++a) {
    g.cx[a] -= px / m;
    g.cy[a] -= py / m;
  }
  return Simulation(s, std::move(g), grancorr::formats::LeesEdwardsBox{L, L, 0.0});
}

std::int64_t steps_for_strain(const Simulation& sim, double strain) {
  return std::max<std::int64_t>(1, std::llround(strain / (sim.scene().shear_rate * sim.law().dt)));
}

// p of each of `steps` steps (observables on every step: warm-up only, not timed).
std::vector<double> pressure_series(Simulation& sim, std::int64_t steps) {
  std::vector<double> p(static_cast<std::size_t>(steps));
  for (auto& x : p) {
    sim.step();
    x = sim.observables().pressure();
  }
  return p;
}

void warm_up(Simulation& sim, const WarmupRule& rule, Timing& t) {
  const std::int64_t first = std::max(rule.min_steps, steps_for_strain(sim, rule.min_strain));
  const std::int64_t window =
      std::max<std::int64_t>(static_cast<std::int64_t>(rule.blocks), steps_for_strain(sim, rule.window));
  const std::int64_t most = std::max(first + 2 * window, steps_for_strain(sim, rule.max_strain));
  sim.run(first);
  std::int64_t done = first;
  t.p_before = block_mean(pressure_series(sim, window), rule.blocks);
  t.p_last = block_mean(pressure_series(sim, window), rule.blocks);
  done += 2 * window;
  for (;;) {
    t.steady = std::abs(t.p_last.mean - t.p_before.mean) <= rule.z * std::hypot(t.p_last.error, t.p_before.error);
    if (t.steady || done + window > most) break;
    t.p_before = t.p_last;
    t.p_last = block_mean(pressure_series(sim, window), rule.blocks);
    done += window;
  }
  t.warm_strain = static_cast<double>(done) * sim.scene().shear_rate * sim.law().dt;
}

// One timing row: pack (or tile), warm up by `rule`, then time `steps` steps (0: `strain` of strain).
// split_way: how a giant cluster is solved on ≥ 2 threads (grancorr/support/split_choice.hpp): 1 whole team,
// 0 one thread, −1 measured. The team's measured choice is reported as the share of team solves.
// The CPU time is that of the process (all threads) over the five stages a step of a run does
// (Simulation::step()); the observables, computed here on every step for p, T and the sweep counts,
// are left out (a run computes them for recorded steps only): their stage is in --stages.
Timing measure(Scene s, const WarmupRule& rule, double strain, std::int64_t steps, std::int64_t max_pack = 10000,
               int split_way = -1, std::size_t blocks = 5) {
  Timing t;
  auto t0 = std::chrono::steady_clock::now();
  Simulation sim = make_simulation(s, max_pack, t.tile);
  sim.team().split.force(split_way);
  t.pack_s = seconds_since(t0);
  warm_up(sim, rule, t);
  if (steps <= 0) steps = steps_for_strain(sim, strain);
  steps = std::max<std::int64_t>(steps, static_cast<std::int64_t>(blocks));
  t.steps = steps;
  std::int64_t updates = 0;
  double sweeps = 0;
  std::vector<double> T(static_cast<std::size_t>(steps)), p(static_cast<std::size_t>(steps));
  const std::int64_t capped0 = sim.capped_total();
  t0 = std::chrono::steady_clock::now();
  const double c0 = grancorr::bench::cpu_seconds();
  double stage_cpu[Timing::kStages] = {};
  for (std::int64_t k = 0; k < steps; ++k) {
    // The stages of Simulation::step(), each timed on its own (thread CPU clock, ~0.1 µs a read
    // against ≥ 10 µs a stage at 1000 grains).
    double c_prev = thread_cpu_seconds();
    const auto stage = [&](int q, auto&& run_stage) {
      run_stage();
      const double c_now = thread_cpu_seconds();
      stage_cpu[q] += c_now - c_prev;
      c_prev = c_now;
    };
    stage(0, [&] { sim.free_flight(); });
    stage(1, [&] { sim.detect(); });
    stage(2, [&] { sim.solve(); });
    stage(3, [&] { sim.update(); });
    stage(4, [&] { sim.wrap(); });
    stage(5, [&] { sim.observe(); });
    const auto& o = sim.observables();
    updates += o.contact_updates;
    sweeps += static_cast<double>(o.solver_iterations);
    t.max_sweeps = std::max(t.max_sweeps, o.solver_iterations);
    t.mean_rounds += static_cast<double>(o.rounds);
    T[static_cast<std::size_t>(k)] = o.temperature;
    p[static_cast<std::size_t>(k)] = o.pressure();
    t.tau += o.shear_stress();
  }
  const double wall = seconds_since(t0);
  const auto n = static_cast<double>(steps);
  // The observe stage runs on the calling thread only: its thread CPU is what to take off.
  t.cpu_s = grancorr::bench::cpu_seconds() - c0 - stage_cpu[5];
  t.wall_s = wall;
  t.us_per_grain_step = 1e6 * t.cpu_s / (n * static_cast<double>(s.grains));
  // Per CPU second of the whole step (detection, clustering included): a lower bound on the sweep rate itself.
  t.updates_per_s = static_cast<double>(updates) / t.cpu_s;
  // The solve stage alone (clustering, active-set checks and sweeps), on the calling thread:
  // meaningful for 1 thread only.
  t.sweep_updates_per_s = s.threads == 1 ? static_cast<double>(updates) / stage_cpu[2] : 0.0;
  for (int q = 0; q < Timing::kStages; ++q) t.stage_ns[q] = 1e9 * stage_cpu[q] / (n * static_cast<double>(s.grains));
  t.mean_sweeps = sweeps / n;
  t.mean_rounds /= n;
  t.T = block_mean(T, blocks);
  t.p = block_mean(p, blocks);
  t.tau /= n;
  t.capped = sim.capped_total() - capped0;
  const auto& sp = sim.team().split;
  const auto total = sp.samples(true) + sp.samples(false);
  t.team_share = total > 0 ? static_cast<double>(sp.samples(true)) / static_cast<double>(total) : 0.0;
  return t;
}

// --errors: run time against error over long windows (docs/references.md#speed-anchors: "choose dt by
// accuracy, not stability"). Per case: the packing of the case's seed at ν (the same packing for
// every case of a ν and seed), a warm-up strain, then a window in which T, p, τ and ⟨F⟩ are
// averaged with block errors (support/block_statistics.hpp); several seeds are pooled with equal weights.
struct ErrorCase {
  double dt_factor = 1.0;  // dt = dt_factor × dt0, dt0 the scene's default time step
  double tol = 1e-4;
};

struct WindowSettings {
  std::int64_t grains = 1000;
  double warmup = 3.0, window = 10.0;  // strains
  std::int64_t seeds = 1;
  std::uint64_t first_seed = 1;
  std::size_t blocks = 10;  // per seed and window: 1 strain each by default
  std::int64_t max_pack = 10000;
  std::optional<double> halfwidth;  // Δ of the grain sizes in units of σ; unset: the scene's default
  // Strain run once per seed at the default dt and tol 10⁻⁴ before the cases, whose initial state
  // it then is: a dilute gas heats from T0 = (γ̇σ)²/10 over many strains, and each case's own
  // warm-up then only has to relax the O(dt) difference.
  double pre_warmup = 0.0;
};

// One state of the state diagram for --errors: ν, e, μ and the contact compliance η.
struct ErrorState {
  double nu = 0.8, e = 0.5, mu = 0.0, eta = 0.0;
};

// "NU:E:MU[:ETA]" → ErrorState; throws std::invalid_argument naming the text.
ErrorState parse_state(const std::string& text, const std::string& option = "--error-states") {
  std::vector<double> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(':', start), text.size());
    const std::string part = text.substr(start, end - start);
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size())
      throw std::invalid_argument(option + " " + text + ": not NU:E:MU[:ETA] numbers");
    v.push_back(x);
    start = end + 1;
  }
  if (v.size() < 3 || v.size() > 4) throw std::invalid_argument(option + " " + text + ": give NU:E:MU[:ETA]");
  return {v[0], v[1], v[2], v.size() == 4 ? v[3] : 0.0};
}

// An observable of one case over the seeds: the seeds' block means and their pooled mean. Its error
// is the larger of the pooled block error and, with ≥ 2 seeds, the error from the scatter of the
// seeds' means: at N = 1000 the block errors of one window were found ~1.2× (p) to ~2× (T) too
// small (fluctuations slower than a block; docs/physics.md), the scatter catches them.
struct Pooled {
  std::vector<MeanWithError> seeds;
  MeanWithError all;
  double block_error = 0.0;
};

Pooled pool(std::vector<MeanWithError> seeds) {
  Pooled o;
  o.all = pooled_mean(seeds);
  o.block_error = o.all.error;
  const double scatter = scatter_error(seeds);
  if (std::isfinite(scatter)) o.all.error = std::max(o.all.error, scatter);
  o.seeds = std::move(seeds);
  return o;
}

struct WindowFigures {
  Pooled T, p, tau, F;
  double p_error_long_blocks = 0.0;  // error of p from blocks twice as long: ≈ 1× the error if blocks suffice
  double p_error_seeds = 0.0;        // error of p from the scatter of the seeds' means (NaN for one seed)
  double cpu_per_strain = 0.0, mean_sweeps = 0.0, max_overlap = 0.0;  // overlap in units of σ
  std::int64_t capped = 0, tile = 1;
  double dt = 0.0;
};

struct InitialState {
  Grains grains;
  grancorr::formats::LeesEdwardsBox box;
};

WindowFigures measure_window(const Scene& base, const ErrorCase& c, const WindowSettings& w,
                             const std::vector<InitialState>& initial) {
  WindowFigures f;
  std::vector<MeanWithError> T, p, tau, F, p_long;
  double cpu = 0.0, sweeps = 0.0, window_steps = 0.0;
  for (std::size_t k = 0; k < initial.size(); ++k) {
    Scene s = base;
    s.seed = w.first_seed + k;
    s.solver.tolerance = c.tol;
    s.time_step = c.dt_factor * default_time_step(s);
    f.dt = *s.time_step;
    Simulation sim(s, initial[k].grains, initial[k].box);
    sim.run(std::llround(w.warmup / (s.shear_rate * f.dt)));
    const auto steps = static_cast<std::size_t>(std::llround(w.window / (s.shear_rate * f.dt)));
    std::vector<double> sT(steps), sp(steps), stau(steps), sF(steps);
    const std::clock_t c0 = std::clock();
    for (std::size_t q = 0; q < steps; ++q) {
      sim.step();
      const auto& o = sim.observables();
      sT[q] = o.temperature;
      sp[q] = o.pressure();
      stau[q] = o.shear_stress();
      // ⟨F⟩ of the step: mean F_n = P_n/dt over the contacts that carry force.
      double fs = 0.0;
      std::size_t fn = 0;
      for (const double pn : sim.contacts().pn)
        if (pn > 0) {
          fs += pn / f.dt;
          ++fn;
        }
      sF[q] = fn ? fs / static_cast<double>(fn) : 0.0;
      sweeps += static_cast<double>(o.solver_iterations);
      f.capped += o.capped_clusters;
      f.max_overlap = std::max(f.max_overlap, o.max_overlap / s.diameter_mean);
    }
    cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    window_steps += static_cast<double>(steps);
    T.push_back(block_mean(sT, w.blocks));
    p.push_back(block_mean(sp, w.blocks));
    tau.push_back(block_mean(stau, w.blocks));
    F.push_back(block_mean(sF, w.blocks));
    p_long.push_back(block_mean(sp, std::max<std::size_t>(2, w.blocks / 2)));
  }
  f.p_error_long_blocks = pooled_mean(p_long).error;
  f.p_error_seeds = scatter_error(p);
  f.T = pool(std::move(T));
  f.p = pool(std::move(p));
  f.tau = pool(std::move(tau));
  f.F = pool(std::move(F));
  f.cpu_per_strain = cpu / (w.window * static_cast<double>(initial.size()));
  f.mean_sweeps = sweeps / window_steps;
  return f;
}

// "d ± e" in per cent: d = (x − ref)/ref; e the larger of the combined block error
// √(e_x² + e_ref²)/|ref| (the windows of two cases are independent: trajectories from one packing
// decorrelate within the warm-up, chaos) and, with ≥ 2 seeds, the error of d from the scatter of
// the per-seed differences (paired: the seed's packing is common to both). '*' when |d| > 2e.
std::string relative_difference(const Pooled& x, const Pooled& ref) {
  const double r = ref.all.mean;
  const double d = 100.0 * (x.all.mean - r) / r;
  double e = 100.0 * std::hypot(x.block_error, ref.block_error) / std::abs(r);
  std::vector<MeanWithError> paired;
  for (std::size_t k = 0; k < x.seeds.size(); ++k)
    paired.push_back({100.0 * (x.seeds[k].mean - ref.seeds[k].mean) / r, 0.0, 0});
  const double scatter = scatter_error(paired);
  if (std::isfinite(scatter)) e = std::max(e, scatter);
  return fmt::format("{:+.2f} ± {:.2f}{}", d, e, std::abs(d) > 2.0 * e ? "*" : "");
}

std::string with_error(const MeanWithError& m) {
  const double a = std::max(std::abs(m.mean), 1e-300);
  const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(std::max(m.error, 1e-12 * a)))));
  return fmt::format("{:.{}f} ± {:.{}f}", m.mean, std::min(digits, 6), m.error, std::min(digits, 6));
}

// The dt → 0 limit of one observable from the rows with dt factor ≤ fit_max: a weighted linear fit
// X(dt) = X₀ + b·dt (weights 1/e²; the early-impact error of the law is O(dt), docs/physics.md), two
// rows giving plain Richardson extrapolation. X₀ = Σ c_j X_j is linear in the rows, which are
// independent windows, so every error below is exact propagation: Var X₀ = Σ c_j² e_j² and
// X_i − X₀ = Σ (δ_ij − c_j) X_j. chi2: Σ w (X − fit)² over the fitted rows (dof = rows − 2).
struct Limit {
  MeanWithError x0;
  std::vector<double> c;  // c_j per row (0 for rows outside the fit)
  double chi2 = 0.0;
  int dof = 0;
};

Limit extrapolate(const std::vector<const Pooled*>& rows, const std::vector<double>& dts, double dt_max) {
  Limit L;
  L.c.assign(rows.size(), 0.0);
  double S = 0, Sh = 0, Shh = 0;
  for (std::size_t j = 0; j < rows.size(); ++j)
    if (dts[j] <= dt_max) {
      const double w = 1.0 / (rows[j]->all.error * rows[j]->all.error);
      S += w;
      Sh += w * dts[j];
      Shh += w * dts[j] * dts[j];
      ++L.dof;
    }
  L.dof -= 2;
  const double D = S * Shh - Sh * Sh;
  if (L.dof < 0 || !(D > 0)) throw std::invalid_argument("the dt -> 0 limit needs >= 2 dt factors <= --fit-max-factor");
  double var = 0, b = 0;
  for (std::size_t j = 0; j < rows.size(); ++j)
    if (dts[j] <= dt_max) {
      const double w = 1.0 / (rows[j]->all.error * rows[j]->all.error);
      L.c[j] = w * (Shh - Sh * dts[j]) / D;
      b += w * (S * dts[j] - Sh) / D * rows[j]->all.mean;
      L.x0.mean += L.c[j] * rows[j]->all.mean;
      var += L.c[j] * L.c[j] * rows[j]->all.error * rows[j]->all.error;
    }
  L.x0.error = std::sqrt(var);
  for (std::size_t j = 0; j < rows.size(); ++j)
    if (dts[j] <= dt_max) {
      const double r = (rows[j]->all.mean - L.x0.mean - b * dts[j]) / rows[j]->all.error;
      L.chi2 += r * r;
    }
  return L;
}

// "d ± e" in per cent of row i against the limit (see extrapolate); '*' when |d| > 2e.
std::string against_limit(const std::vector<const Pooled*>& rows, std::size_t i, const Limit& L) {
  double d = 0, var = 0;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const double k = (i == j ? 1.0 : 0.0) - L.c[j];
    d += k * rows[j]->all.mean;
    var += k * k * rows[j]->all.error * rows[j]->all.error;
  }
  const double r = std::abs(L.x0.mean);
  const double e = 100.0 * std::sqrt(var) / r;
  d *= 100.0 / r;
  return fmt::format("{:+.2f} ± {:.2f}{}", d, e, std::abs(d) > 2.0 * e ? "*" : "");
}

// One markdown table: the rows of `cases`, the first being the reference row of the
// relative differences. by_dt: the cases differ in dt, so ⟨F⟩ is not compared (see the note).
// Cases already measured for this state (the dt0 / tol row belongs to both tables): (dt factor, tol) -> figures.
// fit_max > 0 (dt tables only): the reference is instead the dt → 0 limit of the rows with dt factor
// ≤ fit_max, printed as a first row "→ 0" (its χ²/dof in the sweeps column's place is not given:
// see the printed note line), and the table is printed when all rows are measured.
using CaseCache = std::map<std::pair<double, double>, WindowFigures>;

void print_error_table(const Scene& base, const std::vector<ErrorCase>& cases, bool by_dt, const WindowSettings& w,
                       const std::vector<InitialState>& initial, CaseCache& cache, double fit_max = 0.0) {
  const char* head =
      "\n| ν | e | μ | dt | tol | T | ΔT % | p | Δp % | τ | Δτ % | ⟨F⟩ | Δ⟨F⟩ % | CPU s/strain | sweeps/step | capped "
      "| max overlap/σ | e_p(B/2)/e_p | e_p(seeds)/e_p "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const bool limit = fit_max > 0.0 && by_dt;
  if (!limit) fmt::print("{}", head);
  std::fflush(stdout);
  std::vector<WindowFigures> rows;
  grancorr::support::ProgressLine progress(true, std::chrono::milliseconds(0));
  const auto print_row = [&](const WindowFigures& f, double tol, const std::string& dT, const std::string& dp,
                             const std::string& dtau, const std::string& dF) {
    fmt::print(
        "| {} | {} | {} | {:.3g} | {:.0e} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3g} | {:.1f} | {} | {:.1e} | "
        "{:.2f} | {:.2f} |\n",
        base.packing_fraction, base.restitution_normal, base.friction, f.dt, tol, with_error(f.T.all), dT,
        with_error(f.p.all), dp, with_error(f.tau.all), dtau, with_error(f.F.all), dF, f.cpu_per_strain, f.mean_sweeps,
        f.capped, f.max_overlap, f.p_error_long_blocks / f.p.block_error, f.p_error_seeds / f.p.block_error);
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    progress.show(fmt::format("  nu {} e {} mu {} case {}/{} (dt x{}, tol {:.0e}) ...", base.packing_fraction,
                              base.restitution_normal, base.friction, i + 1, cases.size(), cases[i].dt_factor,
                              cases[i].tol));
    const std::pair<double, double> key{cases[i].dt_factor, cases[i].tol};
    if (!cache.count(key)) cache[key] = measure_window(base, cases[i], w, initial);
    rows.push_back(cache[key]);
    if (limit) continue;
    const auto& f = rows.back();
    const auto& r = rows.front();
    const bool ref = i == 0;
    progress.erase();
    print_row(f, cases[i].tol, ref ? "ref" : relative_difference(f.T, r.T), ref ? "ref" : relative_difference(f.p, r.p),
              ref ? "ref" : relative_difference(f.tau, r.tau),
              ref ? "ref" : (by_dt ? "∝ 1/dt" : relative_difference(f.F, r.F)));
    std::fflush(stdout);
  }
  progress.erase();
  if (!limit) return;
  std::vector<double> factors;
  std::vector<const Pooled*> T, p, tau;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    factors.push_back(cases[i].dt_factor);
    T.push_back(&rows[i].T);
    p.push_back(&rows[i].p);
    tau.push_back(&rows[i].tau);
  }
  const Limit LT = extrapolate(T, factors, fit_max), Lp = extrapolate(p, factors, fit_max),
              Ltau = extrapolate(tau, factors, fit_max);
  fmt::print(
      "\n(dt -> 0 limit: linear fit in dt of the rows with dt <= {} dt0; chi2/dof T {:.2f}, p {:.2f}, tau {:.2f}, "
      "dof {})\n",
      fit_max, LT.chi2 / std::max(LT.dof, 1), Lp.chi2 / std::max(Lp.dof, 1), Ltau.chi2 / std::max(Ltau.dof, 1), LT.dof);
  fmt::print("{}", head);
  fmt::print("| {} | {} | {} | → 0 | {:.0e} | {} | limit | {} | limit | {} | limit | | | | | | | | |\n",
             base.packing_fraction, base.restitution_normal, base.friction, cases.front().tol, with_error(LT.x0),
             with_error(Lp.x0), with_error(Ltau.x0));
  for (std::size_t i = 0; i < rows.size(); ++i)
    print_row(rows[i], cases[i].tol, against_limit(T, i, LT), against_limit(p, i, Lp), against_limit(tau, i, Ltau),
              "∝ 1/dt");
  std::fflush(stdout);
}

void print_error_tables(const ErrorState& st, const std::vector<double>& dt_factors,
                        const std::vector<double>& tolerances, double dt_set_tol, const std::vector<ErrorCase>& given,
                        const WindowSettings& w, double fit_max) {
  Scene base;
  base.grains = w.grains;
  base.packing_fraction = st.nu;
  base.restitution_normal = st.e;
  base.friction = st.mu;
  base.solver.compliance = st.eta;
  if (w.halfwidth) base.diameter_halfwidth = *w.halfwidth * base.diameter_mean;
  validate(base);
  std::vector<InitialState> initial;
  for (std::int64_t k = 0; k < w.seeds; ++k) {
    Scene s = base;
    s.seed = w.first_seed + static_cast<std::uint64_t>(k);
    std::int64_t tile = 1;
    Simulation sim = make_simulation(s, w.max_pack, tile);
    if (w.pre_warmup > 0.0) {
      s.solver.tolerance = 1e-4;
      Simulation warm(s, sim.grains(), sim.box());
      warm.run(std::llround(w.pre_warmup / (s.shear_rate * *warm.scene().time_step)));
      initial.push_back({warm.grains(), warm.box()});
    } else {
      initial.push_back({sim.grains(), sim.box()});
    }
  }
  const double dt0 = default_time_step(base);
  CaseCache cache;
  fmt::print(
      "\n## nu = {}, e = {}, mu = {}, compliance {}: N = {}, Delta = {:.3g} sigma, dt0 = {:.3g} (the default), "
      "pre-warm-up strain {} at dt0, warm-up strain {}, window strain {}, {} seed(s) from {} pooled, {} blocks per "
      "window\n",
      st.nu, st.e, st.mu, st.eta, w.grains, base.diameter_halfwidth / base.diameter_mean, dt0, w.pre_warmup, w.warmup,
      w.window, w.seeds, w.first_seed, w.blocks);
  if (!given.empty()) {
    bool by_dt = false;
    for (const auto& c : given) by_dt = by_dt || c.dt_factor != given.front().dt_factor;
    fmt::print("\n### given cases (reference: the first)\n");
    print_error_table(base, given, by_dt, w, initial, cache);
    return;
  }
  if (!dt_factors.empty()) {
    std::vector<ErrorCase> cases;
    std::vector<double> fs = dt_factors;
    std::sort(fs.begin(), fs.end());
    for (const double x : fs) cases.push_back({x, dt_set_tol});
    if (fit_max > 0.0)
      fmt::print("\n### time step at tol {:.0e} (reference: the dt -> 0 limit)\n", dt_set_tol);
    else
      fmt::print("\n### time step at tol {:.0e} (reference: the smallest dt)\n", dt_set_tol);
    print_error_table(base, cases, true, w, initial, cache, fit_max);
  }
  if (!tolerances.empty()) {
    std::vector<ErrorCase> cases;
    std::vector<double> ts = tolerances;
    std::sort(ts.begin(), ts.end());
    for (const double t : ts) cases.push_back({1.0, t});
    fmt::print("\n### solver tolerance at dt0 (reference: the tightest tolerance)\n");
    print_error_table(base, cases, false, w, initial, cache);
  }
}
// "m±e" without spaces (one column of the timing table).
std::string compact(const MeanWithError& m) {
  const std::string s = with_error(m);
  std::string out;
  for (const char c : s)
    if (c != ' ') out += c;
  return out;
}

// --sim-option KEY=VALUE on top of scene s, each as the TOML line "KEY = VALUE" (scene_from_toml:
// the keys of a scene file). A VALUE that does not parse as TOML is retried as a string, so a bare
// word (a solver's name) needs no quotes; then the string attempt's error is the one reported.
Scene with_sim_options(Scene s, const std::vector<std::string>& options) {
  for (const auto& o : options) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == o.size())
      throw std::invalid_argument("--sim-option " + o + ": give KEY=VALUE");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    try {
      s = scene_from_toml(key + " = " + value, s);
    } catch (const std::invalid_argument& raw) {
      const bool not_toml = std::string(raw.what()).find("(line") != std::string::npos;
      if (!not_toml) throw std::invalid_argument("--sim-option " + o + ": " + raw.what());
      try {
        s = scene_from_toml(key + " = \"" + value + "\"", s);
      } catch (const std::invalid_argument& quoted) {
        throw std::invalid_argument("--sim-option " + o + ": " + quoted.what());
      }
    }
  }
  return s;
}
}  // namespace

int run(int argc, char** argv) {
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{
      "grancorr simulator benchmarks. Default: a timing table at steady state against N, one row per size and state "
      "(--states, default nu = --nu, e = 0.5, mu = 0): each row is packed, warmed up until the pressure has reached "
      "its plateau (the rule of --min-warmup-strain, --plateau-window, --max-warmup-strain), then a window of "
      "--timed-strain is timed; it reports the warm-up used, sweeps per step (mean, max), CPU us per grain-step, "
      "CPU s per unit strain, and p, T of the timed window. With --errors: run time against error over long "
      "windows for the time step and the solver tolerance, per state of --error-nu or --error-states (T, p, tau, "
      "<F> with block and seed-scatter errors; reference the smallest dt / tightest tolerance, or with "
      "--dt-reference limit the extrapolated dt -> 0 limit). Prints markdown tables and the command line."};
  std::vector<std::int64_t> sizes{1000, 10000};
  std::int64_t steps = 0, max_pack = 10000;
  double nu = 0.8, timed_strain = 0.5;
  WarmupRule rule;
  std::size_t timed_blocks = 5;
  std::vector<std::string> timing_states, sim_options;
  std::vector<double> tols{1e-4}, dts;
  bool threads = false, errors = false, stages = false;
  std::vector<std::string> splits{"auto"};
  const std::map<std::string, int> split_ways{{"auto", -1}, {"team", 1}, {"alone", 0}};
  std::vector<double> error_nus{0.6, 0.8, 0.83}, dt_factors{0.5, 1, 2, 4, 8}, error_tols{1e-2, 1e-3, 1e-4, 1e-6, 1e-8};
  double dt_set_tol = 1e-4;
  std::vector<std::string> error_tables{"dt", "tol"};
  std::vector<double> error_cases;
  WindowSettings ws;
  app.add_option("--sizes", sizes, "grain counts of the timing table (with --errors: only if given)")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{100000000}));
  app.add_option("--states", timing_states,
                 "states of the timing table NU:E:MU[:ETA] (packing fraction, restitution, friction, contact "
                 "compliance), one row per size and state, e.g. --states 0.8:0.5:0 0.78:0:0.5 [default: --nu, e = 0.5, "
                 "mu = 0, --compliance]");
  app.add_option("--timed-strain", timed_strain, "strain of the timed window of each timing row")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "timed steps per timing row instead of --timed-strain (0: use --timed-strain)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--timed-blocks", timed_blocks,
                 "blocks of the timed window for the standard errors of its p and T (and of each warm-up window)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{2}, std::size_t{1000}));
  app.add_option("--min-warmup-strain", rule.min_strain,
                 "warm-up: strain always run (untimed) before the plateau check starts")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--warm", rule.min_steps, "warm-up: at least this many steps before the plateau check as well")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--plateau-window", rule.window,
                 "warm-up: strain of each of the two successive windows whose mean p are compared; the warm-up "
                 "ends when they agree within --plateau-z combined block errors, else it adds one window")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--plateau-z", rule.z, "warm-up: agreement threshold in combined standard errors")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-warmup-strain", rule.max_strain,
                 "warm-up: give up extending at this strain; the row is then timed and marked 'no' in 'steady'")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--sim-option", sim_options,
                 "KEY=VALUE, repeatable: a scene setting applied to every timing row after the others, KEY as in a "
                 "scene TOML file (docs/physics.md; dotted for tables, e.g. solver.max_iterations=500); a VALUE "
                 "that is not TOML is taken as a string. The way to pass a solver choice once the scene has one");
  app.add_option("--nu", nu, "packing fraction of the timing table (without --states)")->capture_default_str();
  app.add_option("--tolerance", tols,
                 "solver tolerance (relative, the stopping rule of sim/src/solve/stopping_rule.hpp); several values: "
                 "one timing row each, "
                 "paired in order with --dt")
      ->capture_default_str();
  app.add_option(
      "--dt", dts,
      "time step (in 1/shear rate); default: the scene's default dt (1e-3 for 0.5 <= nu <= 0.8, e <= 0.5); several "
      "values: one timing row each, paired in order with --tolerance (a single value serves every row)");
  double compliance = 0.0;
  app.add_option("--compliance", compliance,
                 "contact compliance eta of the timing rows without --states (scene.hpp; 0 = rigid, 0.01 for flows "
                 "near nu = 0.84)")
      ->capture_default_str();
  double relaxation = Scene{}.solver.relaxation;
  app.add_option("--relaxation", relaxation,
                 "over-relaxation omega of the frictionless sweeps of the timing rows (scene.hpp; 1 = plain "
                 "Gauss-Seidel)")
      ->check(CLI::Range(0.0, 2.0).description("in (0, 2)"))
      ->capture_default_str();
  app.add_flag("--threads", threads, "also time 2 threads");
  app.add_flag("--stages", stages,
               "after the timing table, a table of the CPU time per grain-step of each stage of a step (free flight, "
               "detection, solve, update, wrap, observe; on the calling thread)");
  app.add_option("--split", splits,
                 "with --threads: how the giant cluster is solved on 2 threads, one row each: auto (measured "
                 "choice), team (both threads, two bands), alone (one thread, the other takes small clusters)")
      ->check(CLI::IsMember({"auto", "team", "alone"}))
      ->capture_default_str();
  app.add_option("--max-pack", max_pack, "largest N packed directly; larger N are tiled k x k from N/k^2 (both modes)")
      ->capture_default_str();
  app.add_flag("--errors", errors,
               "run time against error tables: per nu of --error-nu a dt table (--dt-factors at --dt-set-tolerance) "
               "and a tolerance table (--error-tolerances at dt0), T, p, tau, <F> averaged over a window with block "
               "errors, relative differences to the smallest dt / tightest tolerance");
  app.add_option("--error-nu", error_nus, "packing fractions of the --errors tables (at e = 0.5, mu = 0)")
      ->capture_default_str();
  std::vector<std::string> error_states;
  app.add_option("--error-states", error_states,
                 "instead of --error-nu: states NU:E:MU[:ETA] (packing fraction, restitution, friction, contact "
                 "compliance), one set of tables each, e.g. --error-states 0.3:0.9:0 0.8:0.5:0 0.76:0:0.5");
  double halfwidth = -1.0;
  app.add_option("--error-halfwidth", halfwidth,
                 "half-width Delta of the uniform grain-size distribution of the --errors cases, in units of sigma "
                 "(0: monodisperse) [default: the scene's 0.26]")
      ->check(CLI::Range(0.0, 0.99));
  std::string dt_reference = "smallest";
  app.add_option("--dt-reference", dt_reference,
                 "reference of the dt table: smallest (the row of the smallest dt) or limit (the dt -> 0 limit of a "
                 "weighted linear fit in dt of the rows with dt <= --fit-max-factor dt0, errors propagated; two "
                 "rows: Richardson extrapolation)")
      ->check(CLI::IsMember({"smallest", "limit"}))
      ->capture_default_str();
  double fit_max = 1.0;
  app.add_option("--fit-max-factor", fit_max, "largest dt factor in the dt -> 0 fit of --dt-reference limit")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--error-grains", ws.grains, "grains N of the --errors cases")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{10000000}));
  app.add_option("--dt-factors", dt_factors, "time steps of the dt table, in units of dt0 (the default dt)")
      ->capture_default_str();
  app.add_option("--error-tables", error_tables, "which --errors tables: dt, tol or both")
      ->check(CLI::IsMember({"dt", "tol"}))
      ->capture_default_str();
  app.add_option("--error-cases", error_cases,
                 "instead of the two tables, one table of the given cases: pairs DT_FACTOR TOL (dt in units of dt0), "
                 "the first pair the reference, e.g. --error-cases 1 1e-4 4 1e-2");
  app.add_option("--dt-set-tolerance", dt_set_tol, "solver tolerance of the dt table")->capture_default_str();
  app.add_option("--error-tolerances", error_tols, "solver tolerances of the tolerance table (at dt0)")
      ->capture_default_str();
  app.add_option("--warmup-strain", ws.warmup, "strain run before each window (unit strain = 1/shear rate)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--pre-warmup-strain", ws.pre_warmup,
                 "strain run once per seed at dt0 (tol 1e-4) before the cases, the cases' common initial state "
                 "(dilute gases heat slowly from T0)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--window-strain", ws.window, "strain of the averaging window")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--first-seed", ws.first_seed, "first seed of the --errors cases")->capture_default_str();
  app.add_option("--seeds", ws.seeds, "seeds per case (first-seed, first-seed + 1, ...), pooled with equal weights")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1000}));
  app.add_option("--blocks", ws.blocks, "blocks per window for the standard errors (block length = window/blocks)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{2}, std::size_t{100000}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help: 0; a bad option: its message, exit code 2
  }
  ws.max_pack = max_pack;
  if (halfwidth >= 0.0) ws.halfwidth = halfwidth;
  if (dts.size() > 1 && tols.size() > 1 && dts.size() != tols.size()) {
    fmt::print(stderr, "--dt has {} values and --tolerance {}: give one value or as many as the other\n", dts.size(),
               tols.size());
    return 2;
  }

  std::vector<ErrorCase> given;
  if (error_cases.size() % 2 != 0) {
    fmt::print(stderr, "--error-cases: {} values: give pairs DT_FACTOR TOL\n", error_cases.size());
    return 2;
  }
  for (std::size_t i = 0; i < error_cases.size(); i += 2) {
    if (!(error_cases[i] > 0.0) || !(error_cases[i + 1] > 0.0)) {
      fmt::print(stderr, "--error-cases: {} {}: both must be > 0\n", error_cases[i], error_cases[i + 1]);
      return 2;
    }
    given.push_back({error_cases[i], error_cases[i + 1]});
  }

  fmt::print("# {}\n", cmd);
  const bool timing = !errors || app.count("--sizes") > 0;
  std::vector<ErrorState> row_states;
  for (const auto& t : timing_states) row_states.push_back(parse_state(t, "--states"));
  if (row_states.empty()) row_states.push_back({nu, 0.5, 0.0, compliance});
  if (timing) {
    fmt::print("# shear rate 1; states nu:e:mu:eta;{}\n",
               sim_options.empty() ? std::string(" no --sim-option")
                                   : " --sim-option " + fmt::format("{}", fmt::join(sim_options, " ")));
    fmt::print(
        "# Each row: packed (or tiled), warmed up untimed until p has its plateau: {} strain (at least {} steps), "
        "then\n"
        "# windows of {} strain until the mean p of the last two agree within {} combined block errors ({} blocks\n"
        "# each), at most {} strain; warm = the warm-up strain used, steady = whether p agreed (no: the row times\n"
        "# a state still changing), p_warm = p of the last warm-up window. Then the timed window (timed = its\n"
        "# strain): sw_mean, sw_max: the step's largest sweep count, mean and max over the window;\n"
        "# cpu_us/gr-st, cpu_s/strain: CPU time (all threads) of the steps per grain-step and per unit strain,\n"
        "# the observables computed for this table left out (a run computes them for recorded steps only);\n"
        "# wall_s/str: wall seconds per unit strain (on a shared machine CPU time is the steadier figure);\n"
        "# updates/s: local solves per CPU s of the step, sweep/s: per CPU s of the solve stage (1 thread);\n"
        "# T, p: means of the timed window ± block errors ({} blocks); capped: cluster solves at the sweep cap\n"
        "# in it; split: how the giant cluster is solved on 2 threads (team: share of its solves done by both);\n"
        "# rounds: active-set rounds per step\n",
        rule.min_strain, rule.min_steps, rule.window, rule.z, rule.blocks, rule.max_strain, timed_blocks);
    fmt::print(
        "{:>8} {:>4} {:>3} {:>16} {:>9} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7} {:>12} {:>12} {:>10} {:>9} "
        "{:>9} {:>16} {:>16} {:>8} {:>8} {:>6} {:>6} {:>6} {:>6}\n",
        "N", "tile", "thr", "nu:e:mu:eta", "dt", "tol", "warm", "steady", "timed", "steps", "pack_s", "sw_mean",
        "sw_max", "cpu_us/gr-st", "cpu_s/strain", "wall_s/str", "updates/s", "sweep/s", "T", "p", "p_warm", "tau",
        "capped", "split", "team", "rounds");
  }
  const std::size_t timing_rows = std::max(dts.size(), tols.size());
  std::vector<std::string> stage_rows;
  for (const auto n : timing ? sizes : std::vector<std::int64_t>{})
    for (const auto& st : row_states) {
      std::vector<std::pair<int, std::string>> cases{{1, "-"}};
      if (threads)
        for (const auto& w : splits) cases.emplace_back(2, w);
      for (std::size_t r = 0; r < timing_rows; ++r)
        for (const auto& [th, way] : cases) {
          Scene s;
          s.grains = n;
          s.packing_fraction = st.nu;
          s.restitution_normal = st.e;
          s.friction = st.mu;
          s.solver.tolerance = tols[tols.size() > 1 ? r : 0];
          s.solver.compliance = st.eta;
          s.solver.relaxation = relaxation;
          if (!dts.empty()) s.time_step = dts[dts.size() > 1 ? r : 0];
          s.threads = th;
          s = with_sim_options(s, sim_options);
          validate(s);
          const Timing t =
              measure(s, rule, timed_strain, steps, max_pack, th > 1 ? split_ways.at(way) : -1, timed_blocks);
          const double dt = *resolved(s).time_step;
          const double strain = static_cast<double>(t.steps) * dt * s.shear_rate;
          const std::string state = fmt::format("{:g}:{:g}:{:g}:{:g}", s.packing_fraction, s.restitution_normal,
                                                s.friction, s.solver.compliance);
          fmt::print(
              "{:>8} {:>4} {:>3} {:>16} {:>9.3g} {:>7.0e} {:>6.2f} {:>6} {:>6.3f} {:>7} {:>7.2f} {:>7.1f} {:>7} "
              "{:>12.3f} {:>12.3f} {:>10.3f} {:>9.3g} {:>9.3g} {:>16} {:>16} {:>8.2f} {:>8.2f} {:>6} {:>6} {:>6.2f} "
              "{:>6.2f}\n",
              s.grains, t.tile, th, state, dt, s.solver.tolerance, t.warm_strain, t.steady ? "yes" : "no", strain,
              t.steps, t.pack_s, t.mean_sweeps, t.max_sweeps, t.us_per_grain_step, t.cpu_s / strain, t.wall_s / strain,
              t.updates_per_s, t.sweep_updates_per_s, compact(t.T), compact(t.p), t.p_last.mean, t.tau, t.capped, way,
              t.team_share, t.mean_rounds);
          std::fflush(stdout);  // long runs: each row as soon as it is measured
          std::string row = fmt::format("{:>8} {:>3} {:>6} {:>16} {:>9.3g} {:>8.0e}", s.grains, th, way, state, dt,
                                        s.solver.tolerance);
          double total = 0.0;
          for (const double ns : t.stage_ns) {
            row += fmt::format(" {:>11.1f}", ns);
            total += ns;
          }
          stage_rows.push_back(row + fmt::format(" {:>11.1f}", total));
        }
    }
  if (stages && !stage_rows.empty()) {
    fmt::print(
        "\n# CPU ns per grain-step of each stage of Simulation::step() (stepper.hpp), on the calling thread\n"
        "# (with 2 threads the other thread's share of the solve is not in these)\n");
    fmt::print("{:>8} {:>3} {:>6} {:>16} {:>9} {:>8}", "N", "thr", "split", "nu:e:mu:eta", "dt", "tol");
    for (const char* name : kStageNames) fmt::print(" {:>11}", name);
    fmt::print(" {:>11}\n", "total");
    for (const auto& row : stage_rows) fmt::print("{}\n", row);
  }
  if (errors) {
    fmt::print(
        "\n# Run time against error (long windows). Per case: the packing of seed k at nu (the same for every\n"
        "# case of a nu), warm-up, then a window; mean ± standard error from {} contiguous blocks per window\n"
        "# (seeds pooled); differences in per cent against the reference row ± their combined error, '*' when\n"
        "# beyond 2 errors; with >= 2 seeds every error is the larger of the block error and the seed-scatter\n"
        "# error (for differences: of the per-seed differences). <F>: per step the mean F_n = P_n/dt of the contacts "
        "that carry force; in the dt\n"
        "# table it is not an error: binary collisions have F = J/dt, so <F> grows as 1/dt by construction\n"
        "# (the pressure is the dt-independent force measure). CPU s per unit strain of the window (1 thread),\n"
        "# sweeps/step: mean of the step's largest sweep count, capped: cluster solves at the sweep cap in the\n"
        "# window, e_p(B/2)/e_p: the error of p from half as many blocks over this one (~1: blocks long enough),\n"
        "# e_p(seeds)/e_p: the error of p from the scatter of the seeds' means over the block error (~1 on\n"
        "# average if the block errors are right; one degree of freedom per seed less one, so noisy)\n",
        ws.blocks);
    const auto wants = [&](const char* t) {
      return std::find(error_tables.begin(), error_tables.end(), t) != error_tables.end();
    };
    std::vector<ErrorState> states;
    for (const auto& t : error_states) states.push_back(parse_state(t));
    if (states.empty())
      for (const double v : error_nus) states.push_back({v, 0.5, 0.0, 0.0});
    for (const auto& st : states)
      print_error_tables(st, wants("dt") ? dt_factors : std::vector<double>{},
                         wants("tol") ? error_tols : std::vector<double>{}, dt_set_tol, given, ws,
                         dt_reference == "limit" ? fit_max : 0.0);
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // e.g. a scene parameter out of range: one line, exit code 2
    std::fflush(stdout);
    fmt::print(stderr, "bench_sim: {}\n", e.what());
    return 2;
  }
}
