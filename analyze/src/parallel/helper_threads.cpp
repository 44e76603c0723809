#include "grancorr/analyze/parallel/helper_threads.hpp"

namespace grancorr::analyze {

HelperThreads::HelperThreads(int size) {
  for (int t = 1; t < size; ++t) threads_.emplace_back([this, t] { loop(t); });
}

HelperThreads::~HelperThreads() {
  {
    const std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& th : threads_) th.join();
}

void HelperThreads::run(const std::function<void(int)>& job) {
  if (threads_.empty()) {
    job(0);
    return;
  }
  {
    const std::lock_guard<std::mutex> lk(m_);
    job_ = &job;
    pending_ = static_cast<int>(threads_.size());
    ++generation_;
  }
  wake_.notify_all();
  job(0);
  std::unique_lock<std::mutex> lk(m_);
  done_.wait(lk, [this] { return pending_ == 0; });
}

void HelperThreads::loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lk(m_);
      wake_.wait(lk, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    (*job)(t);
    const std::lock_guard<std::mutex> lk(m_);
    if (--pending_ == 0) done_.notify_one();
  }
}

}  // namespace grancorr::analyze
