// The thread team shared by the solver and the correlators: every index once per job, over many
// jobs and team sizes; sync() separates phases; the measured split choice.
#include <catch2/catch.hpp>
#include <atomic>
#include <vector>

#include "grancorr/support/split_choice.hpp"
#include "grancorr/support/worker_team.hpp"

using namespace grancorr::support;

TEST_CASE("a worker team runs each index once per job and sync() separates the phases", "[support][team]") {
  for (const int size : {1, 2, 3}) {
    INFO("team of " << size);
    WorkerTeam team(size);
    REQUIRE(team.size() == size);
    // Many short jobs in a row (the stepper's pattern): every index runs exactly once per job.
    std::vector<std::atomic<int>> calls(static_cast<std::size_t>(size));
    for (int job = 0; job < 200; ++job) team.run([&](int t) { calls[static_cast<std::size_t>(t)].fetch_add(1); });
    for (const auto& c : calls) CHECK(c.load() == 200);
    // Phases: in phase k every thread writes its slot; after the barrier each reads all slots of
    // phase k, which must all be complete (a missed barrier shows as a stale value).
    constexpr int phases = 2000;
    std::vector<int> slot(static_cast<std::size_t>(size), -1);
    std::atomic<int> stale{0};
    team.run([&](int t) {
      for (int k = 0; k < phases; ++k) {
        slot[static_cast<std::size_t>(t)] = k;
        team.sync();
        for (const int v : slot) stale.fetch_add(v != k);
        team.sync();  // nobody writes phase k+1 before all have read phase k
      }
    });
    CHECK(stale.load() == 0);
  }
}

TEST_CASE("a worker team: run() returns only when every call has returned, job after job", "[support][team]") {
  // The correlators' pattern: a job per stage, the counts read right after run() returns.
  for (int size : {1, 2, 3}) {
    WorkerTeam team(size);
    CHECK(team.size() == size);
    std::vector<std::atomic<int>> calls(static_cast<std::size_t>(size));
    const int runs = 500;
    for (int r = 0; r < runs; ++r) {
      team.run([&](int t) { calls[static_cast<std::size_t>(t)].fetch_add(1); });
      for (int t = 0; t < size; ++t) REQUIRE(calls[static_cast<std::size_t>(t)].load() == r + 1);
    }
  }
  CHECK(WorkerTeam(0).size() == 1);  // no helper: the caller alone
}

TEST_CASE("the split choice tries both ways, then keeps the faster and retries the other every kRetry-th",
          "[support][team]") {
  SplitChoice sc;
  // First the team, then one thread, whatever was measured.
  CHECK(sc.team_next());
  sc.record(true, 3.0, 1000);  // 3 ms per 1000 solves: the team is slower here
  CHECK_FALSE(sc.team_next());
  sc.record(false, 1.0, 1000);
  CHECK(sc.mean_seconds_per_update(true) == Approx(3e-3));
  CHECK(sc.mean_seconds_per_update(false) == Approx(1e-3));
  // From now on one thread, except every kRetry-th call, which tries the team again.
  int team_calls = 0;
  const int calls = static_cast<int>(4 * SplitChoice::kRetry);
  for (int k = 0; k < calls; ++k) team_calls += sc.team_next();
  CHECK(team_calls == 4);
  // The exponential mean follows a change of load: the team becomes 10x faster than one thread.
  for (int k = 0; k < 40; ++k) sc.record(true, 0.1, 1000);
  CHECK(sc.mean_seconds_per_update(true) < sc.mean_seconds_per_update(false));
  team_calls = 0;
  for (int k = 0; k < calls; ++k) team_calls += sc.team_next();
  CHECK(team_calls == calls - 4);
  // Forced ways (tests, benchmarks) ignore the measurements.
  sc.force(0);
  CHECK_FALSE(sc.team_next());
  sc.force(1);
  CHECK(sc.team_next());
  // A record without solves (a cluster left alone) changes nothing.
  sc.force(-1);
  const double before = sc.mean_seconds_per_update(false);
  sc.record(false, 5.0, 0);
  CHECK(sc.mean_seconds_per_update(false) == before);
}
