// grancorr-analyze: analyses of archived grancorr trajectories. Bad input ends with one line on
// stderr (file, dataset or option, and what is wrong) and exit code 2.
#include <CLI/CLI.hpp>
#include <gsl/gsl_errno.h>

#include <cstdio>
#include <exception>
#include <optional>
#include <set>
#include <string>

#include "commands.hpp"
#include "grancorr/formats/version.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/one_line.hpp"

namespace {
// Thrown on ranks > 0 when a command that does not distribute its work starts to parse: that
// command runs on rank 0 alone (below).
struct NotOnThisRank {};
}  // namespace

int main(int argc, char** argv) {
  using namespace grancorr::analyze;
  // GSL's default handler aborts the process; its errors come back as codes that the callers turn
  // into exceptions (one line, exit 2).
  gsl_set_error_handler_off();
  std::optional<grancorr::support::MpiWorld> mpi;
  try {
    mpi.emplace(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grancorr-analyze: %s\n", e.what());
    return 2;
  }
  CommandContext ctx;
  ctx.mpi = &*mpi;
  for (int i = 0; i < argc; ++i) {
    if (i) ctx.command_line += ' ';
    ctx.command_line += argv[i];
  }
  CLI::App app{
      "grancorr-analyze: analyses of grancorr H5MD trajectories of granular shear flow\n"
      "(force correlations, correlation lengths, contact-force statistics).",
      "grancorr-analyze"};
  app.set_version_flag("--version",
                       std::string(grancorr::formats::version()) + " (" + grancorr::formats::source_revision() + ")");
  app.require_subcommand(1);
  add_info_command(app, ctx);
  add_snapshot_command(app, ctx);
  add_plot_command(app, ctx);
  add_figure_command(app, ctx);
  add_corr_command(app, ctx);
  add_forces_command(app, ctx);
  add_xi_command(app, ctx);
  add_aniso_command(app, ctx);
  add_batch_command(app, ctx);
  add_import_command(app, ctx);
  // The commands that split their work across MPI ranks; the others run on rank 0 only. Under
  // MPI no process forks (OpenMPI and fork mix badly): MPI-aware commands work in-process.
  const std::set<std::string> mpi_aware = {"corr", "batch"};
  if (mpi->rank() != 0) {
    for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (!mpi_aware.count(sub->get_name())) sub->preparse_callback([](std::size_t) { throw NotOnThisRank{}; });
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const NotOnThisRank&) {
    return 0;
  } catch (const CLI::Success& e) {
    return mpi->rank() == 0 ? app.exit(e) : 0;
  } catch (const std::exception& e) {  // also CLI::ParseError, e.g. an option's check (option_table.hpp)
    // Once, not once per rank (see support/mpi_world.hpp, Errors); one line whatever the input.
    if (mpi->rank() == 0) std::fprintf(stderr, "grancorr-analyze: %s\n", grancorr::support::one_line(e.what()).c_str());
    return 2;
  }
  return ctx.exit_code;
}
