#pragma once
// One line of progress on a terminal, rewritten in place (a run's strain, a sweep's or a batch's
// runs, corr's frames). Only on a terminal: a log file or a pipe (ctest, a batch job's stderr)
// would get thousands of carriage-return lines, so anywhere else the line is silent and the
// caller's final summary is the record. Rewrites are rate-limited (`every`) because printing on
// every step of a fast loop costs more than the step; the caller asks due() before building
// the text, and forces the last state.
#include <chrono>
#include <cstdio>
#include <string_view>

namespace grancorr::support {

class ProgressLine {
 public:
  // wanted: the caller's choice (not --quiet, the rank that reports); the line shows only when
  // `out` is also a terminal.
  explicit ProgressLine(bool wanted, std::chrono::milliseconds every = std::chrono::milliseconds(500),
                        std::FILE* out = stderr);
  ~ProgressLine();  // end()
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  [[nodiscard]] bool on() const noexcept { return on_; }
  // Whether show() should be called now: on, and `every` has passed since the last line shown
  // (or none has been shown yet, or force).
  [[nodiscard]] bool due(bool force = false) const noexcept;
  // Replaces the line by text (when on).
  void show(std::string_view text);
  // Ends the line: the last state stays, the next output starts on a new line.
  void end();
  // Erases the line instead (nothing of it stays on the terminal).
  void erase();

 private:
  using clock = std::chrono::steady_clock;
  bool on_;
  bool shown_ = false;  // a line is on the terminal now
  bool ever_ = false;   // one has been shown since construction
  std::chrono::milliseconds every_;
  std::FILE* out_;
  clock::time_point last_{};
};

}  // namespace grancorr::support
