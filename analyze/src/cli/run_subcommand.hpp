#pragma once
// Runs a grancorr-analyze subcommand in-process exactly as a user would call it: a fresh CLI::App
// with only that subcommand registered, parsing an argv. Commands that build on others (xi on a
// trajectory runs corr, batch runs corr/xi/aniso/forces) go through here, so their results are
// by construction the ones the standalone command gives.
#include <string>
#include <vector>

#include "commands.hpp"

namespace grancorr::analyze {

using AddCommand = void (*)(CLI::App&, CommandContext&);

// Splits extra options given as one string ("--method fft --dl 0.05") at blanks.
std::vector<std::string> split_arguments(const std::string& extra);

// Runs `args` (args[0] is the subcommand's name) with `add` registered. The inner provenance records
// `command_line`. Throws std::runtime_error naming `what` (e.g. "--corr-args '...'") on a parse
// error; the command's own exceptions pass through. Returns the command's exit code.
// `quiet`: the command's stdout goes to /dev/null while it runs (its tables are not wanted).
int run_subcommand(AddCommand add, const std::vector<std::string>& args, const std::string& command_line,
                   const std::string& what, bool quiet = false);

// Parses `own` + `forwarded` as run_subcommand would, without running the command: checks options
// given as a string (e.g. batch --xi-args) before any work, as completely as the command line's.
// `forwarded` may not name a file (a positional: the caller gives each step its input), ask for
// help, nor set an option the caller sets itself: one of `reserved` (e.g. "-o") or any value option
// in `own` (a flag given again changes nothing). Throws std::runtime_error naming `what`.
void check_subcommand_args(AddCommand add, const std::vector<std::string>& own,
                           const std::vector<std::string>& forwarded, const std::vector<std::string>& reserved,
                           const std::string& what);

}  // namespace grancorr::analyze
