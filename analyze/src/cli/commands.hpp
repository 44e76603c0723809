#pragma once
// The subcommands of grancorr-analyze. Each lives in its own file (NAME_command.cpp) and registers
// itself on the app; its callback does the work, throwing on bad input (main turns the exception
// into one line on stderr and exit code 2).
#include <CLI/CLI.hpp>
#include <string>

namespace grancorr::support {
class MpiWorld;
}

namespace grancorr::analyze {

struct CommandContext {
  std::string command_line;  // recorded in the provenance of every result
  int exit_code = 0;         // a command may set a non-zero code without throwing (e.g. batch: some failed)
  const support::MpiWorld* mpi = nullptr;  // set by main; MPI-aware commands only (see main.cpp)
  bool check_only = false;  // parse and check the options, do no work (batch's check of --corr-args etc.)
};

void add_info_command(CLI::App& app, CommandContext& ctx);
void add_snapshot_command(CLI::App& app, CommandContext& ctx);
void add_plot_command(CLI::App& app, CommandContext& ctx);
void add_figure_command(CLI::App& app, CommandContext& ctx);
void add_corr_command(CLI::App&, CommandContext&);
void add_forces_command(CLI::App&, CommandContext&);
void add_xi_command(CLI::App& app, CommandContext& ctx);
void add_aniso_command(CLI::App& app, CommandContext& ctx);
void add_batch_command(CLI::App& app, CommandContext& ctx);
void add_import_command(CLI::App& app, CommandContext& ctx);

}  // namespace grancorr::analyze
