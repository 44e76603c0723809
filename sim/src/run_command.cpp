// `grancorr-sim run`: one simulation, from options to the trajectory file and the summary.
// Bad input gets std::invalid_argument before any work; SIGINT/SIGTERM write a checkpoint and
// return 128 + signal; `--resume` continues bit-identically, also after SIGKILL.
#include "run_command.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <sstream>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <type_traits>

#include "grancorr/formats/version.hpp"
#include "grancorr/sim/checkpoint.hpp"
#include "grancorr/sim/observables.hpp"
#include "grancorr/sim/recorder.hpp"
#include "grancorr/sim/stepper.hpp"
#include "grancorr/sim/sweep.hpp"
#include "grancorr/support/output_probe.hpp"
#include "grancorr/support/progress_line.hpp"
#include "test_kill.hpp"

namespace grancorr::sim {

namespace {

// Set by the handler, polled once per step: the only state a signal handler may touch.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

[[noreturn]] void bad_input(const std::string& what) { throw std::invalid_argument(what); }

// The keys whose values differ between two scene_to_toml texts, as "key: checkpoint A, this command
// B" (a [solver] key as solver.KEY), so that a refused resume names what to give back.
std::string scene_differences(const std::string& saved, const std::string& now) {
  const auto keyed = [](const std::string& text) {
    std::vector<std::pair<std::string, std::string>> kv;
    std::istringstream in(text);
    std::string line, section;
    while (std::getline(in, line)) {
      if (!line.empty() && line.front() == '[') {
        section = line.substr(1, line.find(']') - 1) + ".";
        continue;
      }
      const auto eq = line.find(" = ");
      if (eq != std::string::npos) kv.emplace_back(section + line.substr(0, eq), line.substr(eq + 3));
    }
    return kv;
  };
  const auto a = keyed(saved), b = keyed(now);
  std::string out;
  for (const auto& [key, value] : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const auto& e) { return e.first == key; });
    const std::string other = it == b.end() ? "absent" : it->second;
    if (other != value)
      out += fmt::format("{}{}: checkpoint {}, this command {}", out.empty() ? "" : "; ", key, value, other);
  }
  return out;
}

namespace fs = std::filesystem;

void check_writable(const std::string& path, const char* option) {
  const fs::path p(path);
  if (!p.has_filename()) bad_input(fmt::format("{} '{}': not a file name", option, path));
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) bad_input(fmt::format("{}: directory does not exist", dir.string()));
  if (access(dir.c_str(), W_OK) != 0) bad_input(fmt::format("{}: directory is not writable", dir.string()));
  if (fs::is_directory(p)) bad_input(fmt::format("{}: is a directory", path));
}

// Proves before any work that the file can be written there (support/output_probe.hpp).
void probe_writable(const std::string& path, const char* option) {
  if (const std::string why = support::cannot_write(path); !why.empty())
    bad_input(fmt::format("{} {}: cannot be written ({})", option, path, why));
}

// OUTPUT.lock, held (flock) for the whole run: a resume must know that no writer of the .part is
// alive before it clears the file's open-for-write mark, and two runs must not write one output.
// The kernel drops the lock however its holder dies; a killed run's unlocked file is taken over.
class WriterLock {
 public:
  explicit WriterLock(std::string path) : path_(std::move(path)) {
    for (;;) {
      fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd_ < 0) bad_input(fmt::format("{}: cannot create the run's lock file ({})", path_, std::strerror(errno)));
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd_);
        bad_input(fmt::format("{}: another grancorr-sim run is writing this output", path_));
      }
      // A holder that finished may have removed the file after we opened it: lock the one in place.
      struct stat held {};
      struct stat named {};
      if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
          held.st_dev == named.st_dev)
        return;
      ::close(fd_);
    }
  }
  ~WriterLock() {
    ::unlink(path_.c_str());  // while still locked, so nobody takes a file about to vanish
    ::close(fd_);
  }
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// The first non-finite value of the state (positions, velocities, spins, the box offset), if any:
// a blow-up (e.g. --dt far too large) stops the run at the step it appears.
std::optional<std::string> non_finite_state(const Simulation& sim) {
  const Grains& g = sim.grains();
  if (!std::isfinite(sim.box().offset)) return fmt::format("box offset = {}", sim.box().offset);
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"x", &g.x}, {"y", &g.y}, {"velocity x", &g.cx}, {"velocity y", &g.cy}, {"angular velocity", &g.omega}};
  for (const auto& [name, v] : arrays)
    for (std::size_t a = 0; a < v->size(); ++a)
      if (!std::isfinite((*v)[a])) return fmt::format("grain {} {} = {}", a, name, (*v)[a]);
  return std::nullopt;
}

double mean(const std::vector<double>& v, std::size_t a, std::size_t b) {
  double s = 0.0;
  for (std::size_t k = a; k < b; ++k) s += v[k];
  return b > a ? s / static_cast<double>(b - a) : 0.0;
}

// Relative drift between the two halves of the recorded window.
double drift(const std::vector<double>& v) {
  const std::size_t h = v.size() / 2;
  const double all = mean(v, 0, v.size());
  return h > 0 && all != 0.0 ? (mean(v, h, v.size()) - mean(v, 0, h)) / std::abs(all) : 0.0;
}

formats::ElementMask parsed_elements(const RunOptions& o) {
  try {
    return formats::parse_elements(o.elements);
  } catch (const std::invalid_argument& e) {
    bad_input(std::string("--elements: ") + e.what());
  }
}

}  // namespace

Scene build_scene(const RunOptions& o) {
  Scene s;
  s.solver.tolerance = 1e-4;  // the CLI default (the library's is tighter); see --tolerance
  if (!o.config.empty()) s = scene_from_toml_file(o.config, s);
  auto set = [](auto& dst, const auto& src) {
    if (src) dst = *src;
  };
  set(s.grains, o.grains);
  set(s.packing_fraction, o.nu);
  set(s.diameter_mean, o.sigma);
  set(s.diameter_halfwidth, o.delta);
  set(s.restitution_normal, o.e);
  set(s.restitution_tangential, o.et);
  set(s.friction, o.mu);
  set(s.shear_rate, o.gamma);
  if (o.dt) s.time_step = *o.dt;
  set(s.seed, o.seed);
  if (o.T0) s.initial_temperature = *o.T0;
  if (o.skin) s.skin = *o.skin;
  set(s.threads, o.threads);
  set(s.solver.tolerance, o.tol);
  set(s.solver.overlap_tolerance, o.overlap_tol);
  set(s.solver.relaxation, o.relaxation);
  set(s.solver.compliance, o.compliance);
  set(s.solver.max_iterations, o.max_iterations);
  if (o.solver) s.solver.method = solver_method_from_name(*o.solver);
  validate(s);
  return resolved(s);
}

// Step counts stay far below 2^53 (exact in a double, no int64 overflow in their sums).
constexpr double max_steps = 1e15;

void validate_recording(const RunOptions& o) {
  if (o.record_every < 1) bad_input(fmt::format("--record-every = {}: must be >= 1", o.record_every));
  // A file of no frames is no trajectory (readers refuse it): a run records at least one.
  if (o.frames < 1) bad_input(fmt::format("--frames = {}: must be >= 1", o.frames));
  if (static_cast<double>(o.frames) * static_cast<double>(o.record_every) > max_steps)
    bad_input(
        fmt::format("--frames {} x --record-every {}: more than {:g} steps", o.frames, o.record_every, max_steps));
  if (!(o.warmup_strain >= 0.0) || !std::isfinite(o.warmup_strain))
    bad_input(fmt::format("--warmup-strain = {}: must be finite and >= 0", o.warmup_strain));
  if (o.compression < 0 || o.compression > 9)
    bad_input(fmt::format("--compression = {}: must be in 0..9", o.compression));
  if (o.checkpoint_every < 0) bad_input(fmt::format("--checkpoint-every = {}: must be >= 0", o.checkpoint_every));
  if (o.stop_after < 0) bad_input(fmt::format("--stop-after = {}: must be >= 0", o.stop_after));
  parsed_elements(o);
}

void add_run_options(CLI::App& cmd, RunOptions& o, RunOptionSet set) {
  const bool run = set == RunOptionSet::run;
  CLI::App* r = &cmd;
  r->add_option("--config", o.config, "scene TOML file (keys as in docs/physics.md); options override it");
  if (run)
    r->add_option("-o,--output", o.output, "trajectory file (H5MD), written as FILE.part and renamed at the end")
        ->capture_default_str();
  r->add_option("-N,--grains", o.grains, "number of grains [default 2500]");
  if (run) r->add_option("--packing-fraction", o.nu, "packing fraction nu in (0, 0.84] [default 0.8]");
  r->add_option("--diameter-mean", o.sigma, "mean diameter sigma, length unit [default 1.4]");
  r->add_option("--diameter-halfwidth", o.delta, "diameters uniform in [sigma-D, sigma+D], length [default 0.364]");
  if (run) r->add_option("-e,--restitution", o.e, "normal restitution e in [0, 1] [default 0.5]");
  r->add_option("--restitution-tangential", o.et, "tangential restitution e_t in [-1, 1] [default 0]");
  if (run) r->add_option("--friction", o.mu, "Coulomb friction coefficient mu >= 0 [default 0]");
  r->add_option("--shear-rate", o.gamma, "shear rate, 1/time [default 1]");
  r->add_option("--dt", o.dt,
                "time step, time units [default: 1e-3/shear-rate, smaller for dilute (nu < 0.5), elastic (e > 0.5) "
                "or near-jamming (nu > 0.8; > 0.76 at mu 0.5) flows: docs/physics.md]");
  r->add_option("--seed", o.seed, "random seed of the initial state [default 1]");
  r->add_option("--initial-temperature", o.T0,
                "initial granular temperature, (length/time)^2 [default 0.1 (shear-rate sigma)^2]");
  r->add_option("--skin", o.skin, "Verlet-list skin, length [default 0.3 sigma]");
  r->add_option(run ? "-j,--threads" : "--threads", o.threads,
                run ? "worker threads (detection, the clusters, the two bands of a giant cluster when that measures "
                      "faster); the output is identical for any count [default 1]"
                    : "worker threads of each run; the output is identical for any count [default 1]");
  r->add_option("--tolerance", o.tol, "solver relative tolerance (QM/16 rule) [default 1e-4]");
  r->add_option("--overlap-tolerance", o.overlap_tol,
                "largest predicted end-of-step overlap a converged solve may leave, fraction of sigma [default 1e-4]");
  r->add_option("--max-iterations", o.max_iterations, "Gauss-Seidel sweeps per cluster per step [default 2000]");
  r->add_option("--relaxation", o.relaxation,
                "over-relaxation omega in (0, 2) of the frictionless sweeps (same converged impulses, ~3x fewer "
                "sweeps in dense flows; 1 = plain Gauss-Seidel) [default 1.6]");
  r->add_option("--solver", o.solver,
                "iteration of a cluster's solve: pgs (over-relaxed projected Gauss-Seidel), nncg (the same "
                "sweeps with conjugate-gradient momentum, restarted when the change grows; same stopping rule), "
                "auto (nncg with friction, pgs without: the faster one, docs/measurements/solver.md) [default auto]")
      ->check(CLI::IsMember({"auto", "pgs", "nncg"}));
  r->add_option("--compliance", o.compliance,
                "contact compliance eta in [0, 1], dimensionless: a contact may end a step overlapping by "
                "eta W dt P_n (stiffness 1/(eta W dt^2)); needed above the rigid shear-jamming point "
                "(nu > ~0.83, or ~0.79 with friction 0.5), e.g. 0.01 [default 0: rigid]");
  r->add_option("--warmup-strain", o.warmup_strain, "strain run before recording (time if shear rate is 0)")
      ->capture_default_str();
  r->add_option("--record-every", o.record_every, "record every k-th step")->capture_default_str();
  r->add_option("--frames", o.frames, "number of recorded frames")->capture_default_str();
  r->add_flag("--float32", o.float32, "store per-frame data as float32 [default float64]");
  r->add_option("--compression", o.compression, "gzip level 0-9 (0: none)")->capture_default_str();
  r->add_option("--elements", o.elements,
                "what to write: all, or a list of velocity,force,angular_velocity,contacts,contact_velocities,"
                "observables (positions always)")
      ->capture_default_str();
  r->add_option("--author", o.author, "author name stored in the file")->capture_default_str();
  if (run) r->add_option("--checkpoint", o.checkpoint, "checkpoint file [default OUTPUT.ckpt]");
  r->add_option("--checkpoint-every", o.checkpoint_every,
                run ? "write a checkpoint every this many steps (0: only on SIGINT/SIGTERM)"
                    : "each run writes a checkpoint every this many steps (0: only on SIGINT/SIGTERM)")
      ->capture_default_str();
  if (run) {
    r->add_flag("--resume", o.resume,
                "continue from the checkpoint (same options as the interrupted run; --threads may differ: the "
                "trajectory is the same for any count, and /parameters keeps the count of the session that "
                "began the file)");
    r->add_flag("-q,--quiet", o.quiet, "no progress line");
    r->add_option("--stop-after", o.stop_after, "act as if interrupted after this step (for testing resume)")
        ->group("");
  }
}

namespace {

// CLI11 reads numbers through long double: the shortest text that comes back as the same double
// that way (at most 17 significant digits, which always do).
std::string number_text(double v) {
  for (int digits = 1;; ++digits) {
    std::string s = fmt::format("{:.{}g}", v, digits);
    if (static_cast<double>(std::strtold(s.c_str(), nullptr)) == v || digits >= 17) return s;
  }
}

}  // namespace

std::vector<std::string> run_arguments(const RunOptions& o) {
  std::vector<std::string> a;
  auto opt = [&a](const char* flag, const auto& v) {
    if (!v) return;
    a.emplace_back(flag);
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(*v)>>)
      a.push_back(number_text(*v));
    else
      a.push_back(fmt::format("{}", *v));
  };
  auto str = [&a](const char* flag, const std::string& v) {
    a.emplace_back(flag);
    a.push_back(v);
  };
  if (!o.config.empty()) str("--config", o.config);
  str("--output", o.output);
  opt("--grains", o.grains);
  opt("--packing-fraction", o.nu);
  opt("--diameter-mean", o.sigma);
  opt("--diameter-halfwidth", o.delta);
  opt("--restitution", o.e);
  opt("--restitution-tangential", o.et);
  opt("--friction", o.mu);
  opt("--shear-rate", o.gamma);
  opt("--dt", o.dt);
  opt("--seed", o.seed);
  opt("--initial-temperature", o.T0);
  opt("--skin", o.skin);
  opt("--threads", o.threads);
  opt("--tolerance", o.tol);
  opt("--overlap-tolerance", o.overlap_tol);
  opt("--max-iterations", o.max_iterations);
  opt("--relaxation", o.relaxation);
  opt("--compliance", o.compliance);
  opt("--solver", o.solver);
  str("--warmup-strain", number_text(o.warmup_strain));
  str("--record-every", std::to_string(o.record_every));
  str("--frames", std::to_string(o.frames));
  if (o.float32) a.emplace_back("--float32");
  str("--compression", std::to_string(o.compression));
  str("--elements", o.elements);
  str("--author", o.author);
  if (!o.checkpoint.empty()) str("--checkpoint", o.checkpoint);
  str("--checkpoint-every", std::to_string(o.checkpoint_every));
  if (o.resume) a.emplace_back("--resume");
  if (o.quiet) a.emplace_back("--quiet");
  if (o.stop_after > 0) str("--stop-after", std::to_string(o.stop_after));
  return a;
}

formats::Parameters run_parameters(const Scene& s, const RunOptions& o) {
  return {{"grain_count", s.grains},
          {"packing_fraction", s.packing_fraction},
          {"restitution_normal", s.restitution_normal},
          {"restitution_tangential", s.restitution_tangential},
          {"friction", s.friction},
          {"shear_rate", s.shear_rate},
          {"time_step", *s.time_step},
          {"diameter_mean", s.diameter_mean},
          {"diameter_halfwidth", s.diameter_halfwidth},
          {"seed", static_cast<std::int64_t>(s.seed)},
          {"solver_tolerance", s.solver.tolerance},
          {"solver_max_iterations", s.solver.max_iterations},
          {"solver_overlap_tolerance", s.solver.overlap_tolerance},
          {"solver_relaxation", s.solver.relaxation},
          {"solver_compliance", s.solver.compliance},
          {"solver_method", std::string(solver_method_name(s.solver.method))},
          {"warmup_strain", o.warmup_strain},
          {"record_every", o.record_every},
          {"frames_requested", o.frames}};
}

namespace {

// The options that shape the file besides the scene, as the checkpoint stores them (--threads,
// --author and the checkpoint options do not change what is recorded).
std::vector<std::pair<std::string, std::string>> recording_options(const RunOptions& o) {
  return {{"--warmup-strain", number_text(o.warmup_strain)},
          {"--record-every", std::to_string(o.record_every)},
          {"--frames", std::to_string(o.frames)},
          {"--elements", formats::element_names(parsed_elements(o))},
          {"--float32", o.float32 ? "on" : "off"},
          {"--compression", std::to_string(o.compression)}};
}

void check_same_recording(const std::string& ckpt, const std::vector<std::pair<std::string, std::string>>& saved,
                          const RunOptions& o) {
  const auto now = recording_options(o);
  for (const auto& [option, value] : saved) {
    const auto it = std::find_if(now.begin(), now.end(), [&](const auto& p) { return p.first == option; });
    const std::string given = it == now.end() ? std::string("(none)") : it->second;
    if (given != value)
      bad_input(fmt::format("{}: the checkpoint's run has {} {}, this command {} (a resumed run records as it began)",
                            ckpt, option, value, given));
  }
}

std::int64_t warmup_steps(const Scene& scene, const RunOptions& o) {
  const double dt = *scene.time_step;
  const double steps = scene.shear_rate > 0.0 ? o.warmup_strain / (scene.shear_rate * dt) : o.warmup_strain / dt;
  if (!(steps <= max_steps))
    bad_input(fmt::format("--warmup-strain = {}: {:.3g} steps of dt = {}, more than {:g}", o.warmup_strain, steps, dt,
                          max_steps));
  return static_cast<std::int64_t>(std::llround(steps));
}

}  // namespace

int run_simulation(const RunOptions& o, const std::string& command_line) {
  const Scene scene = build_scene(o);
  validate_recording(o);
  const formats::ElementMask elements = parsed_elements(o);
  check_writable(o.output, "--output");
  const std::string part = o.output + ".part";
  const std::string ckpt = o.checkpoint.empty() ? o.output + ".ckpt" : o.checkpoint;
  check_writable(ckpt, "--checkpoint");
  if (o.resume && !fs::exists(ckpt)) bad_input(fmt::format("{}: no checkpoint to resume from", ckpt));
  const double dt = *scene.time_step;
  const std::int64_t warm_steps = warmup_steps(scene, o);
  const std::int64_t total_steps = warm_steps + o.frames * o.record_every;
  // Every file the run will write, tried before any work; then the lock, so that no other writer
  // of this output is alive from here on.
  if (!o.resume) probe_writable(part, "--output");
  probe_writable(ckpt + ".tmp", "--checkpoint");
  const WriterLock lock(o.output + ".lock");
  // A new run overwrites the .part: a checkpoint of an earlier attempt describes nothing any more.
  if (!o.resume) fs::remove(ckpt);

  formats::WriterOptions wo;
  wo.single_precision = o.float32;
  wo.compression = o.compression;
  wo.elements = elements;
  wo.author = o.author;
  wo.frictional = scene.friction > 0.0;
  if (!wo.frictional) wo.elements &= ~static_cast<unsigned>(formats::Element::angular_velocity);

  // Handlers before the (possibly long) packing: a signal during it checkpoints after the first step.
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto t_start = std::chrono::steady_clock::now();
  RunProgress prog;
  std::optional<Simulation> sim_holder;
  std::unique_ptr<Recorder> rec;
  if (o.resume) {
    sim_holder.emplace(read_checkpoint(ckpt, prog));
    // Any thread count may continue a run (the trajectory does not depend on it); every other
    // parameter must be the checkpoint's.
    Scene saved = sim_holder->scene();
    saved.threads = scene.threads;
    if (scene_to_toml(saved) != scene_to_toml(scene))
      bad_input(fmt::format("{}: the checkpoint's scene differs from this command's in {} (only --threads may change)",
                            ckpt, scene_differences(scene_to_toml(saved), scene_to_toml(scene))));
    sim_holder->set_threads(scene.threads);
    check_same_recording(ckpt, prog.recording, o);
    if (!fs::exists(part) && fs::exists(o.output)) {
      // Killed between the final rename and the checkpoint's removal: the run is done if the
      // file is this run's, whole.
      const auto why = check_run_file(o.output, run_parameters(scene, o), o.frames);
      if (why && !why->empty()) bad_input(fmt::format("{}: no {} to resume, and {}", ckpt, part, *why));
      fs::remove(ckpt);
      std::printf("grancorr-sim: %s: already complete (the finished run's stale checkpoint %s is removed)\n",
                  o.output.c_str(), ckpt.c_str());
      return 0;
    }
    if (prog.frames_recorded > 0) {
      rec = std::make_unique<Recorder>(part, wo, prog.frames_recorded);
    } else {
      // Nothing recorded is needed (e.g. killed before the .part's first flush left it empty):
      // the file is laid out anew at the first frame.
      fs::remove(part);
    }
  } else {
    sim_holder.emplace(scene);
  }
  prog.recording = recording_options(o);
  Simulation& sim = *sim_holder;

  formats::Parameters params = run_parameters(scene, o);
  params.insert({
      {"solver_stopping_rule", std::string("QM/16: quadratic <= tol, max <= 16 tol, of impulse change per sweep "
                                           "relative to mean impulse; final Jacobi residual <= 16 tol; and no "
                                           "predicted end-of-step overlap above overlap_tolerance x sigma")},
      {"initial_temperature", *scene.initial_temperature},
      {"verlet_skin", *scene.skin},
      {"threads", static_cast<std::int64_t>(scene.threads)},
      {"density", 1.0},
      {"stress_convention", std::string("pressure tensor, compression positive; shear stress = -stress[0][1]")},
      {"command_line", command_line},
      {"grancorr_version", std::string(formats::version())},
      {"grancorr_revision", std::string(formats::source_revision())},
  });

  support::ProgressLine progress(!o.quiet);
  const std::int64_t first_step = sim.step_count();
  prog.output_part = part;
  // A write that fails (e.g. a full disk) stops the run with one line and exit code 2, resumable.
  try {
    while (sim.step_count() < total_steps) {
      sim.step();
      const std::int64_t s = sim.step_count();
      test_kill_point("step", s);
      if (const auto bad = non_finite_state(sim)) {
        // The run can never finish (a resume would reach the same state): nothing of it is kept.
        rec.reset();
        std::error_code ec;
        fs::remove(part, ec);
        fs::remove(ckpt, ec);
        bad_input(fmt::format(
            "step {}: the state is no longer finite ({}); the time step --dt = {} is probably too large", s, *bad, dt));
      }
      if (s > warm_steps && (s - warm_steps) % o.record_every == 0) {
        if (!rec) {
          rec = std::make_unique<Recorder>(part, sim, params, wo);
          test_kill_point("part-created", s);
        }
        rec->record(sim);
        const auto& ob = sim.observables();
        prog.temperature.push_back(ob.temperature);
        prog.pressure.push_back(ob.pressure());
        prog.shear_stress.push_back(ob.shear_stress());
        prog.coordination.push_back(ob.coordination);
        prog.contacting_fraction.push_back(static_cast<double>(ob.contacting) /
                                           static_cast<double>(std::max<std::size_t>(sim.grains().size(), 1)));
        prog.iterations_sum += ob.solver_iterations;
        prog.iterations_max = std::max(prog.iterations_max, ob.solver_iterations);
        prog.max_overlap = std::max(prog.max_overlap, ob.max_overlap);
        prog.frames_recorded = rec->frames();
      }
      const bool periodic = o.checkpoint_every > 0 && s % o.checkpoint_every == 0;
      if (o.stop_after > 0 && s == o.stop_after) g_signal = SIGINT;  // test hook: an interruption at a known step
      if (periodic || g_signal != 0) {
        if (rec) rec->flush();
        write_checkpoint(ckpt, sim, prog);
        if (g_signal != 0) {
          if (rec) rec->close();
          progress.end();
          std::fprintf(stderr, "grancorr-sim: interrupted at step %lld; checkpoint %s (continue with --resume)\n",
                       static_cast<long long>(s), ckpt.c_str());
          return 128 + g_signal;
        }
      }
      if (progress.due(s == total_steps)) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double rate = static_cast<double>(s - first_step) / std::max(el, 1e-9);
        const double eta = static_cast<double>(total_steps - s) / std::max(rate, 1e-9);
        progress.show(fmt::format("strain {:.3f}/{:.3f}  {:.0f} steps/s  ETA {:.0f} s  T {:.4g}  z {:.3f}",
                                  sim.strain(), scene.shear_rate * dt * static_cast<double>(total_steps), rate, eta,
                                  sim.observables().temperature, sim.observables().coordination));
      }
    }
    progress.end();
    rec->close();
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    // The last checkpoint and the .part up to that checkpoint's flush are intact (a failed write
    // only loses what came after; the resume extends a torn tail and cuts back to the checkpoint),
    // so they are kept for --resume. Without a checkpoint nothing can be resumed: the .part goes.
    // An existing OUTPUT stays as it was either way.
    rec.reset();
    progress.end();
    std::error_code ec;
    fs::remove(ckpt + ".tmp", ec);
    const bool resumable = fs::exists(ckpt, ec);
    if (!resumable) fs::remove(part, ec);
    std::string what = e.what();  // HDF5's messages may span lines: one line
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw std::runtime_error(
        resumable ? fmt::format("{} (the run is stopped; free space and continue from {} with --resume)", what, ckpt)
                  : fmt::format("{} (the run is stopped before its first checkpoint; its .part is removed)", what));
  }
  fs::rename(part, o.output);
  test_kill_point("renamed", sim.step_count());
  std::error_code ec;
  fs::remove(ckpt, ec);
  fs::remove(ckpt + ".tmp", ec);  // left by a kill during a checkpoint's write
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const std::size_t nf = prog.temperature.size();
  std::printf("grancorr-sim %s (%s): %s\n", formats::version(), formats::source_revision(), o.output.c_str());
  std::printf("  N = %lld, nu = %.4f, e = %.3f, e_t = %.3f, mu = %.3f, shear rate = %g, dt = %g\n",
              static_cast<long long>(scene.grains), scene.packing_fraction, scene.restitution_normal,
              scene.restitution_tangential, scene.friction, scene.shear_rate, dt);
  std::printf("  steps %lld (warm-up %lld), strain %.3f, wall %.1f s (%.0f steps/s this session)\n",
              static_cast<long long>(sim.step_count()), static_cast<long long>(warm_steps), sim.strain(), wall,
              static_cast<double>(sim.step_count() - first_step) / std::max(wall, 1e-9));
  std::printf("  frames %zu every %lld steps; solver iterations mean %.1f max %lld; capped solves %lld (whole run)\n",
              nf, static_cast<long long>(o.record_every),
              nf ? static_cast<double>(prog.iterations_sum) / static_cast<double>(nf) : 0.0,
              static_cast<long long>(prog.iterations_max), static_cast<long long>(sim.capped_total()));
  if (nf > 0) {
    const Coordination zc = pooled_coordination(prog.coordination, prog.contacting_fraction);
    std::printf("  recorded window: T = %.5g, p = %.5g, tau = %.5g, tau/p = %.4f, max overlap %.2e\n",
                mean(prog.temperature, 0, nf), mean(prog.pressure, 0, nf), mean(prog.shear_stress, 0, nf),
                mean(prog.shear_stress, 0, nf) / mean(prog.pressure, 0, nf), prog.max_overlap);
    std::printf(
        "  contacts: z = %.4f (contacts per grain with a contact, pooled over frames), grains in contact %.4g %%, "
        "frames with contacts %.4g %%\n",
        zc.z, 100.0 * zc.contacting_fraction, 100.0 * zc.frames_with_contacts);
    std::printf("  stationarity (second half - first half, relative): T %+.3f, p %+.3f, tau %+.3f\n",
                drift(prog.temperature), drift(prog.pressure), drift(prog.shear_stress));
  }
  if (sim.capped_total() > 0)
    std::printf("  WARNING: %lld cluster solves hit the iteration cap (%lld)\n",
                static_cast<long long>(sim.capped_total()), static_cast<long long>(scene.solver.max_iterations));
  // Near the rigid shear-jamming point (ν ≈ 0.837 for μ = 0, ≈ 0.80 for μ = 0.5) a rigid
  // constant-volume step may have no solution; the compliance keeps such flows bounded.
  if (sim.capped_total() > 0 && scene.solver.compliance == 0.0 &&
      scene.packing_fraction >= (scene.friction > 0.0 ? 0.78 : 0.83))
    std::printf(
        "  hint: nu = %.3f is near or above the rigid shear-jamming point of these grains; "
        "--compliance 0.01 keeps such flows bounded (README, \"Dense flows\")\n",
        scene.packing_fraction);
  return 0;
}

}  // namespace grancorr::sim
