#pragma once
// A fixed team of threads kept for the life of its owner (a run of the simulator, a correlator),
// so that parallel work costs a wake-up and barriers, not thread creation (creating and joining a
// std::thread per stage cost 15 % of a 10⁴-grain correlation frame on two threads, and would
// cost more per solver step). run(job) calls job(t) on threads t = 0 … size−1 (t = 0 is the
// caller) and returns when every call has returned; inside a job, sync() is a barrier of the
// whole team. Waiting spins briefly, then yields, and idle helpers sleep between jobs, so a
// shared machine is not burnt by idle threads.
//
// The team decides nothing about the result: which index does which work is the job's, so a job
// that splits its work by t alone gives the same bits whatever the scheduling (the solver's
// output is bit-identical for any team size because its jobs are written that way).
//
// Jobs must not throw: a job that throws while the others wait at sync() would leave them
// waiting for ever, so the helpers run jobs in a noexcept frame (an escaping exception terminates).
// One run() at a time, from the thread that owns the team.
#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "grancorr/support/split_choice.hpp"

namespace grancorr::support {

class WorkerTeam {
 public:
  // size = threads taking part, the caller included (size ≤ 1: no helper, run() calls job(0)).
  explicit WorkerTeam(int size);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  [[nodiscard]] int size() const noexcept { return size_; }
  void run(const std::function<void(int)>& job);
  void sync() noexcept;

  // Whether a large piece of work goes to the whole team or to one thread (measured on this
  // machine at its present load, split_choice.hpp); kept with the team because it measures the team.
  SplitChoice split;

 private:
  void helper(int t) noexcept;
  int size_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};  // bumped per job (and once more to stop)
  std::atomic<bool> stop_{false};
  std::atomic<int> finished_{0};
  // Sense-reversing barrier: the last of size_ arrivals resets the count and flips the phase.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> phase_{0};
  std::atomic<int> sleepers_{0};  // threads asleep in sync(): only then does the last one notify
  std::vector<std::thread> helpers_;
};

}  // namespace grancorr::support
