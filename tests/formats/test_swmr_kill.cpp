// A writer killed with SIGKILL leaves a file readable up to its last flushed frame, and a file
// being written can be read while the writer runs (SWMR), and reopened to resume.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "formats/random_run.hpp"

using namespace grancorr;

namespace {
constexpr int N = 50;
constexpr int flush_every = 3;

// Child: writes frames forever, flushing every `flush_every`, and reports each flushed count on
// the pipe. It never closes the file: only SIGKILL ends it.
[[noreturn]] void child_writer(const std::string& path, int fd) {
  formats::WriterOptions opt;
  opt.frictional = true;
  opt.flush_interval = 1000000;  // flushes are explicit here, so the test knows exactly which happened
  opt.compression = 1;
  formats::TrajectoryWriter w(path, test::random_run(N), opt);
  for (std::int64_t t = 0;; ++t) {
    w.append(test::random_frame(N, t));
    if ((t + 1) % flush_every == 0) {
      w.flush();
      const auto done = static_cast<int>(t + 1);
      if (write(fd, &done, sizeof done) != static_cast<ssize_t>(sizeof done)) _exit(3);
    }
  }
}
}  // namespace

TEST_CASE("a SIGKILLed writer's file is readable up to the last flushed frame", "[formats][swmr]") {
  test::TempDir dir;
  const auto path = dir.file("killed.h5");
  int fds[2];
  REQUIRE(pipe(fds) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    child_writer(path, fds[1]);
  }
  close(fds[1]);
  int flushed = 0;
  bool read_while_writing = false;
  while (flushed < 30) {
    REQUIRE(read(fds[0], &flushed, sizeof flushed) == static_cast<ssize_t>(sizeof flushed));
    if (flushed == 15) {
      // SWMR: the file opens and reads while the writer goes on.
      formats::TrajectoryReader live(path);
      CHECK(live.frames() >= 15);
      CHECK(live.position(14) == test::random_frame(N, 14).position);
      read_while_writing = true;
    }
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fds[0]);
  CHECK(WIFSIGNALED(status));
  CHECK(read_while_writing);

  {
    formats::TrajectoryReader r(path);
    // At least every flushed frame; frames written after the last flush may or may not be there.
    REQUIRE(r.frames() >= flushed);
    for (std::int64_t t = 0; t < flushed; ++t) {
      const auto f = test::random_frame(N, t);
      REQUIRE(r.steps()[static_cast<std::size_t>(t)] == f.step);
      REQUIRE(r.position(t) == f.position);
      REQUIRE(r.force(t) == f.force);
      REQUIRE(r.contacts(t, true).force_normal == f.force_normal);
    }
  }  // the reader closes the file
  // Resume (D1 of issue 19): the killed writer's open-for-write mark no longer stops a reopen
  // (HDF5 1.10 refused it: "file is already open for write/SWMR write"); the datasets are cut
  // back to the frames kept and the appended ones follow them.
  {
    formats::WriterOptions opt;
    opt.resume = true;
    formats::TrajectoryWriter w(path, opt, 20);
    CHECK(w.frames() == 20);
    for (std::int64_t t = 20; t < 25; ++t) w.append(test::random_frame(N, t));
    w.close();
  }
  formats::TrajectoryReader resumed(path);
  REQUIRE(resumed.frames() == 25);
  for (std::int64_t t = 0; t < 25; ++t) {
    const auto f = test::random_frame(N, t);
    CHECK(resumed.steps()[static_cast<std::size_t>(t)] == f.step);
    CHECK(resumed.position(t) == f.position);
    CHECK(resumed.contacts(t, true).force_normal == f.force_normal);
  }
}
