#pragma once
// Whether a large piece of work is done by a whole team at once (its parts in parallel, with
// barriers) or by one thread while the others take other work. The simulator asks it for each
// large frictionless cluster (docs/physics.md, "Two threads"): both ways give the same
// result bit for bit, so the choice has no effect on the output and is made by measured speed,
// the running mean wall time per unit of work of each way. The other way is retried every
// kRetry-th time, so a change of the machine's load is noticed (on a loaded machine every barrier
// may wait for a descheduled partner and the team way loses; on a quiet one it wins).
#include <cstdint>

namespace grancorr::support {

class SplitChoice {
 public:
  static constexpr std::int64_t kRetry = 64;

  // The way for the next large piece of work: true = the whole team.
  [[nodiscard]] bool team_next() noexcept {
    if (forced_ >= 0) return forced_ == 1;
    ++calls_;
    if (n_[1] == 0) return true;  // try each way once first
    if (n_[0] == 0) return false;
    const bool team_faster = mean_[1] < mean_[0];
    return calls_ % kRetry == 0 ? !team_faster : team_faster;
  }
  // A piece done `team`-wise took `seconds` for `updates` units of work (the solver: local solves).
  void record(bool team, double seconds, std::int64_t updates) noexcept {
    if (updates <= 0) return;
    const double x = seconds / static_cast<double>(updates);
    double& m = mean_[team ? 1 : 0];
    std::int64_t& n = n_[team ? 1 : 0];
    // Plain mean over the first 8, then an exponential mean (weight 1/8): recent load counts.
    m = n < 8 ? (m * static_cast<double>(n) + x) / static_cast<double>(n + 1) : m + (x - m) / 8.0;
    ++n;
  }
  // Tests and benchmarks: always the team (1), always one thread (0), or measured (−1, default).
  void force(int way) noexcept { forced_ = way < 0 ? -1 : (way > 0 ? 1 : 0); }
  [[nodiscard]] double mean_seconds_per_update(bool team) const noexcept { return mean_[team ? 1 : 0]; }
  [[nodiscard]] std::int64_t samples(bool team) const noexcept { return n_[team ? 1 : 0]; }

 private:
  double mean_[2] = {0.0, 0.0};
  std::int64_t n_[2] = {0, 0};
  std::int64_t calls_ = 0;
  int forced_ = -1;
};

}  // namespace grancorr::support
