#pragma once
// Command-line parsing shared by the bench programs: --help prints the usage and exits 0, a bad
// argument exits 2 with one line naming it (CLI11's own exit codes and multi-line messages are
// replaced so that a script can tell a usage error from a failed measurement).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

namespace grancorr::bench {

// Empty: parsed, go on. Otherwise the exit code of main (0 after --help, 2 on a bad argument).
// A program that needs arguments passes require_arguments = true: then no argument prints the
// usage and exits 0 instead of running on defaults.
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, bool require_arguments = false) {
  if (require_arguments && argc <= 1) {
    std::printf("%s", app.help().c_str());
    return 0;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app.help().c_str());
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().c_str(), e.what());
    return 2;
  }
  return std::nullopt;
}

}  // namespace grancorr::bench
