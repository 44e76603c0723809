// `grancorr-sim sweep`: each run of the grid is a `grancorr-sim run` child process (fork + exec
// of this executable), which isolates failures (a crash or blow-up ends one run, not the sweep)
// and reuses run's checkpoint/resume machinery as it is. A run is done when its file is in place
// (run renames it there after the last frame) with this sweep's parameters; a run with a
// checkpoint is resumed from it. SIGINT/SIGTERM are passed on to the runs, which checkpoint.
#include "sweep_command.hpp"

#include <fcntl.h>
#include <sched.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "grancorr/formats/version.hpp"
#include "grancorr/sim/sweep.hpp"
#include "grancorr/support/child_process.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/progress_line.hpp"

namespace grancorr::sim {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void bad_input(const std::string& what) { throw std::invalid_argument(what); }

// Per-run result codes, shared across ranks by an element-wise max (a rank leaves the runs it
// does not own at `unknown`).
enum : int { unknown = -1, pending = 0, done = 1, failed = 2 };

struct Run {
  SweepPoint point;
  RunOptions options;            // the child's options (output, ν, e, μ set)
  formats::Parameters expected;  // what the finished file must hold
  std::string name, log, checkpoint;
  int status = pending;
  int code = INT_MIN;  // child's exit code, or -signal when it was killed
};

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// Why a run failed, from its exit code and its log (so rank 0 can say it for every rank's runs).
std::string failure_message(const Run& r) {
  const std::string tail = last_line(r.log);
  const std::string where = fmt::format("see {}", fs::path(r.log).filename().string());
  if (r.code == INT_MIN) return "not finished";
  if (r.code < 0) return fmt::format("killed by signal {}; {}", -r.code, where);
  if (r.code == 0) return fmt::format("finished, but the file is not the expected run; {}", where);
  return fmt::format("exit code {}: {}", r.code, tail.empty() ? where : tail);
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The cores this process may run on (a batch scheduler's allocation, taskset), not all of the node's.
int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The sweep's lock, DIR/.sweep.lock, held by flock on a descriptor that the runs inherit: a new
// sweep waits until the runs of a killed one (told to stop by PR_SET_PDEATHSIG) have checkpointed.
int take_lock(const fs::path& dir) {
  const std::string path = (dir / ".sweep.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) bad_input(fmt::format("{}: cannot create the sweep's lock", path));
  for (int tries = 0; ::flock(fd, LOCK_EX | LOCK_NB) != 0; ++tries) {
    if (tries == 0)
      std::fprintf(stderr, "grancorr-sim: sweep: %s is held by another sweep or its runs; waiting\n", path.c_str());
    if (tries >= 300) bad_input(fmt::format("{}: still held after 30 s (another sweep in this directory?)", path));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return fd;
}

class Launcher {
 public:
  Launcher(int rank, int size) : exe_(fs::read_symlink("/proc/self/exe").string()), rank_(rank), size_(size) {}

  // Starts the run as a child process with stdout/stderr appended to its log.
  support::Child start(const Run& r) const {
    RunOptions o = r.options;
    o.quiet = true;
    o.resume = fs::exists(r.checkpoint);
    std::vector<std::string> args{exe_, "run"};
    for (auto& a : run_arguments(o)) args.push_back(std::move(a));
    {
      std::ofstream log(r.log, std::ios::app);
      log << "# " << now_text() << " rank " << rank_ << " of " << size_ << (o.resume ? " resuming:" : " starting:");
      for (const auto& a : args) log << ' ' << (a.find(' ') == std::string::npos ? a : "'" + a + "'");
      log << '\n';
    }
    support::ChildSetup setup;
    setup.death_signal = SIGTERM;  // a killed sweep's runs checkpoint and stop
    setup.output = r.log;
    return support::start_exec(args, setup);
  }

 private:
  std::string exe_;
  int rank_, size_;
};

// The progress line's text: runs done, failed, the running ones, ETA.
std::string progress_text(std::size_t done, std::size_t total, std::size_t failed, std::size_t queued,
                          const std::vector<std::size_t>& running, const std::vector<Run>& runs, double mean_seconds,
                          int jobs) {
  std::string names;
  for (const std::size_t i : running) names += (names.empty() ? "" : " ") + fs::path(runs[i].name).stem().string();
  if (names.size() > 60) names = names.substr(0, 57) + "...";
  // From the mean duration of the runs finished so far: "?" until one has.
  std::string eta = "?";
  if (mean_seconds > 0.0) {
    const auto s =
        static_cast<long long>(mean_seconds * static_cast<double>(queued + running.size()) / static_cast<double>(jobs));
    eta = s < 60 ? fmt::format("{} s", s) : fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  }
  return fmt::format("sweep: {}/{} done, {} failed, running {} [{}], ETA {}", done, total, failed, running.size(),
                     names, eta);
}

formats::SweepManifest make_manifest(const std::vector<Run>& runs, const std::string& command_line,
                                     const RunOptions& shared) {
  using formats::SweepRunStatus;
  formats::SweepManifest m;
  for (const Run& r : runs)
    m.runs.push_back({r.name, r.point,
                      r.status == done     ? SweepRunStatus::done
                      : r.status == failed ? SweepRunStatus::failed
                                           : SweepRunStatus::pending,
                      r.status == failed ? failure_message(r) : std::string()});
  m.provenance = {{"command_line", command_line},
                  {"grancorr_version", std::string(formats::version())},
                  {"grancorr_revision", std::string(formats::source_revision())},
                  {"written", now_text()}};
  const std::vector<std::string> a = run_arguments(shared);
  std::string args;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] == "--output") {
      ++k;  // each run's own
      continue;
    }
    args += (args.empty() ? "" : " ") + a[k];
  }
  m.provenance["run_options"] = args;
  return m;
}

}  // namespace

void add_sweep_options(CLI::App& cmd, SweepOptions& o) {
  // CLI11 would read an empty item ("--nu ''" or "0.7,,0.8") as 0.
  const CLI::Validator no_empty_item(
      [](const std::string& s) { return s.empty() ? std::string("empty item in the list") : std::string(); }, "", "");
  cmd.add_option("--nu", o.nu, "packing fractions, comma-separated, each in (0, 0.84]")
      ->required()
      ->delimiter(',')
      ->check(no_empty_item);
  cmd.add_option("--e", o.e, "normal restitutions, comma-separated, each in [0, 1]")
      ->required()
      ->delimiter(',')
      ->check(no_empty_item);
  cmd.add_option("--mu", o.mu, "friction coefficients, comma-separated, each >= 0 [default 0]")
      ->delimiter(',')
      ->check(no_empty_item);
  cmd.add_option("--out", o.out,
                 "directory of the runs (created if missing): DIR/nu<nu>_e<e>_mu<mu>.h5, their .log, and the "
                 "manifest DIR/sweep.json")
      ->required();
  cmd.add_option("-j,--jobs", o.jobs,
                 "runs at once on this machine [default: the cores this process may use; 1 per rank under mpirun]");
  cmd.add_flag("-q,--quiet", o.quiet, "no progress line");
  add_run_options(cmd, o.shared, RunOptionSet::sweep_shared);
}

int run_sweep(const SweepOptions& o, const std::string& command_line) {
  // Everything that can reject the input runs before any rank joins MPI or any run starts.
  const std::vector<SweepPoint> grid = expand_grid(o.nu, o.e, o.mu);
  // Without MPI every rank would do every run, all at once, into the same files.
  if (const support::LaunchInfo l = support::launch_info();
      l.under_mpirun && l.size > 1 && !support::MpiWorld::built_with_mpi())
    bad_input(
        "started by mpirun, but this grancorr-sim was built without MPI (GRANCORR_WITH_MPI=OFF or no "
        "OpenMPI found): run the sweep without mpirun, with -j");
  validate_recording(o.shared);
  if (o.jobs && *o.jobs < 1) bad_input(fmt::format("--jobs = {}: must be >= 1", *o.jobs));
  if (o.out.empty()) bad_input("--out: empty directory name");
  const fs::path dir(o.out);
  std::error_code ec;

  std::vector<Run> runs;
  for (const SweepPoint& p : grid) {
    Run r;
    r.point = p;
    r.name = run_file_name(p);
    r.options = o.shared;
    r.options.nu = p.nu;
    r.options.e = p.e;
    r.options.mu = p.mu;
    r.options.output = (dir / r.name).string();
    r.log = (dir / fs::path(r.name).replace_extension(".log")).string();
    r.checkpoint = r.options.output + ".ckpt";
    try {
      r.expected = run_parameters(build_scene(r.options), r.options);
    } catch (const std::invalid_argument& e) {
      bad_input(fmt::format("run {}: {}", r.name, e.what()));
    }
    runs.push_back(std::move(r));
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) bad_input(fmt::format("--out {}: cannot create the directory", o.out));
  if (::access(dir.c_str(), W_OK) != 0) bad_input(fmt::format("--out {}: directory is not writable", o.out));

  const support::LaunchInfo launch = support::launch_info();
  const bool leader = launch.rank == 0;
  const std::string manifest_path = (dir / "sweep.json").string();
  // The lock first: the runs of a killed sweep may still be finishing their files.
  const int lock = leader ? take_lock(dir) : -1;
  for (Run& r : runs) {
    if (const auto why = check_run_file(r.options.output, r.expected, r.options.frames)) {
      if (!why->empty()) bad_input(*why + "; remove it or use another --out");
      r.status = done;
      // Killed between run's rename and its checkpoint's removal: the checkpoint is stale.
      if (leader) fs::remove(r.checkpoint, ec);
    }
  }
  if (leader) formats::write_sweep_manifest(manifest_path, make_manifest(runs, command_line, o.shared));

  const support::MpiWorld world(nullptr, nullptr);  // MPI_Init when built with MPI and started by mpirun
  try {
    const int jobs = o.jobs.value_or(launch.under_mpirun ? 1 : usable_cores());
    std::deque<std::size_t> queue;
    for (const std::size_t i : runs_of_rank(runs.size(), world.rank(), world.size()))
      if (runs[i].status != done) queue.push_back(i);

    support::catch_stop_signals();  // passed on to the runs, which checkpoint

    const Launcher launcher(world.rank(), world.size());
    std::map<std::size_t, std::chrono::steady_clock::time_point> started;
    double seconds_sum = 0.0;
    std::size_t timed = 0, n_done = 0, n_failed = 0;
    for (const Run& r : runs) n_done += r.status == done;
    support::ProgressLine progress(!o.quiet && world.rank() == 0);
    support::ChildLoop loop;
    loop.jobs = jobs;
    loop.forward_stop_signals = true;
    loop.start = [&](std::size_t i) {
      started[i] = std::chrono::steady_clock::now();
      return launcher.start(runs[i]);
    };
    loop.ended = [&](std::size_t i, const support::ChildExit& exit, support::Child&) {
      Run& r = runs[i];
      r.code = exit.code_or_minus_signal();
      if (r.code == 0 && check_run_file(r.options.output, r.expected, r.options.frames) == std::string()) {
        r.status = done;
        ++n_done;
        seconds_sum += std::chrono::duration<double>(std::chrono::steady_clock::now() - started[i]).count();
        ++timed;
      } else if (exit.interrupted()) {
        r.status = pending;  // checkpointed on the signal: its checkpoint is resumed by the next sweep
      } else {
        r.status = failed;
        ++n_failed;
      }
      started.erase(i);
      // Alone, the manifest follows every run; under MPI rank 0 writes it at the end.
      if (world.size() == 1) formats::write_sweep_manifest(manifest_path, make_manifest(runs, command_line, o.shared));
    };
    loop.waiting = [&](const std::vector<std::size_t>& running, std::size_t queued) {
      if (progress.due())
        progress.show(progress_text(n_done, runs.size(), n_failed, queued, running, runs,
                                    timed ? seconds_sum / static_cast<double>(timed) : 0.0, jobs));
    };
    support::run_children(std::move(queue), loop);
    progress.end();

    std::vector<int> shared(2 * runs.size() + 1, unknown);
    for (std::size_t i = 0; i < runs.size(); ++i) shared[2 * i + 1] = INT_MIN;  // codes: another rank's win
    for (const std::size_t i : runs_of_rank(runs.size(), world.rank(), world.size())) {
      shared[2 * i] = runs[i].status;
      shared[2 * i + 1] = runs[i].code;
    }
    shared.back() = support::stop_signal();
    shared = world.all_max(std::move(shared));  // also the barrier before rank 0 writes the manifest
    std::size_t n_pending = 0;
    n_done = n_failed = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      runs[i].status = shared[2 * i];
      runs[i].code = shared[2 * i + 1];
      n_done += runs[i].status == done;
      n_failed += runs[i].status == failed;
      n_pending += runs[i].status == pending;
    }
    const int signal = shared.back();
    if (world.rank() == 0) {
      formats::write_sweep_manifest(manifest_path, make_manifest(runs, command_line, o.shared));
      std::printf("grancorr-sim sweep: %s: %zu runs: %zu done, %zu failed, %zu pending; manifest %s\n", o.out.c_str(),
                  runs.size(), n_done, n_failed, n_pending, manifest_path.c_str());
      for (const Run& r : runs)
        if (r.status == failed)
          std::fprintf(stderr, "grancorr-sim: sweep: %s failed: %s\n", r.name.c_str(), failure_message(r).c_str());
    }
    if (lock >= 0) ::close(lock);
    if (signal != 0) {
      if (world.rank() == 0)
        std::fprintf(stderr, "grancorr-sim: sweep interrupted; %zu runs pending (the same command resumes them)\n",
                     n_pending);
      return 128 + signal;
    }
    if (n_failed > 0 || n_pending > 0) {
      if (world.rank() == 0)
        std::fprintf(stderr, "grancorr-sim: sweep: %zu of %zu runs failed%s (see %s)\n", n_failed + n_pending,
                     runs.size(), n_pending ? fmt::format(" or were interrupted ({})", n_pending).c_str() : "",
                     manifest_path.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    if (world.size() == 1) throw;
    std::fprintf(stderr, "grancorr-sim: rank %d: %s\n", world.rank(), e.what());
    world.abort(1);
  }
}

}  // namespace grancorr::sim
