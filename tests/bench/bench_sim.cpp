// Simulator benchmarks (issue 3): time per step and per grain-step against N at ν = 0.8, contact
// updates per second in the Gauss–Seidel sweeps, the 2-thread speed-up, and run time against the
// solver tolerance and the time step. Prints tables and the command that made them.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include "grancorr/sim/stepper.hpp"

using namespace grancorr::sim;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Timing {
  double pack_s = 0, ms_per_step = 0, cpu_ms_per_step = 0, us_per_grain_step = 0, updates_per_s = 0, mean_iterations = 0;
  double T = 0, p = 0, tau = 0, mean_force = 0;
  std::int64_t capped = 0;
};

Timing measure(Scene s, std::int64_t warm, std::int64_t steps) {
  Timing t;
  auto t0 = std::chrono::steady_clock::now();
  Simulation sim(s);
  t.pack_s = seconds_since(t0);
  sim.run(warm);
  std::int64_t updates = 0, its = 0;
  double solve_s = 0, force_sum = 0;
  std::int64_t force_n = 0;
  t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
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
  t.mean_iterations = static_cast<double>(its) / n;
  t.T /= n;
  t.p /= n;
  t.tau /= n;
  t.mean_force = force_n ? force_sum / static_cast<double>(force_n) : 0.0;
  t.capped = sim.capped_total();
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(argv[i]);
  CLI::App app{"grancorr simulator benchmarks"};
  std::vector<std::int64_t> sizes{1000, 10000};
  std::int64_t steps = 100, warm = 100;
  double nu = 0.8, tol = 1e-4;
  bool threads = false, errors = false;
  app.add_option("--sizes", sizes, "grain counts")->capture_default_str();
  app.add_option("--steps", steps, "timed steps per case")->capture_default_str();
  app.add_option("--warm", warm, "untimed steps before timing")->capture_default_str();
  app.add_option("--nu", nu, "packing fraction")->capture_default_str();
  app.add_option("--tolerance", tol, "solver tolerance")->capture_default_str();
  app.add_flag("--threads", threads, "also time 2 threads");
  app.add_flag("--errors", errors, "tolerance / dt against observables (ν = 0.6, 0.8; N = 1000)");
  CLI11_PARSE(app, argc, argv);

  fmt::print("# {}\n", cmd);
  fmt::print("# nu = {}, e = 0.5, mu = 0, shear rate 1, default dt (2e-3), tolerance {}\n", nu, tol);
  fmt::print("# wall and CPU time (all threads) per step; the machine may be shared: CPU time is the steadier figure\n");
  fmt::print("{:>8} {:>3} {:>9} {:>10} {:>10} {:>12} {:>12} {:>8} {:>10} {:>8} {:>8}\n", "N", "thr", "pack_s",
             "ms/step", "cpu_ms/st", "us/grain-st", "updates/s", "mean_it", "s/strain", "p", "capped");
  for (const auto n : sizes) {
    for (int th = 1; th <= (threads ? 2 : 1); ++th) {
      Scene s;
      s.grains = n;
      s.packing_fraction = nu;
      s.solver.tolerance = tol;
      s.threads = th;
      const Timing t = measure(s, warm, steps);
      fmt::print("{:>8} {:>3} {:>9.2f} {:>10.3f} {:>10.3f} {:>12.3f} {:>12.3g} {:>8.1f} {:>10.2f} {:>8.1f} {:>8}\n", n,
                 th, t.pack_s, t.ms_per_step, t.cpu_ms_per_step, t.us_per_grain_step, t.updates_per_s, t.mean_iterations,
                 t.ms_per_step * 1e-3 / *resolved(s).time_step, t.p, t.capped);
    }
  }
  if (errors) {
    fmt::print("\n# run time and observables against tolerance and dt (N = 1000, same seed, strain 1 after 0.4);\n"
               "# differences include the chaotic divergence of trajectories, not only the tolerance error\n");
    fmt::print("{:>6} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "nu", "tol", "dt", "ms/step", "T", "p",
               "tau", "<F>");
    for (const double v : {0.6, 0.8}) {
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
          fmt::print("{:>6} {:>8.0e} {:>8.0e} {:>10.3f} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g}\n", v, tl, *s.time_step,
                     t.ms_per_step, t.T, t.p, t.tau, t.mean_force);
        }
      }
    }
  }
}
