// grancorr-analyze: analyses of archived grancorr trajectories. Bad input ends with one line on
// stderr (file, dataset or option, and what is wrong) and exit code 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "grancorr/formats/version.hpp"

int main(int argc, char** argv) {
  using namespace grancorr::analyze;
  CommandContext ctx;
  for (int i = 0; i < argc; ++i) {
    if (i) ctx.command_line += ' ';
    ctx.command_line += argv[i];
  }
  CLI::App app{"grancorr-analyze: analyses of grancorr H5MD trajectories of granular shear flow\n"
               "(force correlations, correlation lengths, contact-force statistics).",
               "grancorr-analyze"};
  app.set_version_flag("--version", std::string(grancorr::formats::version()) + " (" +
                                        grancorr::formats::source_revision() + ")");
  app.require_subcommand(1);
  add_info_command(app, ctx);
  add_snapshot_command(app, ctx);
  add_plot_command(app, ctx);
  add_corr_command(app, ctx);
  add_forces_command(app, ctx);
  add_xi_command(app, ctx);
  add_aniso_command(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grancorr-analyze: %s\n", e.what());
    return 2;
  }
  return ctx.exit_code;
}
