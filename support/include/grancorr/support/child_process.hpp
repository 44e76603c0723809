#pragma once
// Jobs in child processes, up to N at a time: the sweep runs each grid point as a `grancorr-sim
// run` (fork + exec of the same executable), the batch each run's analyses in a forked child
// (HDF5 here is not thread-safe). A child isolates a crash or a blow-up: it ends one job, not the
// parent. POSIX (Linux: PR_SET_PDEATHSIG).
//
// What a child gets, and why:
//  - PR_SET_PDEATHSIG: the parent's death (killed, crashed) sends the child death_signal, so no
//    orphan keeps writing while a rerun redoes its job (SIGTERM lets a run checkpoint and stop;
//    SIGKILL ends an analysis at once). A parent that died before the call is noticed too.
//  - SIGINT and SIGTERM at their default action: the parent's handler (catch_stop_signals) is
//    not inherited; they stay blocked from before fork until the child is set up, so a stop
//    signal in between is neither swallowed nor lost.
//  - stdout and stderr optionally appended to a file (the run's log), and optionally a pipe
//    back to the parent for a short result (read after the child has ended: keep it below the
//    pipe's 64 KiB, or the child blocks).
// A forked child without exec runs the parent's code: fork only from a single-threaded parent.
//
// The loop (run_children) starts jobs from a queue, up to `jobs` at once, and polls for the
// children's ends (waitpid, with the poll interval): what each job's end means is the caller's,
// from ChildExit. With stop signals caught, the first stop signal starts no more jobs and is
// passed on (SIGTERM) to the running children once; the loop still waits for all of them.
#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <cstddef>
#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace grancorr::support {

// How a child ended.
struct ChildExit {
  int code = 0;    // exit code when it exited (signal == 0)
  int signal = 0;  // the signal that ended it, 0 when it exited

  [[nodiscard]] bool exited() const noexcept { return signal == 0; }
  // The exit code, or −signal when a signal ended it: one int for logs and manifests.
  [[nodiscard]] int code_or_minus_signal() const noexcept { return signal != 0 ? -signal : code; }
  // Ended by SIGINT or SIGTERM, or exited with 128 + either (a child that caught it and
  // stopped cleanly, e.g. a run that checkpointed): interrupted, not failed.
  [[nodiscard]] bool interrupted() const noexcept;
};

struct ChildSetup {
  int death_signal = SIGTERM;  // sent to the child when the parent dies (PR_SET_PDEATHSIG)
  std::string output;          // non-empty: the child's stdout and stderr appended to this file
  bool result_pipe = false;    // a pipe from the child (its write end given to the body) to the parent
};

// A started child: its pid, and the read end of its result pipe (when asked for). Move-only;
// closes the pipe.
class Child {
 public:
  Child() = default;
  Child(pid_t pid, int result_fd) noexcept : pid_(pid), fd_(result_fd) {}
  ~Child();
  Child(Child&& o) noexcept : pid_(o.pid_), fd_(o.fd_) { o.fd_ = -1; }
  Child& operator=(Child&& o) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  // Everything the child wrote into its pipe (until it closed it: call after it has ended).
  [[nodiscard]] std::string read_result();

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
};

// fork + execv(argv[0], argv). An exec failure ends the child with exit code 127 and a line on
// its stderr. Throws std::runtime_error when fork fails.
[[nodiscard]] Child start_exec(const std::vector<std::string>& argv, const ChildSetup& setup);

// fork; the child runs body(result_fd) (result_fd: the pipe's write end, −1 without a pipe) and
// _exits with its return value (an exception escaping body: exit code 70). Throws
// std::runtime_error when fork or pipe fails.
[[nodiscard]] Child start_forked(const std::function<int(int result_fd)>& body, const ChildSetup& setup);

// SIGINT and SIGTERM, from now on for the whole process, set a flag instead of ending it (no
// SA_RESTART: a blocking call returns EINTR). stop_signal(): the last one caught, 0 if none.
void catch_stop_signals();
[[nodiscard]] int stop_signal() noexcept;

struct ChildLoop {
  int jobs = 1;  // children at once (≥ 1)
  // Starts job i (an index from the queue) and returns its child.
  std::function<Child(std::size_t job)> start;
  // Job i's child ended (its result pipe is still open for reading).
  std::function<void(std::size_t job, const ChildExit& exit, Child& child)> ended;
  // Called at every poll while children run and none has ended: the running jobs (by pid, i.e.
  // in start order unless pids wrap) and how many wait in the queue. Optional.
  std::function<void(const std::vector<std::size_t>& running, std::size_t queued)> waiting;
  std::chrono::milliseconds poll{50};
  // Stop on a caught stop signal (catch_stop_signals): no new job, SIGTERM to the running ones.
  bool forward_stop_signals = false;
};

// Runs the queue's jobs as children until all have ended (after a stop signal: until the running
// ones have; the others are not started). Throws std::runtime_error when waitpid fails.
void run_children(std::deque<std::size_t> queue, const ChildLoop& loop);

}  // namespace grancorr::support
