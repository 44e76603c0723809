// grancorr-sim: Contact Dynamics simulations of rigid discs in Lees–Edwards simple shear.
// `run` does one simulation (run_command.cpp), `sweep` a grid of them (sweep_command.cpp).
// Bad input gets one line on stderr and exit code 2 before any work; faults (a full disk) the same.
#include <CLI/CLI.hpp>
#include <gsl/gsl_errno.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "grancorr/formats/version.hpp"
#include "grancorr/support/one_line.hpp"
#include "run_command.hpp"
#include "sweep_command.hpp"

int main(int argc, char** argv) {
  using namespace grancorr;
  // GSL's default handler aborts the process (packing draws with gsl_rng): errors come back as codes.
  gsl_set_error_handler_off();
  std::string command_line;
  for (int i = 0; i < argc; ++i) {
    if (i) command_line += ' ';
    command_line += argv[i];
  }
  CLI::App app{
      "grancorr-sim: Contact Dynamics simulation of rigid discs in Lees-Edwards simple shear.\n"
      "Units: length as the diameters (sigma = 1.4 by default), time 1/shear-rate, area density 1.",
      "grancorr-sim"};
  app.set_version_flag("--version", std::string(formats::version()) + " (" + formats::source_revision() + ")");
  sim::RunOptions run_options;
  CLI::App* run = app.add_subcommand("run", "run a simulation (the embedded default scene without options)");
  sim::add_run_options(*run, run_options, sim::RunOptionSet::run);
  sim::SweepOptions sweep_options;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "independent runs of the grid nu x e x mu, one file each, resumable, in parallel (and under mpirun)");
  sim::add_sweep_options(*sweep, sweep_options);
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // one line, not CLI11's two ("Run with --help ..." is implied)
    std::fprintf(stderr, "grancorr-sim: %s\n", support::one_line(e.what()).c_str());
    return 2;
  }
  try {
    if (run->parsed()) return sim::run_simulation(run_options, command_line);
    return sim::run_sweep(sweep_options, command_line);
  } catch (const std::exception& e) {  // bad input, and faults (e.g. a full disk) alike: one line, exit 2
    std::fprintf(stderr, "grancorr-sim: %s\n", support::one_line(e.what()).c_str());
    return 2;
  }
}
