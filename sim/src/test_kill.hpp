#pragma once
// The fault-injection hook of the tests (tests/sim/test_kill_resume.cpp, docs/running.md): with
// GRANCORR_TEST_KILL_AT=STAGE or STAGE@STEP in the environment, the process kills itself with
// SIGKILL when it reaches that named point, so a test can hit an exact moment that a timed kill
// would hit only by luck. Stages: "step" (after a step), "part-created" (the new .part laid out),
// "checkpoint" (the checkpoint's temporary file written, not yet renamed), "renamed" (the .part
// renamed to the output, the checkpoint not yet removed). Unset, it costs one getenv.
#include <fmt/format.h>

#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace grancorr::sim {

inline void test_kill_point(std::string_view stage, std::int64_t step) {
  const char* at = std::getenv("GRANCORR_TEST_KILL_AT");
  if (at == nullptr) return;
  const std::string_view want(at);
  if (want == stage || want == fmt::format("{}@{}", stage, step)) std::raise(SIGKILL);
}

}  // namespace grancorr::sim
