#pragma once
// GRANCORR_ASSERT(cond, what): an invariant of the code (not of the input), checked in debug and
// sanitize builds and compiled away in release. Input errors are exceptions, never assertions:
// a violated invariant is a bug of ours, so it aborts with the place and the broken condition.
#include <cstdio>
#include <cstdlib>

#if defined(GRANCORR_ENABLE_ASSERT)
#define GRANCORR_ASSERT(cond, what)                                                   \
  do {                                                                                \
    if (!(cond)) ::grancorr::support::assert_failed(#cond, what, __FILE__, __LINE__); \
  } while (false)
#else
// Not evaluated, but still compiled (names stay checked) and without side effects.
#define GRANCORR_ASSERT(cond, what)     \
  do {                                  \
    if (false) static_cast<void>(cond); \
  } while (false)
#endif

namespace grancorr::support {

[[noreturn]] inline void assert_failed(const char* cond, const char* what, const char* file, int line) {
  std::fprintf(stderr, "grancorr: internal invariant broken at %s:%d: %s (%s)\n", file, line, what, cond);
  std::abort();
}

// Whether GRANCORR_ASSERT checks in this build (the tests use it to know that a check can fire).
inline constexpr bool asserts_enabled =
#if defined(GRANCORR_ENABLE_ASSERT)
    true;
#else
    false;
#endif

}  // namespace grancorr::support
