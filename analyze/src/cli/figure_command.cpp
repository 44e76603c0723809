// grancorr-analyze figure KIND: several runs on one figure (the multi-run figures of the paper,
// issue 20): cl, xi-theta, pdf from results files, xy from a CSV table. Every input is read and
// checked before anything is drawn; the figure is written to a temporary and renamed.
#include <fmt/format.h>

#include <cmath>
#include <initializer_list>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grancorr/analyze/pictures/comparison_figures.hpp"
#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/analyze/pictures/panels.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {

namespace fs = std::filesystem;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// What every kind takes: the inputs, the figure, its title and size, and (but xy) the runs' labels.
struct FigureOptions {
  std::vector<std::string> files;
  std::string output;
  std::string title;
  int width = 0;  // 0: the kind's default (800, or 560 per panel)
  int height = 0;
  std::string label;
};
// The options of each kind: FigureOptions and its own (the option tables take members of the
// struct itself, so the common part is a base, not a member).
struct ClOptions : FigureOptions {
  std::string estimator;
  bool log = false;
};
struct XiThetaOptions : FigureOptions {
  bool collapse = false;
};
struct PdfOptions : FigureOptions {
  std::string estimator;
  double xi_el = nan;
};
struct XYCommandOptions : FigureOptions {  // label: not an option (the input is a table, not runs)
  std::string x, y, yerr, group, xlabel, ylabel;
  bool log_y = false;
  std::vector<double> hline, vline;
};

const std::vector<std::string> label_words = {"nu", "e", "mu", "delta", "dt"};
const std::string label_help =
    "Label each run by its nu, e, mu, delta (Delta/sigma) or dt (dt * shear rate), read from the run's "
    "/parameters (default: the file name)";
const std::string width_help = "Width in pixels (default: 800; pdf: 560 per panel)";
const std::string height_help = "Height in pixels (default: 600; pdf: 420 per panel)";
const std::string estimator_help =
    "The /xi estimator whose xi is drawn (default: the first applicable one, in the order /xi lists them)";

// A FigureOptions field as a field of the kind's options O.
template <class O, class T>
T O::*of_kind(T FigureOptions::*field) {
  return field;
}

// The table of a kind: the FigureOptions rows (files described by files_help; --label when the
// inputs are runs), then the kind's own.
template <class O>
OptionTable<O> figure_table(const std::string& files_help, bool labels, std::initializer_list<OptionEntry<O>> own) {
  std::vector<OptionEntry<O>> rows{
      {"files", of_kind<O>(&FigureOptions::files), files_help, required},
      {"-o,--output", of_kind<O>(&FigureOptions::output),
       "The figure: .png, .svg or .pdf (written whole or not at all)", required},
      {"--title", of_kind<O>(&FigureOptions::title), "Title (default: says what is drawn)"},
      {"--width", of_kind<O>(&FigureOptions::width), width_help, in_range(200, 10000)},
      {"--height", of_kind<O>(&FigureOptions::height), height_help, in_range(150, 10000)},
  };
  if (labels) rows.emplace_back("--label", of_kind<O>(&FigureOptions::label), label_help, one_of(label_words));
  rows.insert(rows.end(), own.begin(), own.end());
  return OptionTable<O>(std::move(rows));
}

// The output: a known format and a directory that exists, checked before any input is read.
void check_output(const std::string& out) {
  auto ext = fs::path(out).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".svg" && ext != ".pdf")
    throw std::runtime_error(out + ": unknown figure format '" + ext + "' (use .png, .svg or .pdf)");
  const fs::path dir = fs::path(out).parent_path();
  if (!dir.empty() && !fs::is_directory(dir)) throw std::runtime_error(out + ": no directory " + dir.string());
  if (fs::is_directory(out)) throw std::runtime_error(out + ": is a directory (cannot write the figure there)");
}

// The run a results file was made from, when it is still where its provenance says: the first
// input of /corr or /forces (a path relative to where the analysis ran, else to the results file).
std::optional<formats::TrajectoryReader> run_of(const formats::ResultsReader& r, std::string& tried) {
  for (auto g : {formats::ResultsGroup::corr, formats::ResultsGroup::forces}) {
    if (!r.has(g)) continue;
    const auto p = r.provenance(g);
    for (const auto& in : p.inputs) {
      for (const fs::path& candidate : {fs::path(in.path), fs::path(r.path()).parent_path() / in.path}) {
        if (tried.empty()) tried = in.path;
        std::error_code ec;
        if (!fs::is_regular_file(candidate, ec)) continue;
        try {
          return formats::TrajectoryReader(candidate.string());
        } catch (const std::exception&) {
          // not a trajectory (e.g. another results file): try the next input
        }
      }
    }
  }
  return std::nullopt;
}

std::string number(double v) { return fmt::format("{:.3g}", v); }

// One results file: its reader, σ of its run (0: unknown) and the label of its curve.
struct Input {
  std::string path;
  std::unique_ptr<formats::ResultsReader> reader;
  double sigma = 0.0;
  std::string label;
};

std::string run_label(const formats::TrajectoryReader& run, const std::string& word, const std::string& file) {
  auto need = [&](const char* name) {
    const auto v = run.parameter(name);
    if (!v)
      throw formats::FormatError(file, "/parameters", std::string("no parameter ") + name + " for --label " + word);
    return *v;
  };
  if (word == "nu") return "ν = " + number(need("packing_fraction"));
  if (word == "e") return "e = " + number(need("restitution_normal"));
  if (word == "mu") return "μ = " + number(need("friction"));
  if (word == "delta") return "Δ = " + number(need("diameter_halfwidth") / need("diameter_mean")) + "σ";
  const double rate = run.parameter("shear_rate").value_or(1.0);
  return "dt·γ̇ = " + number(need("time_step") * rate);
}

std::vector<Input> open_inputs(const std::vector<std::string>& files, const std::string& label,
                               formats::ResultsGroup needed) {
  std::vector<Input> inputs;
  bool all_sigma = true;
  for (const auto& file : files) {
    Input in;
    in.path = file;
    in.reader = std::make_unique<formats::ResultsReader>(file);
    in.reader->require(needed);
    std::string tried;
    const auto run = run_of(*in.reader, tried);
    if (run) {
      double s = 0.0;
      for (double d : run->diameter()) s += d;
      in.sigma = run->diameter().empty() ? 0.0 : s / static_cast<double>(run->diameter().size());
    }
    all_sigma = all_sigma && in.sigma > 0.0;
    if (!label.empty()) {
      if (!run)
        throw std::runtime_error(
            file + ": --label " + label + " needs the run it was made from" +
            (tried.empty() ? std::string(", and its provenance names none") : ", and " + tried + " cannot be opened"));
      in.label = run_label(*run, label, file);
    } else {
      in.label = fs::path(file).stem().string();
    }
    inputs.push_back(std::move(in));
  }
  if (!all_sigma) {
    std::fprintf(stderr, "figure: the run of some results file cannot be opened: lengths in the runs' own units\n");
    for (auto& in : inputs) in.sigma = 0.0;
  }
  return inputs;
}

double unit_of(const Input& in) { return in.sigma > 0.0 ? in.sigma : 1.0; }
std::string unit_name(const std::vector<Input>& inputs) {
  return !inputs.empty() && inputs.front().sigma > 0.0 ? "σ" : "";
}

// The estimator drawn from /xi: the one asked for, or the first applicable one; null when none.
const formats::XiEstimatorResult* chosen_xi(const formats::XiResults& xi, const std::string& name,
                                            const std::string& file) {
  if (!name.empty()) {
    const auto* e = xi.find(name);
    if (!e) throw formats::FormatError(file, "/xi", "no estimator " + name);
    return e->applicable ? e : nullptr;
  }
  for (const auto& e : xi.estimators)
    if (e.applicable) return &e;
  return nullptr;
}

int size_or(int given, int fallback) { return given > 0 ? given : fallback; }

void print_written(const std::string& out) { std::printf("%s\n", out.c_str()); }

void run_cl(const ClOptions& o) {
  check_output(o.output);
  auto inputs = open_inputs(o.files, o.label, formats::ResultsGroup::corr);
  std::vector<CorrelationCurve> curves;
  for (auto& in : inputs) {
    const auto corr = formats::read_corr(*in.reader);
    const double u = unit_of(in);
    CorrelationCurve c;
    c.label = in.label;
    for (double l : corr.l_centers) c.l.push_back(l / u);
    c.C = corr.C.value;
    c.C_err = corr.C.error;
    c.xi = nan;
    if (in.reader->has(formats::ResultsGroup::xi)) {
      const auto xi = formats::read_xi(*in.reader);
      if (const auto* e = chosen_xi(xi, o.estimator, in.path)) {
        c.xi = e->value / u;
        c.xi_name = e->name;
      } else {
        std::fprintf(stderr, "figure: %s: no applicable xi estimator: no model line\n", in.path.c_str());
      }
    } else {
      std::fprintf(stderr, "figure: %s: no /xi (run `grancorr-analyze xi` first): no model line\n", in.path.c_str());
    }
    curves.push_back(std::move(c));
  }
  const Figure f = correlation_comparison(curves, o.log, o.title, unit_name(inputs));
  if (!has_data(f)) throw std::runtime_error(o.output + ": nothing to plot (no finite C(l) in any input)");
  render_figure(f, o.output, size_or(o.width, 800), size_or(o.height, 600));
  print_written(o.output);
}

void run_xi_theta(const XiThetaOptions& o) {
  check_output(o.output);
  auto inputs = open_inputs(o.files, o.label, formats::ResultsGroup::aniso);
  std::vector<AngularCurve> curves;
  for (auto& in : inputs) {
    const auto a = formats::read_aniso(*in.reader);
    if (!a.fit) {
      std::fprintf(stderr, "figure: %s: /aniso not applicable (%s): left out\n", in.path.c_str(),
                   a.not_applicable.c_str());
      continue;
    }
    const double u = unit_of(in);
    AngularCurve c;
    c.label = in.label;
    c.theta = a.theta;
    for (std::size_t i = 0; i < a.xi.size(); ++i) {
      c.xi.push_back(a.xi[i] / u);
      c.xi_err.push_back(i < a.xi_se.size() ? a.xi_se[i] / u : 0.0);
    }
    c.theta.resize(c.xi.size());
    c.ratio = a.fit->ratio;
    c.ratio_err = a.fit->ratio_se;
    c.mean_xi = a.fit->mean_xi / u;
    c.a0 = a.fit->a0;
    c.theta0 = a.fit->theta0;
    curves.push_back(std::move(c));
  }
  if (curves.empty()) throw std::runtime_error(o.output + ": no input has an applicable /aniso fit: nothing to plot");
  Figure f;
  if (o.collapse) {
    const Eq5Fit fit = pooled_eq5_fit(curves);
    if (!fit.ok) throw std::runtime_error(o.output + ": the pooled Eq. 5 fit failed (too few finite ratios)");
    std::size_t points = 0;
    for (const auto& c : curves) points += c.ratio.size();
    std::printf("Eq. 5 pooled over %zu runs (%zu points): a0 = %.4g +- %.2g, theta0 = %.4g +- %.2g rad, chi2 = %.4g\n",
                curves.size(), points, fit.a0, fit.a0_se, fit.theta0, fit.theta0_se, fit.chi2);
    f = angular_collapse(curves, fit, o.title);
  } else {
    f = angular_comparison(curves, o.title, unit_name(inputs));
  }
  if (!has_data(f)) throw std::runtime_error(o.output + ": nothing to plot (no finite xi(theta))");
  render_figure(f, o.output, size_or(o.width, 800), size_or(o.height, 600));
  print_written(o.output);
}

void run_pdf(const PdfOptions& o) {
  check_output(o.output);
  auto inputs = open_inputs(o.files, o.label, formats::ResultsGroup::forces);
  if (std::isfinite(o.xi_el) && unit_name(inputs).empty())
    throw std::runtime_error("--xi-el: given in units of sigma, but the runs of the results files cannot be opened");
  std::vector<ForceCurve> curves;
  for (auto& in : inputs) {
    const auto forces = formats::read_forces(*in.reader);
    ForceCurve c;
    c.label = in.label;
    // The linear bins: the maximum of P(f) at f > 0 or at 0 is what the figure is about.
    c.f = forces.pdf_linear.centers;
    c.P = forces.pdf_linear.density;
    c.P_err = forces.pdf_linear.error;
    c.f_bc = forces.pdf_bc_linear.centers;
    c.P_bc = forces.pdf_bc_linear.density;
    c.xi = c.ratio = c.ratio_err = nan;
    c.length_unit = unit_name(inputs);
    if (in.reader->has(formats::ResultsGroup::xi)) {
      const auto xi = formats::read_xi(*in.reader);
      if (const auto* e = chosen_xi(xi, o.estimator, in.path)) {
        c.xi = e->value / unit_of(in);
        if (std::isfinite(o.xi_el)) {
          c.ratio = c.xi / o.xi_el;
          c.ratio_err = e->standard_error / unit_of(in) / o.xi_el;
        } else if (e->ratio) {
          c.ratio = e->ratio->ratio_to_xi_el;
          c.ratio_err = e->ratio->ratio_standard_error;
        }
      }
    } else if (std::isfinite(o.xi_el)) {
      throw formats::FormatError(in.path, "/xi", "no xi results for --xi-el (run `grancorr-analyze xi` first)");
    }
    curves.push_back(std::move(c));
  }
  const auto panels = force_panels(curves);
  for (std::size_t i = 0; i < panels.size(); ++i)
    if (!has_data(panels[i])) throw formats::FormatError(inputs[i].path, "/forces", "no positive P(f) to plot");
  const Grid g = panel_grid(panels.size());
  render_panels(panels, g.rows, g.cols, o.output, size_or(o.width, 560 * g.cols),
                size_or(o.height, 420 * g.rows + (o.title.empty() ? 0 : 32)), o.title);
  print_written(o.output);
}

void run_xy(const XYCommandOptions& o) {
  check_output(o.output);
  if (o.files.size() != 1)
    throw std::runtime_error("figure xy: one table (CSV) expected, " + std::to_string(o.files.size()) + " given");
  const Table t = read_csv(o.files.front());
  XYOptions xy;
  xy.x = o.x;
  xy.y = o.y;
  xy.yerr = o.yerr;
  xy.group = o.group;
  xy.log_y = o.log_y;
  xy.xlabel = o.xlabel;
  xy.ylabel = o.ylabel;
  xy.title = o.title;
  xy.hlines = o.hline;
  xy.vlines = o.vline;
  const Figure f = xy_figure(t, xy);
  render_figure(f, o.output, size_or(o.width, 800), size_or(o.height, 600));
  print_written(o.output);
}

}  // namespace

void add_figure_command(CLI::App& app, CommandContext& ctx) {
  auto* fig = app.add_subcommand(
      "figure",
      "Several runs on one figure (the multi-run figures of the paper). Kinds:\n"
      "  cl        C(l) of each results file (/corr, points with error bars) and, dashed in the same colour,\n"
      "            A exp(-(l-l0)/xi) with the run's xi from /xi, from its largest |C| (l0, A); --log: |C|\n"
      "            on a log axis, each line cut where it leaves the range of the data.\n"
      "  xi-theta  xi(theta) of each run (/aniso) with its own Eq. 5 fit <xi>(1 - a0 sin 2(theta - theta0));\n"
      "            --collapse: xi(theta)/<xi> of all runs and ONE Eq. 5 fit to all their points pooled:\n"
      "            weighted least squares in u = a0 cos 2theta0, v = a0 sin 2theta0 (the fit of `aniso`),\n"
      "            each point weighted by 1/se^2 of its ratio; a0 and theta0 are printed and in the legend.\n"
      "  pdf       one panel per run: P(f) (/forces, linear bins, points with error bars) and P(f_bc) of the\n"
      "            binary-collision forces (line); the panel title gives xi/xi_el (--xi-el, or the ratio\n"
      "            stored by `xi --xi-el`).\n"
      "  xy        points joined in x order from a CSV table with a header row, one series per --group value.\n"
      "Lengths are in units of the mean diameter sigma when the run named in the provenance can be opened.");
  fig->require_subcommand(1);

  {
    using O = ClOptions;
    static const OptionTable<O> table = figure_table<O>("Results files with /corr (and /xi for the model lines)", true,
                                                        {
                                                            {"--estimator", &O::estimator, estimator_help},
                                                            {"--log", &O::log, "log10 |C(l)|"},
                                                        });
    add_table_command(*fig, ctx, "cl", "C(l) of several runs with each run's exp(-l/xi)", table,
                      [](const O& o, CommandContext&) { run_cl(o); });
  }
  {
    using O = XiThetaOptions;
    static const OptionTable<O> table =
        figure_table<O>("Results files with /aniso", true,
                        {
                            {"--collapse", &O::collapse, "xi(theta)/<xi> of all runs with the Eq. 5 fit to all pooled"},
                        });
    add_table_command(*fig, ctx, "xi-theta", "xi(theta) of several runs; --collapse: the pooled Eq. 5 fit", table,
                      [](const O& o, CommandContext&) { run_xi_theta(o); });
  }
  {
    using O = PdfOptions;
    static const OptionTable<O> table =
        figure_table<O>("Results files with /forces (and /xi for xi/xi_el)", true,
                        {
                            {"--estimator", &O::estimator, estimator_help},
                            {"--xi-el", &O::xi_el, "xi_el in units of sigma: the titles give xi/xi_el", positive()},
                        });
    add_table_command(*fig, ctx, "pdf", "P(f) beside P(f_bc), one panel per run", table,
                      [](const O& o, CommandContext&) { run_pdf(o); });
  }
  {
    using O = XYCommandOptions;
    static const OptionTable<O> table = figure_table<O>(
        "One CSV table with a header row", false,
        {
            {"--x", &O::x, "Column of x", required},
            {"--y", &O::y, "Column of y", required},
            {"--yerr", &O::yerr, "Column of the error bars of y"},
            {"--group", &O::group, "Column whose values split the rows into series"},
            {"--log-y", &O::log_y, "log10 y (rows with y <= 0 left out)"},
            {"--xlabel", &O::xlabel, "x axis label (default: the column name)"},
            {"--ylabel", &O::ylabel, "y axis label (default: the column name)"},
            {"--hline", &O::hline, "Horizontal line at this y (repeatable)"},
            {"--vline", &O::vline, "Vertical line at this x (repeatable; drawn when inside the data's x range)"},
        });
    auto* xy = add_table_command(*fig, ctx, "xy", "Points from a CSV table (columns --x, --y, --yerr, --group)", table,
                                 [](const O& o, CommandContext&) { run_xy(o); });
    // One value per --hline/--vline, so that a line does not swallow the table named after it.
    for (const char* name : {"--hline", "--vline"}) xy->get_option(name)->allow_extra_args(false);
  }
}

}  // namespace grancorr::analyze
