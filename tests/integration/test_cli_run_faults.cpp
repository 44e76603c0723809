// grancorr-sim run under faults: SIGKILL at chosen moments (the GRANCORR_TEST_KILL_AT hook,
// sim/src/test_kill.hpp) then --resume, a live writer, other recording options on resume, bad
// outputs and impossible options refused before any work, a full disk (RLIMIT_FSIZE).
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/same_trajectory.hpp"
#include "common/temp_dir.hpp"

using namespace grancorr;
using namespace grancorr::test;
namespace fs = std::filesystem;

namespace {

const std::string exe = GRANCORR_SIM_EXE;

// 150 grains, warm-up 100 steps (strain 0.2, dt 0.002), frames at steps 104, 108, ..., 180,
// checkpoints at 30, 60, ..., 180: about 0.2 s a run.
// dt given: the fault points below are step numbers of this schedule, not of the default dt.
const std::string scene_without_dt = " -N 150 --packing-fraction 0.72 --friction 0.2 --seed 5 --checkpoint-every 30";
const std::string scene = scene_without_dt + " --dt 0.002";
const std::string recording = " --warmup-strain 0.2 --frames 20 --record-every 4";

struct Result {
  int code = 0;  // exit code, or -signal
  std::string out, err;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `grancorr-sim run -q ARGS` as a child (fork + exec through sh), with GRANCORR_TEST_KILL_AT set
// when `kill_at` is given and its file size limited to `fsize` bytes (SIGXFSZ ignored, so writes
// beyond fail with EFBIG as on a full disk). Its output goes to files beside `capture`.
Result sim_run(const std::string& args, const std::string& capture, const std::string& kill_at = "",
               rlim_t fsize = RLIM_INFINITY) {
  const std::string out = capture + ".out", err = capture + ".err";
  const pid_t pid = fork();
  if (pid == 0) {
    if (!kill_at.empty()) setenv("GRANCORR_TEST_KILL_AT", kill_at.c_str(), 1);
    if (fsize != RLIM_INFINITY) {
      signal(SIGXFSZ, SIG_IGN);  // ignored stays ignored across exec
      const rlimit lim{fsize, fsize};
      setrlimit(RLIMIT_FSIZE, &lim);
    }
    const std::string cmd = "exec " + exe + " run -q " + args + " > " + out + " 2> " + err;
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& f : fs::directory_iterator(dir)) v.push_back(f.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// A finished run (full.h5) and the same run killed at `kill_at` (cut.h5.part and its checkpoint).
struct KilledRun {
  TempDir tmp;
  std::string full = tmp.file("full.h5"), cut = tmp.file("cut.h5"), log = tmp.file("log");
  explicit KilledRun(const std::string& kill_at) {
    REQUIRE(sim_run(scene + recording + " -o " + full, log).code == 0);
    REQUIRE(sim_run(scene + recording + " -o " + cut, log, kill_at).code == -SIGKILL);
  }
};

}  // namespace

TEST_CASE("run: killed with SIGKILL at any moment, --resume gives the uninterrupted file", "[integration][run]") {
  TempDir tmp;
  const fs::path dir = tmp.path() / "runs";
  fs::create_directories(dir);
  const std::string full = (dir / "full.h5").string(), cut = (dir / "cut.h5").string();
  const std::string log = tmp.file("log");
  REQUIRE(sim_run(scene + recording + " -o " + full, log).code == 0);
  // Each moment: what it tests.
  const std::vector<std::vector<std::string>> kills = {
      {"step@75"},         // warm-up, after the checkpoint of step 60 (no .part yet)
      {"part-created"},    // the .part just laid out (step 104); the checkpoint of step 90 has no frame
      {"step@133"},        // recording: 8 frames written, 5 in the checkpoint of step 120
      {"step@170"},        // 17 frames, the first 16 flushed: rows beyond the checkpoint's 12 on disk
      {"checkpoint@150"},  // during a checkpoint's write: its temporary is left, the previous one used
      {"renamed"},         // between the final rename and the checkpoint's removal
      {"step@133", "step@170", "step@177"},  // killed again while resuming, twice
  };
  for (const auto& moments : kills) {
    INFO("killed at " << moments.front() << " (" << moments.size() << " kills)");
    std::string args = scene + recording + " -o " + cut;
    for (std::size_t k = 0; k < moments.size(); ++k) {
      const Result killed = sim_run(args + (k > 0 ? " --resume" : ""), log, moments[k]);
      REQUIRE(killed.code == -SIGKILL);
      CHECK(fs::exists(cut + ".ckpt"));
    }
    const Result r = sim_run(args + " --resume", log);
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.err.empty());
    if (moments.front() == "renamed") CHECK_THAT(r.out, Catch::Contains("already complete"));
    check_same_trajectory(full, cut);
    // No lock, checkpoint, temporary or .part left.
    CHECK(listing(dir) == std::vector<std::string>{"cut.h5", "full.h5"});
    fs::remove(cut);
  }
}

TEST_CASE("run: an empty .part left by a kill at its creation is laid out again when no frame is needed",
          "[integration][run]") {
  const KilledRun k("part-created");
  const std::string &full = k.full, &cut = k.cut, &log = k.log;
  // What a kill right after H5Fcreate leaves: a 0-byte .part (the checkpoint of step 90 has 0 frames).
  fs::resize_file(cut + ".part", 0);
  const Result r = sim_run(scene + recording + " -o " + cut + " --resume", log);
  INFO(r.err);
  REQUIRE(r.code == 0);
  check_same_trajectory(full, cut);
}

TEST_CASE("run: --resume refuses while a writer of the output is alive", "[integration][run]") {
  const KilledRun k("step@133");
  const std::string &full = k.full, &cut = k.cut, &log = k.log;
  {
    // A live writer holds OUTPUT.lock (flock): held here, as a running grancorr-sim would.
    const int fd = ::open((cut + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
    const Result busy = sim_run(scene + recording + " -o " + cut + " --resume", log);
    CHECK(busy.code == 2);
    CHECK(lines(busy.err) == 1);
    CHECK_THAT(busy.err, Catch::Contains("cut.h5.lock") && Catch::Contains("another grancorr-sim run"));
    // A fresh run to the same output is refused too, before touching the live writer's files.
    CHECK(sim_run(scene + recording + " -o " + cut, log).code == 2);
    CHECK(fs::exists(cut + ".part"));
    CHECK(fs::exists(cut + ".ckpt"));
    ::close(fd);
  }
  REQUIRE(sim_run(scene + recording + " -o " + cut + " --resume", log).code == 0);
  check_same_trajectory(full, cut);
}

TEST_CASE("run: --resume refuses recording options other than the checkpoint's, naming the option",
          "[integration][run]") {
  const KilledRun k("step@133");
  const std::string &full = k.full, &cut = k.cut, &log = k.log;
  const std::vector<std::pair<std::string, std::string>> other = {
      {"--record-every", " --warmup-strain 0.2 --frames 20 --record-every 2"},
      {"--warmup-strain", " --warmup-strain 3 --frames 20 --record-every 4"},
      {"--frames", " --warmup-strain 0.2 --frames 25 --record-every 4"},
      {"--elements", recording + " --elements velocity,force"},
      {"--float32", recording + " --float32"},
      {"--compression", recording + " --compression 1"},
  };
  for (const auto& [option, rec] : other) {
    INFO(option);
    const Result r = sim_run(scene + rec + " -o " + cut + " --resume", log);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::Contains("cut.h5.ckpt") && Catch::Contains(option));
    CHECK(fs::exists(cut + ".part"));
    CHECK(fs::exists(cut + ".ckpt"));
  }
  // Another scene is refused naming the keys and both values (auto resolves to nncg with friction).
  const std::vector<std::pair<std::string, std::vector<std::string>>> scenes = {
      {" --solver pgs", {"solver.method: checkpoint \"nncg\", this command \"pgs\""}},
      {" -e 0.25", {"restitution_normal: checkpoint 0.5, this command 0.25"}},
  };
  for (const auto& [change, words] : scenes) {
    INFO(change);
    const Result r = sim_run(scene + change + recording + " -o " + cut + " --resume", log);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    for (const auto& w : words) CHECK_THAT(r.err, Catch::Contains(w));
    CHECK(fs::exists(cut + ".ckpt"));
  }
  // Another thread count may continue the run.
  REQUIRE(sim_run(scene + recording + " --threads 2 -o " + cut + " --resume", log).code == 0);
  check_same_trajectory(full, cut);
}

TEST_CASE("run: bad outputs and impossible options are refused before any work, leaving nothing",
          "[integration][run]") {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  fs::create_directories(dir / "sub");
  const std::string out = (dir / "r.h5").string(), log = tmp.file("log");
  // A long warm-up (8000 steps): an option found bad only after it would cost seconds.
  const std::string slow = scene + " --warmup-strain 16 --frames 2 --record-every 1";
  const std::vector<std::string> bad = {
      slow + " -o /proc/grancorr-test.h5",                           // not creatable (access(W_OK) says yes to root)
      slow + " -o ''",                                               // no file name (would write a hidden .part)
      slow + " -o " + (dir / "sub").string() + "/",                  // a directory
      slow + " -o " + out + " --checkpoint /proc/x.ckpt",            // a checkpoint that cannot be written
      scene + " --warmup-strain inf --frames 2 -o " + out,           // infinite warm-up
      scene + " --warmup-strain 1e300 --frames 2 -o " + out,         // too many steps
      scene + " --frames 0 -o " + out,                               // a file of no frames is no trajectory
      scene + " --config " + (dir / "sub").string() + " -o " + out,  // a directory as the scene file
      " -N 3000000000 -o " + out,                                    // beyond the 32-bit grain indices
      scene_without_dt + " --dt 1e300 --frames 2 -o " + out,         // blows up at the first step: never a NaN frame
  };
  for (const auto& args : bad) {
    INFO(args);
    const Result r = sim_run(args, log);
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(listing(dir) == std::vector<std::string>{"sub"});
    CHECK(fs::is_empty(dir / "sub"));
  }
  const Result blowup = sim_run(scene_without_dt + " --dt 1e300 --frames 2 -o " + out, log);
  CHECK_THAT(blowup.err, Catch::Contains("step 1:") && Catch::Contains("no longer finite"));
}

TEST_CASE("run: a full disk (RLIMIT_FSIZE) stops the run with one line and exit 2; it resumes from its checkpoint",
          "[integration][run]") {
  TempDir tmp;
  const fs::path dir = tmp.path() / "disk";
  fs::create_directories(dir);
  const std::string full = (dir / "full.h5").string(), out = (dir / "out.h5").string(), log = tmp.file("log");
  REQUIRE(sim_run(scene + recording + " -o " + full, log).code == 0);
  // An earlier result under the output's name stays as it was until the run is complete.
  fs::copy_file(full, out);
  const auto full_size = fs::file_size(full);
  SECTION("before the first checkpoint (about 19 KB) nothing can be resumed: the .part goes") {
    const Result r = sim_run(scene + recording + " -o " + out, log, "", 4096);
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK_THAT(r.err, Catch::Contains("out.h5"));
    CHECK(listing(dir) == std::vector<std::string>{"full.h5", "out.h5"});
    check_same_trajectory(full, out);
  }
  SECTION("late in the recording, after checkpoints: the .part and checkpoint stay, and --resume finishes it") {
    // Limits at 1/2, 3/4 and 9/10 of the finished file fail in different writes (a frame's data,
    // its step, a checkpoint, the final flush); each must leave a resumable state.
    for (const rlim_t limit : {static_cast<rlim_t>(full_size / 2), static_cast<rlim_t>(full_size * 3 / 4),
                               static_cast<rlim_t>(full_size * 9 / 10)}) {
      INFO("file size limit " << limit << " bytes");
      fs::remove(out);
      fs::copy_file(full, out);
      const Result r = sim_run(scene + recording + " -o " + out, log, "", limit);
      INFO(r.err);
      REQUIRE(r.code == 2);
      CHECK(lines(r.err) == 1);
      CHECK_THAT(r.err, Catch::Contains("--resume"));
      CHECK(listing(dir) == std::vector<std::string>{"full.h5", "out.h5", "out.h5.ckpt", "out.h5.part"});
      check_same_trajectory(full, out);  // the earlier result is untouched
      const Result resumed = sim_run(scene + recording + " -o " + out + " --resume", log);
      INFO(resumed.err);
      REQUIRE(resumed.code == 0);
      CHECK(listing(dir) == std::vector<std::string>{"full.h5", "out.h5"});
      check_same_trajectory(full, out);
    }
  }
}
