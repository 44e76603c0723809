#pragma once
// Helper threads kept for an analysis object's lifetime. Starting and joining a std::thread per
// parallel stage costs ~0.05–0.15 ms (bench_corr: 15 % of a 10⁴-grain frame at 5σ on two threads
// when the direct pass made its threads per frame; the FFT correlator's four stages per frame did
// the same). run(job) calls job(t) for t = 1 … size()−1 on the helpers and job(0) on the caller,
// and returns when all have returned. Jobs must not throw (a helper has nobody to report to).
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace grancorr::analyze {

class HelperThreads {
 public:
  // size = threads taking part, the caller included (size ≤ 1: no helper, run() calls job(0)).
  explicit HelperThreads(int size);
  ~HelperThreads();
  HelperThreads(const HelperThreads&) = delete;
  HelperThreads& operator=(const HelperThreads&) = delete;

  [[nodiscard]] int size() const noexcept { return static_cast<int>(threads_.size()) + 1; }
  void run(const std::function<void(int)>& job);

 private:
  void loop(int t);
  std::mutex m_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace grancorr::analyze
