// bench_xi_real: the ξ estimators compared on real sheared runs (issue 20 §1). For each state
// (ν, e) one long reference run (many frames) and many short runs (independent seeds) are made
// with grancorr-sim (--elements force,contacts: positions always, and corr needs /contacts to
// know which grains touch), C(ℓ) by `corr --method direct` and S(k) by a
// cheap `corr --method fft`; every estimator is applied in process, and a table reports per
// estimator: the reference value ± its bootstrap SE (or why it declines), the reference's ξ with
// the upper end at ℓ_max/2, 3ℓ_max/4 and ℓ_max, and over the short runs the fraction declined,
// the bias of their mean against the reference, their spread and the mean reported SE over the
// spread. Files are kept in --work and reused when present (the bench resumes). Run it with
// `nice -n 10` (children inherit it), one at a time: the sims are the cost.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../analyze/xi/xi_real_runs.hpp"
#include "bench_cli.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"

using namespace grancorr::analyze;
namespace fs = std::filesystem;

namespace {

struct State {
  double nu = 0, e = 0;
};

struct Row {
  std::string name;
  Estimator est;
  LmaxRule rule;
};

const Row rows[] = {{"integral_ratio", Estimator::integral_ratio, LmaxRule::all},
                    {"integral_ratio (noise)", Estimator::integral_ratio, LmaxRule::noise},
                    {"second_moment", Estimator::second_moment, LmaxRule::all},
                    {"envelope", Estimator::envelope, LmaxRule::all},
                    {"damped_oscillation", Estimator::damped_oscillation, LmaxRule::all},
                    {"ornstein_zernike", Estimator::ornstein_zernike, LmaxRule::all}};

int run(const std::string& cmd) {
  std::fprintf(stderr, "+ %s\n", cmd.c_str());
  return std::system(cmd.c_str());
}

struct Curves {
  Curve c;
  std::optional<Curve> s;
};

XiEstimate apply(const Row& r, const Curves& cv, std::size_t replicates, double x_max = NAN) {
  XiOptions o;
  o.lmax_rule = r.rule;
  o.bootstrap_options.replicates = replicates;
  o.bootstrap = replicates > 0;
  if (uses_structure_factor(r.est)) {
    if (!cv.s) {
      XiEstimate na;
      na.not_applicable = "no S(k)";
      return na;
    }
    return estimate_xi(r.est, *cv.s, o);
  }
  o.x_max = x_max;
  return estimate_xi(r.est, cv.c, o);
}

std::string short_reason(const std::string& s) { return s.size() > 60 ? s.substr(0, 57) + "..." : s; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Compares the xi estimators on real sheared runs: a long reference run and many short runs per "
      "state (bias, spread, declined, sensitivity to l_max); docs/measurements/xi-estimators.md",
      "bench_xi_real"};
  std::string sim, analyze, work;
  int grains = 1000, long_frames = 400, short_runs = 12, short_frames = 40, record_every = 25, replicates = 100;
  double warmup = 3.0;
  std::vector<std::string> state_list{"0.70:0.75", "0.78:0.75", "0.60:0.25", "0.80:0.5"};
  app.add_option("--sim", sim, "grancorr-sim executable")->required()->check(CLI::ExistingFile);
  app.add_option("--analyze", analyze, "grancorr-analyze executable")->required()->check(CLI::ExistingFile);
  app.add_option("--work", work, "directory for the runs and results (reused when present)")->required();
  app.add_option("--states", state_list, "NU:E pairs (comma-separated)")->delimiter(',')->capture_default_str();
  app.add_option("-N,--grains", grains, "grains per run")->capture_default_str()->check(CLI::Range(50, 1000000));
  app.add_option("--long-frames", long_frames, "frames of the reference run")
      ->capture_default_str()
      ->check(CLI::Range(10, 1000000));
  app.add_option("--short-runs", short_runs, "short runs per state")->capture_default_str()->check(CLI::Range(2, 1000));
  app.add_option("--short-frames", short_frames, "frames per short run")
      ->capture_default_str()
      ->check(CLI::Range(4, 1000000));
  app.add_option("--record-every", record_every, "steps between frames")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--warmup-strain", warmup, "strain before recording")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--bootstrap", replicates, "bootstrap replicates per estimate")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  if (auto code = grancorr::bench::parse(app, argc, argv, true)) return *code;
  std::vector<State> states;
  for (const auto& s : state_list) {
    State st;
    char colon = 0;
    std::istringstream in(s);
    if (!(in >> st.nu >> colon >> st.e) || colon != ':' || !(st.nu > 0 && st.nu < 0.85) || !(st.e >= 0 && st.e <= 1)) {
      std::fprintf(stderr, "bench_xi_real: --states: '%s' is not NU:E with 0 < NU < 0.85, 0 <= E <= 1\n", s.c_str());
      return 2;
    }
    states.push_back(st);
  }
  try {
    fs::create_directories(work);
    std::string cmd;
    for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
    std::printf("# %s\n", cmd.c_str());
    std::printf(
        "# N = %d; reference %d frames, %d short runs of %d frames (seeds 1..%d), every %d steps after a "
        "warm-up strain of %g; C(l): corr --method direct; S(k): corr --method fft --grid 256; %d bootstrap "
        "replicates\n",
        grains, long_frames, short_runs, short_frames, short_runs, record_every, warmup, replicates);
    std::printf(
        "# bias = (mean of the short runs - reference)/reference over the applicable ones, spread = "
        "sd/reference, SE/sd = mean reported SE over the spread\n\n");
    for (const State& st : states) {
      char tag[64];
      std::snprintf(tag, sizeof tag, "nu%.3f_e%.2f_N%d", st.nu, st.e, grains);
      auto make = [&](const std::string& name, int seed, int frames) -> Curves {
        const std::string traj = work + "/" + name + ".h5", res = work + "/" + name + ".corr.h5",
                          sk = work + "/" + name + ".sk.h5";
        char buf[512];
        if (!fs::exists(traj)) {
          std::snprintf(buf, sizeof buf,
                        " run -N %d --packing-fraction %g -e %g --frames %d --record-every %d --warmup-strain %g "
                        "--seed %d --elements force,contacts --threads 1 -q -o ",
                        grains, st.nu, st.e, frames, record_every, warmup, seed);
          if (run(sim + buf + traj) != 0) throw std::runtime_error("grancorr-sim failed: " + traj);
        }
        if (!fs::exists(res) &&
            run(analyze + " corr " + traj + " --method direct --ntheta 1 --threads 1 -q -o " + res) != 0)
          throw std::runtime_error("corr failed: " + traj);
        if (!fs::exists(sk) &&
            run(analyze + " corr " + traj + " --method fft --grid 256 --ntheta 1 --threads 1 -q -o " + sk) != 0)
          throw std::runtime_error("corr --method fft failed: " + traj);
        Curves cv;
        cv.c = xi_real::c_of_l(xi_real::read(res));
        cv.s = xi_real::s_of_k(xi_real::read(sk));
        return cv;
      };
      const Curves ref = make(std::string(tag) + "_long", 1000, long_frames);
      std::vector<Curves> shorts;
      for (int i = 1; i <= short_runs; ++i)
        shorts.push_back(make(std::string(tag) + "_short" + std::to_string(i), i, short_frames));
      const double L = ref.c.bin_edges().back();
      const ContactShell sh = contact_shell(ref.c);
      std::printf("## nu = %g, e = %g (l_max = %.3g; %s)\n\n", st.nu, st.e, L,
                  sh.found ? sh.rule.c_str() : "no contact shell");
      std::printf(
          "| estimator | reference xi +- se | fit range | xi(l_max/2) | xi(3l_max/4) | xi(l_max) | short: "
          "declined | bias | spread | SE/sd |\n|---|---|---|---|---|---|---|---|---|---|\n");
      for (const Row& r : rows) {
        const XiEstimate e = apply(r, ref, static_cast<std::size_t>(replicates));
        std::string refs = e.applicable() ? fmt::format("{:.3f} ± {:.3f}", *e.value, e.standard_error)
                                          : "declines: " + short_reason(e.not_applicable);
        std::string range = e.applicable() ? fmt::format("[{:.2f}, {:.2f}]", e.range_min, e.range_max) : "-";
        std::string sens[3];
        const double fr[3] = {0.5, 0.75, 1.0};
        for (int j = 0; j < 3; ++j) {
          if (uses_structure_factor(r.est) || r.rule == LmaxRule::noise) {
            sens[j] = "-";
            continue;
          }
          const XiEstimate s = apply(r, ref, 0, fr[j] * L);
          sens[j] = s.applicable() ? fmt::format("{:.3f}", *s.value) : "n/a";
        }
        std::vector<double> v, se;
        for (const Curves& cv : shorts) {
          const XiEstimate s = apply(r, cv, static_cast<std::size_t>(replicates));
          if (!s.applicable()) continue;
          v.push_back(*s.value);
          se.push_back(s.standard_error);
        }
        const double declined = 1.0 - static_cast<double>(v.size()) / static_cast<double>(shorts.size());
        std::string bias = "-", spread = "-", ratio = "-";
        if (v.size() >= 2 && e.applicable()) {
          const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
          double var = 0;
          for (double x : v) var += (x - m) * (x - m);
          const double sd = std::sqrt(var / static_cast<double>(v.size() - 1));
          double mse = 0;
          for (double x : se) mse += std::isfinite(x) ? x : 0.0;
          mse /= static_cast<double>(se.size());
          bias = fmt::format("{:+.1f} %", 100 * (m - *e.value) / *e.value);
          spread = fmt::format("{:.1f} %", 100 * sd / *e.value);
          ratio = sd > 0 ? fmt::format("{:.2f}", mse / sd) : "-";
        }
        std::printf("| %s | %s | %s | %s | %s | %s | %.0f %% | %s | %s | %s |\n", r.name.c_str(), refs.c_str(),
                    range.c_str(), sens[0].c_str(), sens[1].c_str(), sens[2].c_str(), 100 * declined, bias.c_str(),
                    spread.c_str(), ratio.c_str());
        std::fflush(stdout);
      }
      std::printf("\n");
    }
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "bench_xi_real: %s\n", ex.what());
    return 2;
  }
  return 0;
}
