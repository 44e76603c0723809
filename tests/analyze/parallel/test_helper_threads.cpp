// The kept helper threads of the correlators: every thread index runs once per run(), runs repeat,
// and the FFT correlator's stages on two threads give the one-thread histogram bit for bit.
#include <catch2/catch.hpp>
#include <atomic>
#include <cstring>
#include <vector>

#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/parallel/helper_threads.hpp"
#include "analyze/correlation/test_corr_support.hpp"

using namespace grancorr::analyze;

TEST_CASE("helper threads: each index once per run, over many runs", "[corr][threads]") {
  for (int size : {1, 2, 3}) {
    HelperThreads pool(size);
    CHECK(pool.size() == size);
    std::vector<std::atomic<int>> calls(static_cast<std::size_t>(size));
    const int runs = 500;
    for (int r = 0; r < runs; ++r) {
      // run() returns only when all calls returned: the counts are complete after each run.
      pool.run([&](int t) { calls[static_cast<std::size_t>(t)].fetch_add(1); });
      for (int t = 0; t < size; ++t) REQUIRE(calls[static_cast<std::size_t>(t)].load() == r + 1);
    }
  }
}

TEST_CASE("fft: two threads give the one-thread histogram bit for bit, frame after frame", "[corr][fft][threads]") {
  // Every stage splits whole fields or whole rows of modes over the threads, and each mode's value
  // does not depend on which thread computed it: the histograms must agree exactly, also when
  // the kept threads are reused over several frames (with and without interlacing).
  const auto b = CorrelationBinning::make(8.0, 0.4, 4);
  for (bool interlace : {false, true}) {
    FftOptions o1;
    o1.grid = 64;
    o1.interlace = interlace;
    o1.threads = 1;
    FftOptions o2 = o1;
    o2.threads = 2;
    FftCorrelator one(b, o1), two(b, o2);
    for (int t = 0; t < 4; ++t) {
      const auto f = grancorr::test::random_frame(300, 24.0, 20.0, 3.0 + 2.1 * t, 7 + static_cast<std::uint64_t>(t));
      FrameHistogram h1, h2;
      one.compute(f, h1);
      two.compute(f, h2);
      REQUIRE(h1.pair_sum.size() == h2.pair_sum.size());
      CHECK(std::memcmp(h1.pair_sum.data(), h2.pair_sum.data(), h1.pair_sum.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(h1.pair_count.data(), h2.pair_count.data(), h1.pair_count.size() * sizeof(double)) == 0);
    }
  }
}
