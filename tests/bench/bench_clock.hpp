#pragma once
// CPU clocks of the benchmarks: CPU seconds are robust to other load on a shared machine.
#include <time.h>

namespace grancorr::bench {

// CPU seconds of `clock`: CLOCK_PROCESS_CPUTIME_ID (the whole process, all threads) or
// CLOCK_THREAD_CPUTIME_ID (the calling thread).
inline double cpu_seconds(clockid_t clock = CLOCK_PROCESS_CPUTIME_ID) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace grancorr::bench
