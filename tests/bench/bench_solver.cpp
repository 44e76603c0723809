// Solver benchmark (issue 22): the cluster solve's iterations side by side on the same steady
// states. One reference run (with the first configuration) is warmed up once; then, round after round, every solver
// configuration starts from the reference's current state, re-settles its warm start for a few
// untimed steps and is timed over a window (CPU of the process, sweeps per step, p, T), the
// configurations alternating A, B, A, B …; the reference then advances by one window, so that
// the rounds sample different states of the plateau. Sizes beyond what packs quickly are made by
// tiling a warmed smaller state k × k (--tile) with a small velocity noise that breaks the
// copies' symmetry, then warming the tiled state again.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_cli.hpp"
#include "bench_clock.hpp"
#include "grancorr/sim/stepper.hpp"

using namespace grancorr::sim;

namespace {

struct Config {
  std::string name;  // as given: method[:omega]
  SolverMethod method = SolverMethod::pgs;
  double relaxation = 1.6;
};

std::vector<Config> parse_configs(const std::string& text) {
  std::vector<Config> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    Config c;
    c.name = item;
    const auto colon = item.find(':');
    c.method = solver_method_from_name(item.substr(0, colon));
    if (colon != std::string::npos) c.relaxation = std::stod(item.substr(colon + 1));
    out.push_back(c);
  }
  if (out.empty()) throw std::invalid_argument("--solvers: no configuration given");
  return out;
}

// grains tiled k × k (the copies side by side in a box k times wider and higher), velocities
// copied plus a Maxwellian noise of temperature noise_T.
Simulation tiled(const Simulation& base, int k, double noise_T, std::uint64_t seed) {
  const Grains& g0 = base.grains();
  const double L0x = base.box().Lx, L0y = base.box().Ly;
  std::vector<double> d;
  for (int t = 0; t < k * k; ++t)
    for (std::size_t a = 0; a < g0.size(); ++a) d.push_back(2.0 * g0.radius[a]);
  Grains g;
  g.resize_from_diameters(d);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, std::sqrt(noise_T));
  std::size_t q = 0;
  for (int ty = 0; ty < k; ++ty)
    for (int tx = 0; tx < k; ++tx)
      for (std::size_t a = 0; a < g0.size(); ++a, ++q) {
        // Positions relative to the box centre: copy (tx, ty) sits at its offset in the big box.
        g.x[q] = g0.x[a] + L0x * (tx - 0.5 * (k - 1));
        g.y[q] = g0.y[a] + L0y * (ty - 0.5 * (k - 1));
        // The streaming velocity γ̇ y is not stored (peculiar velocities), so copies need no shift.
        g.cx[q] = g0.cx[a] + noise(rng);
        g.cy[q] = g0.cy[a] + noise(rng);
        g.omega[q] = g0.omega[a];
      }
  double px = 0, py = 0, m = 0;
  for (std::size_t a = 0; a < g.size(); ++a) {
    px += g.mass[a] * g.cx[a];
    py += g.mass[a] * g.cy[a];
    m += g.mass[a];
  }
  for (std::size_t a = 0; a < g.size(); ++a) {
    g.cx[a] -= px / m;
    g.cy[a] -= py / m;
  }
  Scene s = base.scene();
  s.grains = static_cast<std::int64_t>(g.size());
  return Simulation(s, std::move(g), grancorr::formats::LeesEdwardsBox{L0x * k, L0y * k, 0.0});
}

struct Sums {
  double cpu = 0, sweeps = 0, p = 0, T = 0;
  std::int64_t steps = 0, capped = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench_solver: sweeps per step and CPU per grain-step of the cluster solvers, side by side on the "
      "same steady states (prints a table and the command)"};
  std::int64_t grains = 1000, window = 100, resettle = 10;
  double nu = 0.8, e = 0.5, mu = 0.0, warmup = 2.0, tol = 1e-4;
  int rounds = 3, tile = 1, threads = 1;
  std::string solvers = "pgs:1.6,nncg:1.0";
  app.add_option("-N,--grains", grains, "grains (of the packed state; times tile^2 in the measured one)")
      ->capture_default_str();
  app.add_option("--nu", nu, "packing fraction")->capture_default_str();
  app.add_option("-e,--restitution", e, "normal restitution")->capture_default_str();
  app.add_option("--mu", mu, "friction coefficient")->capture_default_str();
  app.add_option("--tolerance", tol, "solver tolerance (grancorr-sim's default)")->capture_default_str();
  app.add_option("--warmup-strain", warmup, "strain of the reference's warm-up (again after tiling)")
      ->capture_default_str();
  app.add_option("--window", window, "timed steps per configuration and round")->capture_default_str();
  app.add_option("--resettle", resettle, "untimed steps before each window (the warm start)")->capture_default_str();
  app.add_option("--rounds", rounds, "rounds of alternated windows")->capture_default_str();
  app.add_option("--tile", tile, "tile the warmed state k x k before the measured warm-up")->capture_default_str();
  app.add_option("--threads", threads, "threads of the measured runs")->capture_default_str();
  app.add_option("--solvers", solvers, "configurations method[:relaxation], comma-separated")->capture_default_str();
  if (const auto rc = grancorr::bench::parse(app, argc, argv)) return *rc;
  try {
    if (grains < 2 || window < 1 || resettle < 0 || rounds < 1 || tile < 1 || threads < 1 || !(warmup >= 0) ||
        !(tol > 0 && tol < 1))
      throw std::invalid_argument("a count or strain is out of range");
    const std::vector<Config> configs = parse_configs(solvers);
    Scene s;
    s.grains = grains;
    s.packing_fraction = nu;
    s.restitution_normal = e;
    s.friction = mu;
    s.solver.tolerance = tol;
    s.solver.method = configs[0].method;
    s.solver.relaxation = configs[0].relaxation;
    Simulation ref(s);
    const auto warm_steps = [&](const Simulation& x) {
      return static_cast<std::int64_t>(std::llround(warmup / (x.scene().shear_rate * x.law().dt)));
    };
    ref.run(warm_steps(ref));
    if (tile > 1) {
      ref = tiled(ref, tile, 1e-4 * ref.observables().temperature, 7);
      ref.run(warm_steps(ref));
    }
    const double n = static_cast<double>(ref.grains().size());
    std::printf(
        "# %s\n# N = %.0f, nu = %g, e = %g, mu = %g, dt = %g, tol = %g, warm-up strain %g%s\n",
        [&] {
          std::string cmd;
          for (int a = 0; a < argc; ++a) cmd += std::string(a ? " " : "") + argv[a];
          return cmd;
        }()
            .c_str(),
        n, nu, e, mu, ref.law().dt, ref.scene().solver.tolerance, warmup, tile > 1 ? " (again after tiling)" : "");
    std::printf("%-5s %-12s %12s %14s %10s %10s %7s\n", "round", "solver", "sweeps/step", "us/grain-step", "p", "T",
                "capped");
    std::vector<Sums> total(configs.size());
    for (int r = 0; r < rounds; ++r) {
      for (std::size_t q = 0; q < configs.size(); ++q) {
        Scene sc = ref.scene();
        sc.solver.method = configs[q].method;
        sc.solver.relaxation = configs[q].relaxation;
        sc.threads = threads;
        Simulation sim(sc, ref.grains(), ref.box());
        sim.run(resettle);
        Sums w;
        const double c0 = grancorr::bench::cpu_seconds();
        for (std::int64_t k = 0; k < window; ++k) {
          sim.step();
          w.sweeps += static_cast<double>(sim.observables().solver_iterations);
          w.capped += sim.observables().capped_clusters > 0;
          w.p += sim.observables().pressure();
          w.T += sim.observables().temperature;
        }
        w.cpu = grancorr::bench::cpu_seconds() - c0;  // includes the observables, a few % at most
        w.p /= static_cast<double>(window);
        w.T /= static_cast<double>(window);
        w.steps = window;
        std::printf("%-5d %-12s %12.1f %14.3f %10.2f %10.4f %7lld\n", r, configs[q].name.c_str(),
                    w.sweeps / static_cast<double>(window), 1e6 * w.cpu / (n * static_cast<double>(window)), w.p, w.T,
                    static_cast<long long>(w.capped));
        std::fflush(stdout);
        Sums& t = total[q];
        t.cpu += w.cpu;
        t.sweeps += w.sweeps;
        t.p += w.p;
        t.T += w.T;
        t.steps += w.steps;
        t.capped += w.capped;
      }
      ref.run(window);
    }
    std::printf("# totals over %d rounds (p, T: window means; ratio: CPU against the first solver)\n", rounds);
    for (std::size_t q = 0; q < configs.size(); ++q) {
      const Sums& t = total[q];
      std::printf("%-5s %-12s %12.1f %14.3f %10.2f %10.4f %7lld  ratio %.3f\n", "all", configs[q].name.c_str(),
                  t.sweeps / static_cast<double>(t.steps), 1e6 * t.cpu / (n * static_cast<double>(t.steps)),
                  t.p / rounds, t.T / rounds, static_cast<long long>(t.capped), t.cpu / total[0].cpu);
    }
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "bench_solver: %s\n", ex.what());
    return 2;
  }
  return 0;
}
