// grancorr-analyze plot RESULTS.h5|TABLE.h5: a figure of every result the file holds (/corr, /xi,
// /aniso, /forces) and of a batch table (/batch, batch_plots.hpp), drawn by PLplot. All data are
// read and checked before the first figure is drawn, and the figures are written all or none.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grancorr/analyze/pictures/batch_plots.hpp"
#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

namespace {

struct PlotOptions {
  std::string results;
  std::string out = "plots";
  std::string format = "png";
  int width = 800;
  int height = 600;
};

struct Named {
  std::string file;
  Figure figure;
};

// σ, the mean diameter, from the run the correlation came from, when that file is still there.
double mean_diameter(const formats::ResultsReader& r) {
  try {
    const auto p = r.provenance(formats::ResultsGroup::corr);
    if (p.inputs.empty()) return 0.0;
    formats::TrajectoryReader run(p.inputs.front().path);
    double s = 0.0;
    for (double d : run.diameter()) s += d;
    return s / static_cast<double>(run.diameter().size());
  } catch (const std::exception&) {
    return 0.0;  // the run is gone or moved: plot ℓ in length units
  }
}

void corr_figures(const formats::ResultsReader& r, std::vector<Named>& out) {
  const double sigma = mean_diameter(r);
  const double unit = sigma > 0.0 ? sigma : 1.0;
  const std::string xl = sigma > 0.0 ? "ℓ/σ" : "ℓ";
  const formats::CorrResults corr = formats::read_corr(r);
  auto l = corr.l_centers;
  for (double& x : l) x /= unit;
  const auto& C = corr.C.value;
  const auto& Ce = corr.C.error;
  Figure lin;
  lin.title = "Force correlation (Eq. 2)";
  lin.xlabel = xl;
  lin.ylabel = "C(ℓ)";
  lin.series.push_back({l, C, Ce, "C(ℓ) (Eq. 2)", true, false});
  lin.markers.push_back({0.0, false, ""});
  out.push_back({"corr_C", lin});

  Figure lg;
  lg.title = "log|C(ℓ)| and e#u−ℓ/ξ#d for each estimator's ξ";
  lg.xlabel = xl;
  lg.ylabel = "|C(ℓ)|";
  lg.log_y = true;
  std::vector<double> absC(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) absC[i] = std::abs(C[i]);
  lg.series.push_back({l, absC, {}, "|C|", true, false});
  if (r.has(formats::ResultsGroup::xi)) {
    const formats::XiResults xis = formats::read_xi(r);
    // Each line is anchored at the first bin with data, as the paper's Figure 2(b) does.
    std::size_t first = 0;
    while (first < absC.size() && !(absC[first] > 0.0)) ++first;
    for (const auto& est : xis.estimators) {
      if (first >= absC.size()) break;
      const double xi = est.value / unit;
      if (!(xi > 0.0) || !std::isfinite(xi)) continue;
      Series s;
      for (std::size_t i = first; i < l.size(); ++i) {
        s.x.push_back(l[i]);
        s.y.push_back(absC[first] * std::exp(-(l[i] - l[first]) / xi));
      }
      char label[96];
      std::snprintf(label, sizeof label, "%s: ξ = %.3g", est.name.c_str(), xi);
      s.label = label;
      s.dashed = true;
      lg.series.push_back(s);
    }
  }
  out.push_back({"corr_logC", lg});
}

void aniso_figures(const formats::ResultsReader& r, std::vector<Named>& out) {
  const formats::AnisoResults a = formats::read_aniso(r);
  if (!a.fit) return;  // anisotropy not applicable: nothing to draw
  const auto& theta = a.theta;
  const auto& ratio = a.fit->ratio;
  const auto& se = a.fit->ratio_se;
  const double a0 = a.fit->a0, th0 = a.fit->theta0;
  Series fit;
  for (int i = 0; i <= 180; ++i) {
    const double t = std::numbers::pi * i / 180.0;
    fit.x.push_back(t);
    fit.y.push_back(1.0 - a0 * std::sin(2.0 * (t - th0)));
  }
  char label[96];
  std::snprintf(label, sizeof label, "1 − a#d0#u sin 2(θ − θ#d0#u): a#d0#u = %.3g, θ#d0#u = %.3g", a0, th0);
  fit.label = label;
  Figure f;
  f.title = "Anisotropy of the correlation length (Eq. 5)";
  f.xlabel = "θ";
  f.ylabel = "ξ(θ)/⟨ξ⟩";
  f.series.push_back({theta, ratio, se, "ξ(θ)/⟨ξ⟩", true, false});
  f.series.push_back(fit);
  f.markers.push_back({3.0 * std::numbers::pi / 4.0, true, "compressional axis 3π/4"});
  out.push_back({"aniso_xi_theta", f});

  Figure p = f;
  p.polar = true;
  p.title = "ξ(θ)/⟨ξ⟩, polar (dashed circle: 1)";
  p.xlabel = "";
  p.ylabel = "";
  // C(ℓ) = C(−ℓ): draw θ and θ + π.
  for (auto& s : p.series) {
    const auto n = s.x.size();
    for (std::size_t i = 0; i < n; ++i) {
      s.x.push_back(s.x[i] + std::numbers::pi);
      s.y.push_back(s.y[i]);
    }
    s.yerr.clear();
  }
  p.markers = {{3.0 * std::numbers::pi / 4.0, true, "3π/4"}};
  out.push_back({"aniso_polar", p});
}

void forces_figures(const formats::ResultsReader& r, std::vector<Named>& out) {
  const formats::ForcesResults forces = formats::read_forces(r);
  Figure fig;
  fig.title = "Contact-force distribution";
  fig.xlabel = "f = F#dn#u/⟨F#dn#u⟩";
  fig.ylabel = "P(f)";
  fig.log_y = true;
  const auto& p = forces.pdf_log;
  fig.series.push_back({p.centers, p.density, p.error, "P(f)", true, false});
  fig.series.push_back({forces.pdf_bc_log.centers,
                        forces.pdf_bc_log.density,
                        {},
                        "P(f#dbc#u), binary collisions (Eq. 4)",
                        false,
                        false});
  const double fmax = forces.fmax.f_max;
  char label[48];
  std::snprintf(label, sizeof label, "f#dmax#u = %.3g", fmax);
  fig.markers.push_back({fmax, true, label});
  out.push_back({"forces_Pf", fig});
}

namespace fs = std::filesystem;

// Every figure is drawn into a staging directory inside --out and moved into place only when all
// of them are drawn: an error leaves --out as it was (and removes it if this call created it).
void write_all_or_none(const std::vector<Named>& figures, const PlotOptions& o) {
  const fs::path out(o.out);
  const bool created = !fs::exists(out);
  fs::create_directories(out);
  formats::remove_stale_temporaries(out.string(), ".plot.tmp.");  // left by a killed plot
  const fs::path stage = out / (".plot.tmp." + std::to_string(::getpid()));
  std::vector<fs::path> moved;
  try {
    fs::create_directory(stage);
    for (const auto& n : figures) {
      const std::string name = n.file + "." + o.format;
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
      const std::string name = n.file + "." + o.format;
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
      "Figures of every result in a results file: C(l) and log|C(l)| with exp(-l/xi) for each xi estimator\n"
      "(/corr, /xi), xi(theta)/<xi> with the Eq. 5 fit and the compressional axis, also polar (/aniso),\n"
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
    std::vector<Named> figures;
    if (r.has(formats::ResultsGroup::corr)) corr_figures(r, figures);
    if (r.has(formats::ResultsGroup::aniso)) aniso_figures(r, figures);
    if (r.has(formats::ResultsGroup::forces)) forces_figures(r, figures);
    std::vector<std::string> skipped;
    if (r.has(formats::ResultsGroup::batch)) {
      for (auto& b : batch_figures(formats::read_batch(r), skipped))
        figures.push_back({std::move(b.name), std::move(b.figure)});
    }
    for (const auto& s : skipped) std::fprintf(stderr, "plot: %s: not drawn\n", s.c_str());
    if (figures.empty()) {
      throw formats::FormatError(o->results, "/", "no results to plot (expected /corr, /aniso, /forces or /batch)");
    }
    write_all_or_none(figures, *o);
  });
}

}  // namespace grancorr::analyze
