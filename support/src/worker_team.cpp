#include "grancorr/support/worker_team.hpp"

namespace grancorr::support {

namespace {
// Spin length before yielding (a pause is ~10–50 ns: a few to ~25 µs, about one band sweep of a
// 2500-grain cluster), and yields before sleeping. Measured on the shared machine: 4000 spins
// burnt 10× the 1-thread CPU per step when the partner was descheduled.
constexpr int kSpins = 500, kYields = 10;

// Waits until pred() holds: a short spin (the other threads are usually microseconds away inside a
// solve), then yielding the core, so that a descheduled partner on a loaded machine gets it.
template <class Pred>
void spin_then_yield(Pred pred) noexcept {
  for (int k = 0; k < kSpins; ++k) {
    if (pred()) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  while (!pred()) std::this_thread::yield();
}
}  // namespace

WorkerTeam::WorkerTeam(int size) : size_(size < 1 ? 1 : size) {
  helpers_.reserve(static_cast<std::size_t>(size_ - 1));
  for (int t = 1; t < size_; ++t) helpers_.emplace_back([this, t] { helper(t); });
}

WorkerTeam::~WorkerTeam() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& h : helpers_) h.join();
}

void WorkerTeam::run(const std::function<void(int)>& job) {
  if (size_ == 1) {
    job(0);
    return;
  }
  job_ = &job;
  finished_.store(0, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_acq_rel);  // publishes job_ to the helpers
  generation_.notify_all();
  job(0);
  spin_then_yield([&] { return finished_.load(std::memory_order_acquire) == size_ - 1; });
  job_ = nullptr;
}

void WorkerTeam::helper(int t) noexcept {
  std::uint32_t seen = 0;
  for (;;) {
    // Idle: spin a little (the next job often follows within microseconds), then sleep.
    for (int k = 0; k < 4 * kSpins && generation_.load(std::memory_order_acquire) == seen; ++k) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    (*job_)(t);
    finished_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void WorkerTeam::sync() noexcept {
  if (size_ == 1) return;
  const std::uint32_t phase = phase_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    // seq_cst on the flip and the sleeper count (both sides): either the sleeper is seen here and
    // woken, or it sees the flip before it sleeps.
    phase_.store(phase + 1, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) phase_.notify_all();
    return;
  }
  // Spin, then yield, then sleep: a partner descheduled on a loaded machine is not waited for
  // by burning the core it needs.
  for (int k = 0; k < kSpins; ++k) {
    if (phase_.load(std::memory_order_acquire) != phase) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  for (int k = 0; k < kYields; ++k) {
    if (phase_.load(std::memory_order_acquire) != phase) return;
    std::this_thread::yield();
  }
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  // The flip may have happened between the last check and the count: wait() returns at once then.
  phase_.wait(phase, std::memory_order_seq_cst);
  sleepers_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace grancorr::support
