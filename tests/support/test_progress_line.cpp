// The progress line: silent off a terminal; on one (a pseudo-terminal here), each state replaces
// the last in place, rate-limited, and ends on its own line or is erased.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "grancorr/support/progress_line.hpp"

using grancorr::support::ProgressLine;
using namespace std::chrono_literals;

namespace {
// A pseudo-terminal in raw mode (no "\n" -> "\r\n"): what is written to `out` is read at `master`.
struct Pty {
  int master = -1, slave = -1;
  std::FILE* out = nullptr;
  Pty() {
    REQUIRE(::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0);
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
    out = ::fdopen(slave, "w");
    ::fcntl(master, F_SETFL, O_NONBLOCK);
  }
  ~Pty() {
    std::fclose(out);
    ::close(master);
  }
  std::string read() const {
    std::string s;
    char buf[256];
    for (int tries = 0; tries < 50; ++tries) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        s.append(buf, static_cast<std::size_t>(n));
        tries = 0;
      } else {
        std::this_thread::sleep_for(1ms);
      }
    }
    return s;
  }
};
}  // namespace

TEST_CASE("progress line: nothing off a terminal, nothing when not wanted", "[support][progress]") {
  std::FILE* f = std::tmpfile();
  {
    ProgressLine line(true, 0ms, f);
    CHECK_FALSE(line.on());
    CHECK_FALSE(line.due(true));
    line.show("x");
  }
  CHECK(std::ftell(f) == 0);
  std::fclose(f);
  Pty pty;
  {
    ProgressLine quiet(false, 0ms, pty.out);
    CHECK_FALSE(quiet.on());
    quiet.show("x");
  }
  CHECK(pty.read().empty());
}

TEST_CASE("progress line on a terminal: in place, rate-limited, ended or erased", "[support][progress]") {
  Pty pty;
  {
    ProgressLine line(true, 1h, pty.out);
    REQUIRE(line.on());
    CHECK(line.due());  // the first state at once
    line.show("run 1/3");
    CHECK_FALSE(line.due());  // then not before an hour
    CHECK(line.due(true));    // unless forced (the last state)
    line.show("run 3/3");
    line.end();
    line.end();  // once
  }
  CHECK(pty.read() == "\r\033[Krun 1/3\r\033[Krun 3/3\n");
  {
    ProgressLine line(true, 0ms, pty.out);
    line.show("frame 7");
    line.erase();
  }  // erased: the destructor adds nothing
  CHECK(pty.read() == "\r\033[Kframe 7\r\033[K");
  { ProgressLine line(true, 0ms, pty.out); }  // nothing shown, nothing to end
  CHECK(pty.read().empty());
}
