// grancorr-analyze import lammps|liggghts: a sheared LAMMPS / LIGGGHTS run of 2D discs (text dumps,
// plain or gzip) converted into a grancorr trajectory that every analysis reads.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "commands.hpp"
#include "grancorr/analyze/import/dump_import.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {

struct ImportCommandOptions {
  std::string atoms, pairs, log, columns, pair_columns, output;
  double shear_rate = std::numeric_limits<double>::quiet_NaN();
  double dt = std::numeric_limits<double>::quiet_NaN();
  double density = std::numeric_limits<double>::quiet_NaN();
  double friction = std::numeric_limits<double>::quiet_NaN();
  double restitution = std::numeric_limits<double>::quiet_NaN();
  bool float32 = false;
  int compression = 0;
  bool quiet = false;
};

const OptionTable<ImportCommandOptions>& import_table() {
  using O = ImportCommandOptions;
  static const OptionTable<O> table{
      {"--atoms", &O::atoms,
       "Per-atom dump (dump custom: id diameter|radius [mass] x y [vx vy fx fy omegaz]): a file, a glob, or LAMMPS "
       "numbered files ('*' = step, '%' = processor); .gz read too",
       required},
      {"--pairs", &O::pairs, "Local dump of the pairs (dump local), same patterns; gives /contacts"},
      {"--log", &O::log, "log.lammps: version, timestep, fix deform xy erate, run commands, gran pair style"},
      {"--shear-rate", &O::shear_rate, "Shear rate (default: erate of fix deform xy in --log)", positive()},
      {"--dt", &O::dt, "Time step (default: timestep in --log)", positive()},
      {"--density", &O::density, "Areal density: masses m = density*pi*d^2/4 (default: the dump's mass column)",
       positive()},
      {"--friction", &O::friction, "Coulomb friction (default: xmu of a gran/* pair style in --log, else 0)",
       at_least(0.0)},
      {"--restitution", &O::restitution, "Normal restitution, recorded as restitution_normal (default: not recorded)",
       in_range(0.0, 1.0)},
      {"--columns", &O::columns, "Renames of per-atom columns, NAME=HEADER,... (e.g. fx=c_myforce[1],fy=c_myforce[2])"},
      {"--pair-columns", &O::pair_columns,
       "Meaning of each local-dump column in order: id1 id2 fx fy fnx fny ftx fty dist delta or - (skip); force on "
       "atom id1 from id2 (default: lammps id1,id2,dist,fx,fy; liggghts id1,id2,-,fx,fy,-,fnx,fny,-,ftx,fty,-,delta)"},
      {"-o,--output", &O::output, "Trajectory to write (H5MD), via OUTPUT.part and a rename", required},
      {"--float32", &O::float32, "Store per-frame data as float32"},
      {"--compression", &O::compression, "gzip level 0-9 (0: none)", in_range(0, 9)},
      {"--quiet", &O::quiet, "No progress line and no notes on stderr"}};
  return table;
}

void run_import(import::DumpSource source, const ImportCommandOptions& o, CommandContext& ctx) {
  import::ImportOptions io;
  io.source = source;
  io.atoms = o.atoms;
  io.pairs = o.pairs;
  io.log = o.log;
  io.shear_rate = o.shear_rate;
  io.time_step = o.dt;
  io.density = o.density;
  io.friction = o.friction;
  io.restitution = o.restitution;
  io.columns = o.columns;
  io.pair_columns = o.pair_columns;
  io.output = o.output;
  io.single_precision = o.float32;
  io.compression = o.compression;
  io.progress = !o.quiet && ::isatty(2);
  io.command_line = ctx.command_line;
  io.options_json = import_table().provenance(o).dump();
  const import::ImportReport r = import::import_dump(io);
  std::printf("%s: %lld frames, %lld grains, %lld contacts\n", o.output.c_str(), static_cast<long long>(r.frames),
              static_cast<long long>(r.grains), static_cast<long long>(r.contacts));
  if (!std::isnan(r.max_force_deviation))
    std::printf(
        "force check: largest relative deviation of the summed pair forces from the per-atom forces %.3g "
        "(frame %lld)\n",
        r.max_force_deviation, static_cast<long long>(r.max_force_deviation_frame));
  if (r.max_distance_deviation >= 0)
    std::printf("pair distances: largest deviation from the dump's dist %.3g\n", r.max_distance_deviation);
  if (!o.pairs.empty())
    std::printf("overlapping pairs without a positive normal force: %lld\n",
                static_cast<long long>(r.overlapping_without_force));
  if (!o.quiet)
    for (const auto& n : r.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
}

}  // namespace

void add_import_command(CLI::App& app, CommandContext& ctx) {
  auto* sub = app.add_subcommand(
      "import",
      "Convert the dumps of a sheared LAMMPS or LIGGGHTS run of 2D discs (fix deform xy erate ... remap v) into a\n"
      "grancorr trajectory (docs/analyses/import.md).");
  sub->require_subcommand(1);
  add_table_command(
      *sub, ctx, "lammps", "LAMMPS dump custom + dump local (compute property/local + pair/local)", import_table(),
      [](const ImportCommandOptions& o, CommandContext& c) { run_import(import::DumpSource::lammps, o, c); });
  add_table_command(
      *sub, ctx, "liggghts", "LIGGGHTS dump custom + dump local (compute pair/gran/local)", import_table(),
      [](const ImportCommandOptions& o, CommandContext& c) { run_import(import::DumpSource::liggghts, o, c); });
}

}  // namespace grancorr::analyze
