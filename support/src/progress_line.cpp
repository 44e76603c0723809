#include "grancorr/support/progress_line.hpp"

#include <unistd.h>

namespace grancorr::support {

ProgressLine::ProgressLine(bool wanted, std::chrono::milliseconds every, std::FILE* out)
    : on_(wanted && out != nullptr && ::isatty(::fileno(out)) == 1), every_(every), out_(out) {}

ProgressLine::~ProgressLine() { end(); }

bool ProgressLine::due(bool force) const noexcept { return on_ && (force || !ever_ || clock::now() - last_ >= every_); }

void ProgressLine::show(std::string_view text) {
  if (!on_) return;
  // "\r" to the line's start, ESC[K erases what a longer previous line left.
  std::fprintf(out_, "\r\033[K%.*s", static_cast<int>(text.size()), text.data());
  std::fflush(out_);
  shown_ = ever_ = true;
  last_ = clock::now();
}

void ProgressLine::end() {
  if (!shown_) return;
  std::fputc('\n', out_);
  std::fflush(out_);
  shown_ = false;
}

void ProgressLine::erase() {
  if (!shown_) return;
  std::fputs("\r\033[K", out_);
  std::fflush(out_);
  shown_ = false;
}

}  // namespace grancorr::support
