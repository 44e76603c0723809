// Simulator benchmarks (issue 3): time per step and per grain-step against N at ν = 0.8, contact
// updates per second in the Gauss–Seidel sweeps, the 2-thread speed-up, and run time against the
// solver tolerance and the time step. Prints tables and the command that made them.
// Sizes above --max-pack grains are built by tiling a packed state of N/k² grains k × k times
// (the periodic packing tiles exactly at the same ν; fresh Maxwellian velocities per grain break
// the copies' symmetry during the warm-up): packing 10⁵ grains directly takes longer than the
// benchmark itself, and the packing is not what is measured.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "grancorr/sim/stepper.hpp"

using namespace grancorr::sim;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double pack_s = 0, ms_per_step = 0, cpu_ms_per_step = 0, us_per_grain_step = 0, updates_per_s = 0, mean_iterations = 0;
  double sweep_updates_per_s = 0;  // local solves per CPU second of the solve stage alone (1 thread)
  double T = 0, p = 0, tau = 0, mean_force = 0;
  std::int64_t capped = 0, tile = 1;
  double team_share = 0;  // share of the giant-cluster solves done by the whole team (≥ 2 threads)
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

// split_way: how a giant cluster is solved on ≥ 2 threads (split_choice.hpp): 1 whole team,
// 0 one thread, −1 measured. The team's measured choice is reported as the share of team solves.
Timing measure(Scene s, std::int64_t warm, std::int64_t steps, std::int64_t max_pack = 10000, int split_way = -1) {
  Timing t;
  auto t0 = std::chrono::steady_clock::now();
  Simulation sim = make_simulation(s, max_pack, t.tile);
  sim.team().split.force(split_way);
  t.pack_s = seconds_since(t0);
  sim.run(warm);
  std::int64_t updates = 0, its = 0;
  double solve_s = 0, force_sum = 0;
  std::int64_t force_n = 0;
  t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  double solve_cpu = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    // The stages of Simulation::step(), with the solve timed on its own.
    sim.free_flight();
    sim.detect();
    const double c_solve = thread_cpu_seconds();
    sim.solve();
    solve_cpu += thread_cpu_seconds() - c_solve;
    sim.update();
    sim.wrap();
    sim.observe();
    const auto& o = sim.observables();
    updates += o.contact_updates;
    its += o.solver_iterations;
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
  (void)solve_s;
  const auto n = static_cast<double>(steps);
  t.ms_per_step = 1e3 * wall / n;
  t.us_per_grain_step = 1e6 * wall / (n * static_cast<double>(s.grains));
  // Per CPU second of the whole step (detection, clustering, observers included): a lower bound on
  // the sweep rate itself.
  t.updates_per_s = static_cast<double>(updates) / (t.cpu_ms_per_step * 1e-3 * static_cast<double>(steps));
  // The solve stage alone (clustering, active-set checks and sweeps), on the calling thread:
  // meaningful for 1 thread only.
  t.sweep_updates_per_s = s.threads == 1 ? static_cast<double>(updates) / solve_cpu : 0.0;
  t.mean_iterations = static_cast<double>(its) / n;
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
}  // namespace

int main(int argc, char** argv) {
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{"grancorr simulator benchmarks"};
  std::vector<std::int64_t> sizes{1000, 10000};
  std::int64_t steps = 100, warm = 100, max_pack = 10000;
  std::vector<double> error_nus{0.6, 0.8, 0.83};
  double nu = 0.8, tol = 1e-4;
  bool threads = false, errors = false;
  std::vector<std::string> splits{"auto"};
  const std::map<std::string, int> split_ways{{"auto", -1}, {"team", 1}, {"alone", 0}};
  app.add_option("--sizes", sizes, "grain counts")->capture_default_str();
  app.add_option("--steps", steps, "timed steps per case")->capture_default_str();
  app.add_option("--warm", warm, "untimed steps before timing")->capture_default_str();
  app.add_option("--nu", nu, "packing fraction")->capture_default_str();
  app.add_option("--tolerance", tol, "solver tolerance")->capture_default_str();
  app.add_flag("--threads", threads, "also time 2 threads");
  app.add_option("--split", splits,
                 "with --threads: how the giant cluster is solved on 2 threads, one row each: auto (measured "
                 "choice), team (both threads, two bands), alone (one thread, the other takes small clusters)")
      ->check(CLI::IsMember({"auto", "team", "alone"}))
      ->capture_default_str();
  app.add_option("--max-pack", max_pack, "largest N packed directly; larger N are tiled k x k from N/k^2")
      ->capture_default_str();
  app.add_flag("--errors", errors, "tolerance / dt against observables (N = 1000, the packing fractions of --error-nu)");
  app.add_option("--error-nu", error_nus, "packing fractions of the --errors table")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  fmt::print("# {}\n", cmd);
  fmt::print("# nu = {}, e = 0.5, mu = 0, shear rate 1, default dt (2e-3), tolerance {}\n", nu, tol);
  fmt::print("# wall and CPU time (all threads) per step; the machine may be shared: CPU time is the steadier figure\n");
  fmt::print("# updates/s: local solves per CPU s of the whole step; sweep/s: per CPU s of the solve stage (1 thread)\n");
  fmt::print("# s/strain, cpu_s/strain: wall and CPU seconds per unit strain; split: how the giant cluster is solved\n"
             "# on 2 threads (team share: the share of its solves done by both threads)\n");
  fmt::print("{:>8} {:>4} {:>3} {:>9} {:>10} {:>10} {:>12} {:>12} {:>10} {:>8} {:>10} {:>12} {:>8} {:>8} {:>6} {:>6}\n",
             "N", "tile", "thr", "pack_s", "ms/step", "cpu_ms/st", "us/grain-st", "updates/s", "sweep/s", "mean_it",
             "s/strain", "cpu_s/strain", "p", "capped", "split", "team");
  for (const auto n : sizes) {
    std::vector<std::pair<int, std::string>> cases{{1, "-"}};
    if (threads)
      for (const auto& w : splits) cases.emplace_back(2, w);
    for (const auto& [th, way] : cases) {
      Scene s;
      s.grains = n;
      s.packing_fraction = nu;
      s.solver.tolerance = tol;
      s.threads = th;
      const Timing t = measure(s, warm, steps, max_pack, th > 1 ? split_ways.at(way) : -1);
      const double dt = *resolved(s).time_step;
      fmt::print(
          "{:>8} {:>4} {:>3} {:>9.2f} {:>10.3f} {:>10.3f} {:>12.3f} {:>12.3g} {:>10.3g} {:>8.1f} {:>10.2f} {:>12.2f} {:>8.1f} "
          "{:>8} {:>6} {:>6.2f}\n",
          n, t.tile, th, t.pack_s, t.ms_per_step, t.cpu_ms_per_step, t.us_per_grain_step, t.updates_per_s,
          t.sweep_updates_per_s, t.mean_iterations, t.ms_per_step * 1e-3 / dt, t.cpu_ms_per_step * 1e-3 / dt, t.p,
          t.capped, way, t.team_share);
      std::fflush(stdout);  // long runs: each row as soon as it is measured
    }
  }
  if (errors) {
    fmt::print("\n# run time and observables against tolerance and dt (N = 1000, same seed, strain 1 after 0.4);\n"
               "# differences include the chaotic divergence of trajectories, not only the tolerance error\n");
    fmt::print("{:>6} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8}\n", "nu", "tol", "dt", "ms/step", "T",
               "p", "tau", "<F>", "mean_it", "capped");
    for (const double v : error_nus) {
      for (const double tl : {1e-2, 1e-4, 1e-6, 1e-8}) {
        for (const double dtf : {1.0, 0.5}) {
          if (dtf != 1.0 && tl != 1e-6) continue;
          Scene s;
          s.grains = 1000;
          s.packing_fraction = v;
          s.solver.tolerance = tl;
          s.time_step = 2e-3 * dtf;
          const auto st = static_cast<std::int64_t>(1.0 / *s.time_step);
          const Timing t = measure(s, st * 2 / 5, st);
          fmt::print("{:>6} {:>8.0e} {:>8.0e} {:>10.3f} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>8.1f} {:>8}\n", v, tl,
                     *s.time_step, t.ms_per_step, t.T, t.p, t.tau, t.mean_force, t.mean_iterations, t.capped);
          std::fflush(stdout);
        }
      }
    }
  }
}
