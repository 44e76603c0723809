// grancorr-sim sweep end to end: files equal to the same `run` invocations, a second sweep
// skipping everything, bad grids, resuming after SIGTERM and SIGKILL (of the sweep or of its
// runs), a failing run.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/sweep_manifest.hpp"
#include "grancorr/sim/sweep.hpp"
#include "test_cli_sweep_support.hpp"

using namespace grancorr;
using namespace grancorr::test;
namespace fs = std::filesystem;

namespace {

std::string sweep_command(const std::string& dir, const std::string& extra = "") {
  return sim_exe + " sweep" + sweep_grid + sweep_common + " --out " + dir + extra;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& word) {
  std::size_t n = 0;
  for (auto p = text.find(word); p != std::string::npos; p = text.find(word, p + 1)) ++n;
  return n;
}

bool any_checkpoint(const fs::path& dir) {
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(dir, ec))
    if (f.path().extension() == ".ckpt") return true;
  return false;
}

// Starts the sweep through the shell (output discarded) and returns the shell's pid, which exec's
// the sweep ("exec" below), so signals reach grancorr-sim itself.
pid_t spawn(const std::string& command) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + command + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Starts a sweep, waits until one of its runs has written a checkpoint, then sends `sig`.
int interrupted_sweep(const fs::path& dir, int sig) {
  const pid_t pid = spawn(sweep_command(dir.string(), " -j 2"));
  REQUIRE(pid > 0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!any_checkpoint(dir) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  REQUIRE(any_checkpoint(dir));
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace

TEST_CASE("sweep: a 2x2 grid gives the files of the same grancorr-sim run invocations and a second sweep skips all",
          "[integration][sweep]") {
  TempDir tmp;
  const std::string dir = tmp.file("grid");
  const auto r = run_command(sweep_command(dir, " -j 2"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const formats::SweepManifest m = formats::read_sweep_manifest(dir + "/sweep.json");
  REQUIRE(m.runs.size() == 4);
  const sim::SweepPoint points[] = {{0.70, 0.5, 0.0}, {0.70, 0.5, 0.3}, {0.76, 0.5, 0.0}, {0.76, 0.5, 0.3}};
  for (int i = 0; i < 4; ++i) {
    CHECK(m.runs[i].path == sweep_names[i]);  // relative to the manifest's directory
    CHECK(m.runs[i].point == points[i]);
    CHECK(m.runs[i].status == formats::SweepRunStatus::done);
    const std::string ref = tmp.file("ref" + std::to_string(i) + ".h5");
    const auto p = points[i];
    REQUIRE(run_command(sim_exe + " run" + sweep_common + " --packing-fraction " + std::to_string(p.nu) + " -e " +
                        std::to_string(p.e) + " --friction " + std::to_string(p.mu) + " -o " + ref)
                .exit_code == 0);
    check_same_run(dir + "/" + sweep_names[i], ref);
    CHECK_FALSE(fs::exists(dir + "/" + sweep_names[i] + ".ckpt"));
  }
  std::vector<fs::file_time_type> times;
  for (const char* n : sweep_names) times.push_back(fs::last_write_time(dir + "/" + n));
  const auto again = run_command(sweep_command(dir));
  INFO(again.output);
  CHECK(again.exit_code == 0);
  CHECK_THAT(again.output, Catch::Contains("4 done, 0 failed, 0 pending"));
  for (int i = 0; i < 4; ++i) {
    CHECK(fs::last_write_time(dir + "/" + sweep_names[i]) == times[i]);
    const std::string log = fs::path(dir + "/" + sweep_names[i]).replace_extension(".log").string();
    CHECK(count(read_text(log), " starting: ") == 1);  // run once, by the first sweep
  }
  // Other options would make other runs: refused, not mixed in.
  const auto other = run_command(sweep_command(dir, " --seed 5"));
  CHECK(other.exit_code == 2);
  CHECK_THAT(other.output, Catch::Contains("seed"));
}

TEST_CASE("sweep: bad grids and options exit 2 before any work", "[integration][sweep]") {
  TempDir tmp;
  const std::string dir = tmp.file("bad");
  const std::string small = " -q -N 100 --frames 2 --record-every 2 --warmup-strain 0 --out " + dir;
  for (const std::string bad :
       {"--nu 0.7,0.9 --e 0.5", "--nu '' --e 0.5", "--nu 0.7 --e 1.5", "--nu 0.7 --e 0.5 --mu -1",
        "--nu 0.7,0.7 --e 0.5", "--nu 0.7 --e 0.5 --jobs 0", "--e 0.5", "--nu 0.7 --e 0.5 --frames -1",
        "--nu 0.7 --e 0.5 --bogus", "--nu 0.7 --e 0.5 --config /nonexistent.toml"}) {
    INFO(bad);
    const auto r = run_command(sim_exe + " sweep " + bad + small);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_FALSE(fs::exists(dir));
  }
  CHECK(run_command(sim_exe + " sweep --nu 0.7 --e 0.5 --out /proc/no/such/dir").exit_code == 2);
}

TEST_CASE("sweep: killed with SIGTERM or SIGKILL, it resumes from the runs' checkpoints to the same files",
          "[integration][sweep]") {
  TempDir tmp;
  const std::string ref = tmp.file("ref");
  REQUIRE(run_command(sweep_command(ref, " -j 2")).exit_code == 0);
  for (const int sig : {SIGTERM, SIGKILL}) {
    INFO("signal " << sig);
    const fs::path dir = tmp.path() / ("killed" + std::to_string(sig));
    const int code = interrupted_sweep(dir, sig);
    if (sig == SIGTERM) {
      // The sweep passed the signal on, its runs checkpointed, and it said so in the manifest.
      CHECK(code == 128 + SIGTERM);
      const formats::SweepManifest m = formats::read_sweep_manifest((dir / "sweep.json").string());
      REQUIRE(m.runs.size() == 4);
      int pending = 0;
      for (const auto& run : m.runs) {
        pending += run.status == formats::SweepRunStatus::pending;
        CHECK(run.status != formats::SweepRunStatus::failed);
        if (run.status == formats::SweepRunStatus::pending) CHECK_FALSE(fs::exists(dir / run.path));
      }
      CHECK(pending >= 1);
      CHECK(any_checkpoint(dir));
    } else {
      CHECK(code == -SIGKILL);  // its runs get SIGTERM from the kernel (PR_SET_PDEATHSIG) and checkpoint
    }
    // The next sweep waits for a killed sweep's runs (they hold its lock), then resumes them.
    const auto r = run_command(sweep_command(dir.string(), " -j 2"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    std::size_t resumed = 0;
    for (const char* n : sweep_names) {
      check_same_run(ref + "/" + n, (dir / n).string());
      resumed += count(read_text((dir / n).replace_extension(".log").string()), " resuming: ");
      CHECK_FALSE(fs::exists(dir / (std::string(n) + ".ckpt")));
    }
    CHECK(resumed >= 1);
  }
}

TEST_CASE("sweep: runs killed with SIGKILL are marked failed, and the next sweep resumes them to the same files",
          "[integration][sweep]") {
  TempDir tmp;
  const std::string ref = tmp.file("ref"), dir = tmp.file("killed");
  REQUIRE(run_command(sweep_command(ref, " -j 2")).exit_code == 0);
  // Every run kills itself mid-recording (step 230 of 450; checkpoint of step 220): what an OOM
  // killer or a node failure does to a run, which no signal handler sees.
  const auto killed = run_command("GRANCORR_TEST_KILL_AT=step@230 " + sweep_command(dir, " -j 2"));
  INFO(killed.output);
  CHECK(killed.exit_code == 1);
  for (const auto& run : formats::read_sweep_manifest(dir + "/sweep.json").runs)
    CHECK(run.status == formats::SweepRunStatus::failed);
  const auto r = run_command(sweep_command(dir, " -j 2"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* n : sweep_names) {
    check_same_run(ref + "/" + n, dir + "/" + n);
    CHECK(count(read_text(fs::path(dir + "/" + n).replace_extension(".log").string()), " resuming: ") == 1);
  }
  CHECK_FALSE(any_checkpoint(dir));
}

TEST_CASE("sweep: a failing run is marked failed, the others complete, the exit code says how many",
          "[integration][sweep]") {
  TempDir tmp;
  const std::string dir = tmp.file("fail");
  fs::create_directories(dir);
  // A corrupt checkpoint: the run is resumed from it and fails to read it.
  const std::string bad = dir + "/" + sweep_names[3] + ".ckpt";
  std::ofstream(bad) << "not a checkpoint";
  const auto r = run_command(sweep_command(dir, " -j 2"));
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("1 of 4 runs failed") && Catch::Contains(sweep_names[3]));
  const formats::SweepManifest m = formats::read_sweep_manifest(dir + "/sweep.json");
  REQUIRE(m.runs.size() == 4);
  for (int i = 0; i < 3; ++i) {
    CHECK(m.runs[i].status == formats::SweepRunStatus::done);
    CHECK(fs::exists(dir + "/" + sweep_names[i]));
  }
  CHECK(m.runs[3].status == formats::SweepRunStatus::failed);
  CHECK_THAT(m.runs[3].message, Catch::Contains("exit code 2") && Catch::Contains("checkpoint"));
  CHECK_FALSE(fs::exists(dir + "/" + sweep_names[3]));
  // Once the cause is gone, the next sweep does the failed run only.
  fs::remove(bad);
  const auto again = run_command(sweep_command(dir, " -j 2"));
  INFO(again.output);
  CHECK(again.exit_code == 0);
  CHECK(formats::read_sweep_manifest(dir + "/sweep.json").runs[3].status == formats::SweepRunStatus::done);
  for (int i = 0; i < 4; ++i) {
    const std::string log = fs::path(dir + "/" + sweep_names[i]).replace_extension(".log").string();
    CHECK(count(read_text(log), " starting: ") + count(read_text(log), " resuming: ") == (i == 3 ? 2u : 1u));
  }
}

TEST_CASE("sweep: every shared run option reaches the runs (file parameters and data equal those of run)",
          "[integration][sweep]") {
  TempDir tmp;
  const std::string dir = tmp.file("opts"), ref = tmp.file("ref.h5");
  // Every option a sweep passes on, each away from its default.
  const std::string shared =
      " -q -N 120 --diameter-mean 1.2 --diameter-halfwidth 0.2 --restitution-tangential 0.2"
      " --shear-rate 0.5 --dt 0.003 --seed 9 --initial-temperature 0.2 --skin 0.4 --threads 2"
      " --tolerance 1e-5 --max-iterations 500 --warmup-strain 0.1 --record-every 3 --frames 7"
      " --float32 --compression 3 --elements contacts,observables --author 'A. Person'"
      " --checkpoint-every 11";
  const auto r = run_command(sim_exe + " sweep --nu 0.72 --e 0.3 --mu 0.4 --out " + dir + shared);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(run_command(sim_exe + " run --packing-fraction 0.72 -e 0.3 --friction 0.4 -o " + ref + shared).exit_code ==
          0);
  const formats::TrajectoryReader a(dir + "/nu0.720_e0.30_mu0.40.h5"), b(ref);
  auto pa = a.parameters(), pb = b.parameters();
  CHECK(pa.erase("command_line") == 1);
  pb.erase("command_line");
  CHECK(pa == pb);
  CHECK(a.author() == "A. Person");
  CHECK(a.frames() == 7);
  CHECK_FALSE(a.has(formats::Element::velocity));
  CHECK(a.has(formats::Element::contacts));
  CHECK(a.has(formats::Element::observables));
  for (std::int64_t f = 0; f < 7; ++f) {
    CHECK(a.position(f) == b.position(f));
    CHECK(a.contacts(f).force_tangential == b.contacts(f).force_tangential);
  }
  for (const auto& e : a.elements()) {
    INFO(e.path);
    if (e.path.find("position/value") != std::string::npos) CHECK(e.type == "float32");
  }
}
