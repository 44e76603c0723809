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

void check_subcommand_args(AddCommand add, const std::vector<std::string>& own,
                           const std::vector<std::string>& forwarded, const std::vector<std::string>& reserved,
                           const std::string& what) {
  // Each option (in registration order) as given with and without the forwarded arguments: what they add.
  struct Given {
    std::string name;
    bool positional = false, is_reserved = false, flag = false;
    std::size_t count = 0;
  };
  const auto parse = [&](const std::vector<std::string>& args) {
    CLI::App app{"in-process subcommand (options check)", "grancorr-analyze"};
    CommandContext inner;
    inner.check_only = true;  // the callbacks stay (they own the options the parser writes into) but do nothing
    add(app, inner);
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    try {
      app.parse(reversed);
    } catch (const CLI::Success&) {
      throw std::runtime_error(what + ": asks for help or the option table, which a step cannot print");
    } catch (const CLI::ParseError& e) {
      throw std::runtime_error(what + ": " + e.what());
    }
    std::vector<Given> given;
    for (const CLI::Option* opt : app.get_subcommands().front()->get_options()) {
      const bool r =
          std::any_of(reserved.begin(), reserved.end(), [&](const std::string& n) { return opt->check_name(n); });
      given.push_back({opt->get_name(), opt->get_positional(), r, opt->get_expected_max() == 0, opt->count()});
    }
    return given;
  };
  std::vector<std::string> all = own;
  all.insert(all.end(), forwarded.begin(), forwarded.end());
  const auto base = parse(own), full = parse(all);
  for (std::size_t k = 0; k < full.size() && k < base.size(); ++k) {
    if (full[k].count <= base[k].count || (full[k].flag && !full[k].is_reserved)) continue;  // a flag twice: no change
    if (full[k].positional)
      throw std::runtime_error(what + ": names a file (" + full[k].name +
                               "): the command running this step gives it its input");
    if (full[k].is_reserved || base[k].count > 0)
      throw std::runtime_error(what + ": sets " + full[k].name + ", which the command running this step sets itself");
  }
}

}  // namespace grancorr::analyze
