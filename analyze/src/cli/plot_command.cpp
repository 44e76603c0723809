// grancorr-analyze plot RESULTS.h5|TABLE.h5: a figure of every result the file holds (/corr, /xi,
// /aniso, /forces: results_figures.hpp) and of a batch table (/batch, batch_plots.hpp), drawn by
// PLplot. All data are read and checked before the first figure is drawn, and the figures are
// written all or none.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grancorr/analyze/pictures/batch_plots.hpp"
#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/analyze/pictures/results_figures.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

namespace {

struct PlotOptions {
  std::string results;
  std::string out = "plots";
  std::string format = "png";
  int width = 800;
  int height = 600;
};

namespace fs = std::filesystem;

// Every figure is drawn into a staging directory inside --out and moved into place only when all
// of them are drawn: an error leaves --out as it was (and removes it if this call created it).
void write_all_or_none(const std::vector<NamedFigure>& figures, const PlotOptions& o) {
  const fs::path out(o.out);
  const bool created = !fs::exists(out);
  fs::create_directories(out);
  formats::remove_stale_temporaries(out.string(), ".plot.tmp.");  // left by a killed plot
  const fs::path stage = out / (".plot.tmp." + std::to_string(::getpid()));
  std::vector<fs::path> moved;
  try {
    fs::create_directory(stage);
    for (const auto& n : figures) {
      const std::string name = n.name + "." + o.format;
      if (fs::is_directory(out / name)) {
        throw std::runtime_error((out / name).string() + ": is a directory (cannot write the figure there)");
      }
      try {
        render_figure(n.figure, (stage / name).string(), o.width, o.height);
      } catch (const std::runtime_error& e) {
        // Name the figure where the user will look for it, not its staging place.
        std::string what = e.what();
        const std::string staged = (stage / name).string();
        if (what.compare(0, staged.size(), staged) == 0) what.replace(0, staged.size(), (out / name).string());
        throw std::runtime_error(what);
      }
    }
    for (const auto& n : figures) {
      const std::string name = n.name + "." + o.format;
      fs::rename(stage / name, out / name);
      moved.push_back(out / name);
    }
  } catch (...) {
    std::error_code ec;
    for (const auto& m : moved) fs::remove(m, ec);
    fs::remove_all(stage, ec);
    if (created) fs::remove_all(out, ec);
    throw;
  }
  std::error_code ec;
  fs::remove(stage, ec);
  for (const auto& m : moved) std::printf("%s\n", m.string().c_str());
}

}  // namespace

void add_plot_command(CLI::App& app, CommandContext& /*ctx*/) {
  auto o = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand(
      "plot",
      "Figures of every result in a results file: C(l) with its error band, over the whole range and over\n"
      "the contact shells l < 3 sigma, and log|C(l)| with exp(-l/xi) of each xi estimator clipped to the\n"
      "data's range (/corr, /xi), xi(theta)/<xi> with the Eq. 5 fit and the compressional axis, also polar (/aniso),\n"
      "log P(f) beside P(f_bc) with f_max marked (/forces). Axes in units of the mean diameter when the\n"
      "run is still at the path recorded in the provenance.\n"
      "From a batch table (the HDF5 form written by batch, /batch): xi/sigma against nu for each e (log\n"
      "axis), nu_bc against e, f_max against nu for each e, all with error bars (batch_xi_nu, batch_nu_bc,\n"
      "batch_fmax_nu), and the state diagram e against nu with runs coloured by regime and the nu_bc(e)\n"
      "and nu_c(e) lines (batch_state_diagram, one per mu when the table has several). Only runs with\n"
      "status ok are drawn; a figure with nothing to draw is left out with a note on stderr.");
  sub->add_option("results", o->results, "Results file (from corr, xi, aniso, forces) or batch table (.h5)")
      ->required();
  sub->add_option("--out", o->out, "Directory for the figures (created)")->capture_default_str();
  sub->add_option("--format", o->format, "png, svg or pdf")
      ->check(CLI::IsMember({"png", "svg", "pdf"}))
      ->capture_default_str();
  sub->add_option("--width", o->width, "Width in pixels")->check(CLI::Range(200, 10000))->capture_default_str();
  sub->add_option("--height", o->height, "Height in pixels")->check(CLI::Range(150, 10000))->capture_default_str();
  sub->callback([o] {
    formats::ResultsReader r(o->results);
    std::vector<NamedFigure> figures = results_figures(r);
    std::vector<std::string> skipped;
    if (r.has(formats::ResultsGroup::batch)) {
      for (auto& b : batch_figures(formats::read_batch(r), skipped)) figures.push_back(std::move(b));
    }
    for (const auto& s : skipped) std::fprintf(stderr, "plot: %s: not drawn\n", s.c_str());
    if (figures.empty()) {
      throw formats::FormatError(o->results, "/", "no results to plot (expected /corr, /aniso, /forces or /batch)");
    }
    write_all_or_none(figures, *o);
  });
}

}  // namespace grancorr::analyze
