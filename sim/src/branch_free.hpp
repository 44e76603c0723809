#pragma once
// Branch-free selections for the hot loops (private to sim/src). Where a condition follows no
// pattern (which contacts are live, impacting or open), GCC 12 turned `c ? a : b` and
// std::max(0.0, x) into compare-and-branch, mispredicted about as often as not; perf annotate
// showed the samples piling up right after those branches. These give the same values, bit for
// bit, without a branch.
#include <algorithm>
#include <bit>
#include <cstdint>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace grancorr::sim {

// c ? a : b through bit masks, both operands computed (the same value for any a and b, NaN
// included).
[[nodiscard]] inline double select(bool c, double a, double b) noexcept {
  const std::uint64_t m = 0 - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}
[[nodiscard]] inline std::int32_t select(bool c, std::int32_t a, std::int32_t b) noexcept {
  const std::int32_t m = -static_cast<std::int32_t>(c);
  return (a & m) | (b & ~m);
}

// max(0, x) as one instruction: maxsd(x, 0) returns x if x > 0, else its second operand +0.0
// (also for x = −0.0 and for a NaN), as std::max(0.0, x) does.
[[nodiscard]] inline double max0(double x) noexcept {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(x), _mm_setzero_pd()));
#else
  return std::max(0.0, x);
#endif
}

}  // namespace grancorr::sim
