#include "grancorr/support/child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <thread>
#include <utility>

namespace grancorr::support {

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int s) { g_stop = s; }

[[noreturn]] void fail(const char* what) { throw std::runtime_error(std::string(what) + ": " + std::strerror(errno)); }

// Blocks SIGINT and SIGTERM from before fork until the child is set up (restored in the parent
// by the destructor).
class StopSignalsBlocked {
 public:
  StopSignalsBlocked() {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    ::sigprocmask(SIG_BLOCK, &stop, &before_);
  }
  ~StopSignalsBlocked() { ::sigprocmask(SIG_SETMASK, &before_, nullptr); }
  StopSignalsBlocked(const StopSignalsBlocked&) = delete;
  StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

 private:
  sigset_t before_;
};

// In the child, right after fork: only async-signal-safe calls (the parent may have threads).
// Returns false when the parent is already gone.
bool set_up_child(pid_t parent, const ChildSetup& setup, const char* output) {
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(SIGINT, &dfl, nullptr);
  ::sigaction(SIGTERM, &dfl, nullptr);
  ::prctl(PR_SET_PDEATHSIG, setup.death_signal);
  if (::getppid() != parent) return false;  // the parent died before prctl took effect
  if (output) {
    const int fd = ::open(output, O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
  }
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  return true;
}

// fork with the child set up; in the child, runs in_child(result_fd) and never returns.
template <class InChild>
Child fork_child(const ChildSetup& setup, InChild&& in_child) {
  int fds[2] = {-1, -1};
  if (setup.result_pipe && ::pipe(fds) != 0) fail("cannot create a pipe");
  // Buffered output would otherwise be written twice (by a child that does not exec).
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  const char* output = setup.output.empty() ? nullptr : setup.output.c_str();
  pid_t pid = -1;
  {
    const StopSignalsBlocked blocked;
    pid = ::fork();
    if (pid == 0) {
      if (fds[0] >= 0) ::close(fds[0]);
      if (!set_up_child(parent, setup, output)) ::_exit(128 + setup.death_signal);
      in_child(fds[1]);
      ::_exit(127);  // not reached: in_child execs or exits
    }
  }
  const int fork_errno = errno;
  if (fds[1] >= 0) ::close(fds[1]);
  if (pid < 0) {
    if (fds[0] >= 0) ::close(fds[0]);
    errno = fork_errno;
    fail("cannot fork");
  }
  return Child(pid, fds[0]);
}

ChildExit exit_of(int wstatus) {
  ChildExit e;
  if (WIFSIGNALED(wstatus))
    e.signal = WTERMSIG(wstatus);
  else
    e.code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  return e;
}

}  // namespace

bool ChildExit::interrupted() const noexcept {
  return signal == SIGINT || signal == SIGTERM || (signal == 0 && (code == 128 + SIGINT || code == 128 + SIGTERM));
}

Child::~Child() {
  if (fd_ >= 0) ::close(fd_);
}

Child& Child::operator=(Child&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    pid_ = o.pid_;
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

std::string Child::read_result() {
  std::string out;
  if (fd_ < 0) return out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(fd_);
  fd_ = -1;
  return out;
}

Child start_exec(const std::vector<std::string>& argv, const ChildSetup& setup) {
  if (argv.empty()) throw std::invalid_argument("start_exec: no program");
  // Everything the child needs is made before fork: after it only async-signal-safe calls.
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const std::string failed = "grancorr: cannot execute " + argv.front() + "\n";
  return fork_child(setup, [&](int) {
    ::execv(cargv[0], cargv.data());
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, failed.data(), failed.size());
    ::_exit(127);
  });
}

Child start_forked(const std::function<int(int)>& body, const ChildSetup& setup) {
  return fork_child(setup, [&](int fd) {
    int code = 70;
    try {
      code = body(fd);
    } catch (...) {
      // Never back into the parent's code (its catch handlers, its stack) in the child.
    }
    ::_exit(code);
  });
}

void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;  // no SA_RESTART: a blocking wait wakes up
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() noexcept { return g_stop; }

void run_children(std::deque<std::size_t> queue, const ChildLoop& loop) {
  const int jobs = loop.jobs < 1 ? 1 : loop.jobs;
  std::map<pid_t, std::pair<std::size_t, Child>> running;
  bool forwarded = false;
  std::vector<std::size_t> running_jobs;
  while (!queue.empty() || !running.empty()) {
    const bool stop = loop.forward_stop_signals && g_stop != 0;
    while (!stop && !queue.empty() && static_cast<int>(running.size()) < jobs) {
      const std::size_t i = queue.front();
      queue.pop_front();
      Child c = loop.start(i);
      const pid_t pid = c.pid();
      running.emplace(pid, std::pair{i, std::move(c)});
    }
    if (stop && !forwarded) {
      for (const auto& [pid, job] : running) ::kill(pid, SIGTERM);
      forwarded = true;
      queue.clear();
    }
    if (running.empty()) continue;
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid < 0 && errno != EINTR) fail("waitpid");
    if (pid <= 0) {
      if (loop.waiting) {
        running_jobs.clear();
        for (const auto& [p, job] : running) running_jobs.push_back(job.first);
        loop.waiting(running_jobs, queue.size());
      }
      std::this_thread::sleep_for(loop.poll);
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    auto [i, child] = std::move(it->second);
    running.erase(it);
    loop.ended(i, exit_of(wstatus), child);
  }
}

}  // namespace grancorr::support
