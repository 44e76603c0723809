#include "run_subcommand.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <stdexcept>

namespace grancorr::analyze {

std::vector<std::string> split_arguments(const std::string& extra) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < extra.size()) {
    const std::size_t sp = std::min(extra.find_first_of(" \t", pos), extra.size());
    if (sp > pos) out.push_back(extra.substr(pos, sp - pos));
    pos = sp + 1;
  }
  return out;
}

namespace {

// Points stdout at /dev/null for its lifetime and restores it afterwards (also on an exception).
class StdoutSilenced {
 public:
  StdoutSilenced() {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ < 0 || null < 0) throw std::runtime_error("cannot redirect stdout to /dev/null");
    ::dup2(null, STDOUT_FILENO);
    ::close(null);
  }
  ~StdoutSilenced() {
    std::fflush(stdout);
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
  StdoutSilenced(const StdoutSilenced&) = delete;
  StdoutSilenced& operator=(const StdoutSilenced&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace

int run_subcommand(AddCommand add, const std::vector<std::string>& args, const std::string& command_line,
                   const std::string& what, bool quiet) {
  CLI::App app{"in-process subcommand", "grancorr-analyze"};
  CommandContext inner;
  inner.command_line = command_line;
  add(app, inner);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes a vector in reverse order
  std::optional<StdoutSilenced> silence;
  if (quiet) silence.emplace();
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw std::runtime_error(what + ": " + e.what());
  }
  return inner.exit_code;
}

void check_subcommand_args(AddCommand add, const std::vector<std::string>& args, const std::string& what) {
  CLI::App app{"in-process subcommand (options check)", "grancorr-analyze"};
  CommandContext inner;
  inner.check_only = true;  // the callbacks stay (they own the options the parser writes into) but do nothing
  add(app, inner);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw std::runtime_error(what + ": " + e.what());
  }
}

}  // namespace grancorr::analyze
