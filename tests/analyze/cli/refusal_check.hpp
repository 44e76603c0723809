#pragma once
// What issue 19 asks of every refused command: exit code 2 and one line saying what is wrong
// (the output dir checks stay with each test: what must not exist differs).
#include <catch2/catch.hpp>

#include <string>

#include "common/run_command.hpp"

namespace grancorr::test {

// A refused command line (with placeholders of the test's own) and what its message must say.
struct Refusal {
  std::string args, says;
};

inline bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

// Runs `cmd` and checks the refusal; returns its output for further checks.
inline std::string check_refused(const std::string& cmd, const std::string& says) {
  const auto r = run_command(cmd);
  INFO(cmd << " -> exit " << r.exit_code << ": " << r.output);
  CHECK(r.exit_code == 2);
  CHECK(one_line(r.output));
  CHECK(r.output.find(says) != std::string::npos);
  return r.output;
}

}  // namespace grancorr::test
