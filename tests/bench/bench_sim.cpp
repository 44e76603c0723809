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
  double pack_s = 0, ms_per_step = 0, cpu_ms_per_step = 0, us_per_grain_step = 0, updates_per_s = 0,
         mean_iterations = 0;
  double mean_rounds = 0;          // active-set rounds per step (sim/src/solve/active_set.hpp, solve_step)
  double sweep_updates_per_s = 0;  // local solves per CPU second of the solve stage alone (1 thread)
  double T = 0, p = 0, tau = 0, mean_force = 0;
  std::int64_t capped = 0, tile = 1;
  double team_share = 0;  // share of the giant-cluster solves done by the whole team (≥ 2 threads)
  // CPU ns per grain-step of each stage of Simulation::step(), on the calling thread (--stages).
  static constexpr int kStages = 6;
  double stage_ns[kStages] = {};
};
constexpr const char* kStageNames[Timing::kStages] = {"free_flight", "detect", "solve", "update", "wrap", "observe"};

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

// split_way: how a giant cluster is solved on ≥ 2 threads (grancorr/support/split_choice.hpp): 1 whole team,
// 0 one thread, −1 measured. The team's measured choice is reported as the share of team solves.
Timing measure(Scene s, std::int64_t warm, std::int64_t steps, std::int64_t max_pack = 10000, int split_way = -1) {
  Timing t;
  auto t0 = std::chrono::steady_clock::now();
  Simulation sim = make_simulation(s, max_pack, t.tile);
  sim.team().split.force(split_way);
  t.pack_s = seconds_since(t0);
  sim.run(warm);
  std::int64_t updates = 0, its = 0;
  double force_sum = 0;
  std::int64_t force_n = 0;
  t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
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
    its += o.solver_iterations;
    t.mean_rounds += static_cast<double>(o.rounds);
    t.T += o.temperature;
    t.p += o.pressure();
    t.tau += o.shear_stress();
    for (std::size_t q = 0; q < sim.contacts().size(); ++q)
      if (sim.contacts().pn[q] > 0) {
        force_sum += sim.contacts().pn[q] / sim.law().dt;
        ++force_n;
      }
  }
  const double wall = seconds_since(t0);
  t.cpu_ms_per_step = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / static_cast<double>(steps);
  const auto n = static_cast<double>(steps);
  t.ms_per_step = 1e3 * wall / n;
  t.us_per_grain_step = 1e6 * wall / (n * static_cast<double>(s.grains));
  // Per CPU second of the whole step (detection, clustering, observers included): a lower bound on
  // the sweep rate itself.
  t.updates_per_s = static_cast<double>(updates) / (t.cpu_ms_per_step * 1e-3 * static_cast<double>(steps));
  // The solve stage alone (clustering, active-set checks and sweeps), on the calling thread:
  // meaningful for 1 thread only.
  t.sweep_updates_per_s = s.threads == 1 ? static_cast<double>(updates) / stage_cpu[2] : 0.0;
  for (int q = 0; q < Timing::kStages; ++q) t.stage_ns[q] = 1e9 * stage_cpu[q] / (n * static_cast<double>(s.grains));
  t.mean_iterations = static_cast<double>(its) / n;
  t.mean_rounds /= n;
  t.T /= n;
  t.p /= n;
  t.tau /= n;
  t.mean_force = force_n ? force_sum / static_cast<double>(force_n) : 0.0;
  t.capped = sim.capped_total();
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
ErrorState parse_state(const std::string& text) {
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
      throw std::invalid_argument("--error-states " + text + ": not NU:E:MU[:ETA] numbers");
    v.push_back(x);
    start = end + 1;
  }
  if (v.size() < 3 || v.size() > 4) throw std::invalid_argument("--error-states " + text + ": give NU:E:MU[:ETA]");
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
}  // namespace

int run(int argc, char** argv) {
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{
      "grancorr simulator benchmarks. Default: a timing table (wall and CPU time per step and per grain-step, "
      "sweeps per step) against N at nu = --nu, e = 0.5, mu = 0. With --errors: run time against error over long "
      "windows for the time step and the solver tolerance, per state of --error-nu or --error-states (T, p, tau, "
      "<F> with block and seed-scatter errors; reference the smallest dt / tightest tolerance, or with "
      "--dt-reference limit the extrapolated dt -> 0 limit). Prints markdown tables and the command line."};
  std::vector<std::int64_t> sizes{1000, 10000};
  std::int64_t steps = 100, warm = 100, max_pack = 10000;
  double nu = 0.8;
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
      ->capture_default_str();
  app.add_option("--steps", steps, "timed steps per timing row")->capture_default_str();
  app.add_option("--warm", warm, "untimed steps before timing")->capture_default_str();
  app.add_option("--nu", nu, "packing fraction of the timing table")->capture_default_str();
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
                 "contact compliance eta of the timing rows (scene.hpp; 0 = rigid, 0.01 for flows near nu = 0.84)")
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
  if (timing) {
    fmt::print("# nu = {}, e = 0.5, mu = 0, shear rate 1\n", nu);
    fmt::print(
        "# wall and CPU time (all threads) per step; the machine may be shared: CPU time is the steadier figure\n");
    fmt::print(
        "# updates/s: local solves per CPU s of the whole step; sweep/s: per CPU s of the solve stage (1 thread)\n");
    fmt::print(
        "# s/strain, cpu_s/strain: wall and CPU seconds per unit strain; split: how the giant cluster is solved\n"
        "# on 2 threads (team share: the share of its solves done by both threads); T, p, tau: means over\n"
        "# the timed steps (a short window: chaotic scatter of several per cent); rounds: active-set rounds\n"
        "# per step\n");
    fmt::print(
        "{:>8} {:>4} {:>3} {:>9} {:>8} {:>9} {:>10} {:>10} {:>12} {:>10} {:>10} {:>8} {:>10} {:>12} {:>8} {:>8} "
        "{:>8} {:>8} {:>6} {:>6} {:>6}\n",
        "N", "tile", "thr", "dt", "tol", "pack_s", "ms/step", "cpu_ms/st", "us/grain-st", "updates/s", "sweep/s",
        "mean_it", "s/strain", "cpu_s/strain", "T", "p", "tau", "capped", "split", "team", "rounds");
  }
  const std::size_t timing_rows = std::max(dts.size(), tols.size());
  std::vector<std::string> stage_rows;
  for (const auto n : timing ? sizes : std::vector<std::int64_t>{}) {
    std::vector<std::pair<int, std::string>> cases{{1, "-"}};
    if (threads)
      for (const auto& w : splits) cases.emplace_back(2, w);
    for (std::size_t r = 0; r < timing_rows; ++r)
      for (const auto& [th, way] : cases) {
        Scene s;
        s.grains = n;
        s.packing_fraction = nu;
        s.solver.tolerance = tols[tols.size() > 1 ? r : 0];
        s.solver.compliance = compliance;
        s.solver.relaxation = relaxation;
        if (!dts.empty()) s.time_step = dts[dts.size() > 1 ? r : 0];
        s.threads = th;
        const Timing t = measure(s, warm, steps, max_pack, th > 1 ? split_ways.at(way) : -1);
        const double dt = *resolved(s).time_step;
        fmt::print(
            "{:>8} {:>4} {:>3} {:>9.3g} {:>8.0e} {:>9.2f} {:>10.3f} {:>10.3f} {:>12.3f} {:>10.3g} {:>10.3g} "
            "{:>8.1f} {:>10.2f} {:>12.2f} {:>8.3f} {:>8.1f} {:>8.2f} {:>8} {:>6} {:>6.2f} {:>6.2f}\n",
            n, t.tile, th, dt, s.solver.tolerance, t.pack_s, t.ms_per_step, t.cpu_ms_per_step, t.us_per_grain_step,
            t.updates_per_s, t.sweep_updates_per_s, t.mean_iterations, t.ms_per_step * 1e-3 / dt,
            t.cpu_ms_per_step * 1e-3 / dt, t.T, t.p, t.tau, t.capped, way, t.team_share, t.mean_rounds);
        std::fflush(stdout);  // long runs: each row as soon as it is measured
        std::string row = fmt::format("{:>8} {:>3} {:>6} {:>9.3g} {:>8.0e}", n, th, way, dt, s.solver.tolerance);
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
    fmt::print("{:>8} {:>3} {:>6} {:>9} {:>8}", "N", "thr", "split", "dt", "tol");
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
