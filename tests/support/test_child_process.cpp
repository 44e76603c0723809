// Child processes: exit codes and signals as the sweep and the batch read them, output into a
// log, a result pipe, the loop's limit of children at once, a stop signal passed on to the
// children, and PR_SET_PDEATHSIG (a parent's death ends its children).
#include <catch2/catch.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/temp_dir.hpp"
#include "grancorr/support/child_process.hpp"

using namespace grancorr::support;

namespace {
ChildExit wait_for(const Child& c) {
  ChildExit e;
  int status = 0;
  REQUIRE(::waitpid(c.pid(), &status, 0) == c.pid());
  if (WIFSIGNALED(status))
    e.signal = WTERMSIG(status);
  else
    e.code = WEXITSTATUS(status);
  return e;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> sh(const std::string& script) { return {"/bin/sh", "-c", script}; }

// Whether process pid has ended (gone, or a zombie that nobody reaped yet).
bool ended(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string line;
  std::getline(stat, line);
  const auto close = line.rfind(')');
  return close == std::string::npos || line.size() < close + 3 || line[close + 2] == 'Z' || line[close + 2] == 'X';
}
}  // namespace

TEST_CASE("child exits: code, signal, interrupted (the sweep's and the batch's reading)", "[support][child]") {
  CHECK(wait_for(start_exec(sh("exit 3"), {})).code == 3);
  const ChildExit killed = wait_for(start_exec(sh("kill -9 $$"), {}));
  CHECK(killed.signal == SIGKILL);
  CHECK_FALSE(killed.exited());
  CHECK(killed.code_or_minus_signal() == -SIGKILL);
  CHECK_FALSE(killed.interrupted());
  CHECK(wait_for(start_exec(sh("kill -TERM $$"), {})).interrupted());  // ended by the signal
  CHECK(wait_for(start_exec(sh("exit 130"), {})).interrupted());       // caught SIGINT, stopped cleanly
  CHECK(wait_for(start_exec(sh("exit 143"), {})).interrupted());       // caught SIGTERM
  CHECK_FALSE(wait_for(start_exec(sh("exit 1"), {})).interrupted());
  CHECK(ChildExit{}.code_or_minus_signal() == 0);
}

TEST_CASE("exec: output appended to the log, a failed exec is exit code 127", "[support][child]") {
  grancorr::test::TempDir dir;
  const std::string log = dir.file("run.log");
  { std::ofstream(log) << "# header\n"; }
  ChildSetup s;
  s.output = log;
  CHECK(wait_for(start_exec(sh("echo out; echo err >&2"), s)).code == 0);
  CHECK(slurp(log) == "# header\nout\nerr\n");
  const ChildExit e = wait_for(start_exec({dir.file("no-such-program")}, s));
  CHECK(e.code == 127);
  CHECK(slurp(log).find("cannot execute") != std::string::npos);
}

TEST_CASE("forked: the body's result through the pipe, its return value as exit code", "[support][child]") {
  ChildSetup s;
  s.result_pipe = true;
  s.death_signal = SIGKILL;
  Child c = start_forked(
      [](int fd) {
        const std::string msg = "computed\tall fine";
        return ::write(fd, msg.data(), msg.size()) == static_cast<ssize_t>(msg.size()) ? 0 : 3;
      },
      s);
  CHECK(wait_for(c).code == 0);
  CHECK(c.read_result() == "computed\tall fine");
  CHECK(c.read_result().empty());  // read once, then closed
  // An exception never leaves the child's body (exit code 70); no pipe: fd −1.
  Child t = start_forked(
      [](int fd) -> int {
        if (fd != -1) return 1;
        throw std::runtime_error("boom");
      },
      {});
  CHECK(wait_for(t).code == 70);
}

TEST_CASE("the loop: every job once, never more than `jobs` children at once", "[support][child]") {
  std::deque<std::size_t> queue{0, 1, 2, 3, 4};
  std::vector<int> codes(5, -1);
  int running = 0, most = 0, polls = 0;
  ChildLoop loop;
  loop.jobs = 2;
  loop.poll = std::chrono::milliseconds(5);
  loop.start = [&](std::size_t i) {
    most = std::max(most, ++running);
    return start_exec(sh("sleep 0.1; exit " + std::to_string(10 + i)), {});
  };
  loop.ended = [&](std::size_t i, const ChildExit& e, Child&) {
    --running;
    codes[i] = e.code;
  };
  loop.waiting = [&](const std::vector<std::size_t>& r, std::size_t queued) {
    ++polls;
    CHECK(r.size() <= 2);
    CHECK(r.size() + queued <= 5);
  };
  run_children(queue, loop);
  CHECK(codes == std::vector<int>{10, 11, 12, 13, 14});
  CHECK(most == 2);
  CHECK(running == 0);
  CHECK(polls > 0);
}

TEST_CASE("the loop: a stop signal starts no more jobs and is passed on to the running ones", "[support][child]") {
  catch_stop_signals();
  std::vector<std::size_t> started;
  std::vector<ChildExit> exits;
  ChildLoop loop;
  loop.jobs = 2;
  loop.poll = std::chrono::milliseconds(5);
  loop.forward_stop_signals = true;
  loop.start = [&](std::size_t i) {
    started.push_back(i);
    return start_exec({"/bin/sleep", "20"}, {});
  };
  loop.ended = [&](std::size_t, const ChildExit& e, Child&) { exits.push_back(e); };
  bool raised = false;
  loop.waiting = [&](const std::vector<std::size_t>&, std::size_t) {
    if (!raised) ::raise(SIGTERM);  // caught: this process goes on
    raised = true;
  };
  const auto t0 = std::chrono::steady_clock::now();
  run_children({0, 1, 2, 3}, loop);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
  CHECK(stop_signal() == SIGTERM);
  CHECK(started == std::vector<std::size_t>{0, 1});
  REQUIRE(exits.size() == 2);
  for (const auto& e : exits) {
    CHECK(e.signal == SIGTERM);
    CHECK(e.interrupted());
  }
}

TEST_CASE("PR_SET_PDEATHSIG: a child ends when its parent dies", "[support][child]") {
  // A forked parent starts `sleep 30` and dies at once; the sleeper gets SIGTERM.
  ChildSetup s;
  s.result_pipe = true;
  Child parent = start_forked(
      [](int fd) {
        Child sleeper = start_exec({"/bin/sleep", "30"}, {});
        const pid_t pid = sleeper.pid();
        return ::write(fd, &pid, sizeof pid) == static_cast<ssize_t>(sizeof pid) ? 0 : 1;
      },
      s);
  REQUIRE(wait_for(parent).code == 0);
  const std::string r = parent.read_result();
  REQUIRE(r.size() == sizeof(pid_t));
  pid_t sleeper = 0;
  std::copy(r.begin(), r.end(), reinterpret_cast<char*>(&sleeper));
  const auto t0 = std::chrono::steady_clock::now();
  while (!ended(sleeper) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(ended(sleeper));
  if (!ended(sleeper)) ::kill(sleeper, SIGKILL);
}
