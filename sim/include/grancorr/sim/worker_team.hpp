#pragma once
// A fixed team of threads kept for a whole run, so that parallel work inside a step costs a wake-up
// and barriers, not thread creation. run(job) calls job(t) on threads t = 0 … size−1 (t = 0 is the
// caller) and returns when every call has returned; inside a job, sync() is a barrier of the whole
// team. Waiting spins briefly, then yields, and idle helpers sleep between jobs, so a shared
// machine is not burnt by idle threads.
//
// Jobs must not throw: a job that throws while the others wait at sync() would leave them
// waiting for ever, so the helpers run jobs in a noexcept frame (an escaping exception terminates).
#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "grancorr/sim/split_choice.hpp"

namespace grancorr::sim {

class WorkerTeam {
 public:
  explicit WorkerTeam(int size);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  [[nodiscard]] int size() const noexcept { return size_; }
  void run(const std::function<void(int)>& job);
  void sync() noexcept;

  SplitChoice split;  // whether a large cluster goes to the whole team (measured, split_choice.hpp)

 private:
  void helper(int t) noexcept;
  int size_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};  // bumped per job (and to 0xffffffff-free stop below)
  std::atomic<bool> stop_{false};
  std::atomic<int> finished_{0};
  // Sense-reversing barrier: the last of size_ arrivals resets the count and flips the phase.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> phase_{0};
  std::atomic<int> sleepers_{0};  // threads asleep in sync(): only then does the last one notify
  std::vector<std::thread> helpers_;
};

}  // namespace grancorr::sim
