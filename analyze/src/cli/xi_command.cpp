// grancorr-analyze xi RESULTS.h5: the correlation-length estimators side by side, from
// the /corr group that `grancorr-analyze corr` stored (docs/analyses/corr.md), without
// recomputing C. Writes the group /xi (docs/analyses/xi.md) and prints a comparison table.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/stats/bootstrap.hpp"
#include "grancorr/analyze/xi/corr_curves.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "option_table.hpp"
#include "run_subcommand.hpp"

namespace grancorr::analyze {

namespace {

struct XiCommandOptions {
  std::string input;
  std::string corr_args;  // extra options for the corr step when the input is a trajectory
  std::string estimators = "all";
  std::string xi_el;  // VALUE or REF.h5
  std::string normalisation = "eq2";
  double lmin = XiOptions{}.x_min;  // NaN: the estimator's default
  double lmax = XiOptions{}.x_max;
  std::string lmax_rule = "all";
  double kmin = XiOptions{}.x_min;
  double kmax = XiOptions{}.x_max;
  double noise_sigma = XiOptions{}.noise_sigma;
  std::size_t noise_run = XiOptions{}.noise_run;
  double max_cutoff_change = XiOptions{}.max_cutoff_change;
  bool oz_background = XiOptions{}.oz_background;
  std::size_t bootstrap = BootstrapOptions{}.replicates;
  std::uint64_t seed = BootstrapOptions{}.seed;
  std::string output;
  bool json = false;
};

const OptionTable<XiCommandOptions>& xi_table() {
  using O = XiCommandOptions;
  static const OptionTable<O> table{
      {"input", &O::input,
       "Results file with a /corr group (from `grancorr-analyze corr`), or a trajectory: then C is computed first (as "
       "`corr` does) and stored with /xi in -o (default: RUN.results.h5)",
       required},
      {"--corr-args", &O::corr_args,
       "Options for the corr step of a trajectory input, e.g. \"--method fft --dl 0.05\""},
      {"--estimators", &O::estimators,
       "Comma-separated list (integral_ratio|ratio, envelope|env, damped_oscillation|osc, ornstein_zernike|oz, "
       "second_moment|m2) or all",
       parsed_by([](const std::string& s) { (void)parse_estimator_list(s); })},
      {"--xi-el", &O::xi_el,
       "Elastic reference: a length, or the results file of a dilute reference run (e.g. nu=0.05, e=0.9) analysed "
       "with the same binning",
       positive_or_path()},
      {"--normalisation", &O::normalisation, "eq2 (C, Eq. 2 area-normalised) or pair (C_pair)",
       one_of({"eq2", "pair"})},
      {"--lmin", &O::lmin,
       "Lower end of the l range (default per estimator: 0 for the integrals, the largest |C| for the fits)",
       at_least(0.0)},
      {"--lmax", &O::lmax, "Upper end of the l range (default: --lmax-rule)", positive()},
      {"--lmax-rule", &O::lmax_rule,
       "all: up to the last bin; noise: up to the last bin above --noise-sigma before --noise-run quiet bins",
       parsed_by([](const std::string& s) { (void)parse_lmax_rule(s); })},
      {"--kmin", &O::kmin, "Lower end of the k range of the Ornstein-Zernike fit", at_least(0.0)},
      {"--kmax", &O::kmax, "Upper end of the k range (default: k <= 3/xi, self-consistent)", positive()},
      {"--noise-sigma", &O::noise_sigma, "Noise floor of |C| in standard errors", positive()},
      {"--noise-run", &O::noise_run, "Quiet bins in a row that end the signal", in_range(1, max_bins)},
      {"--max-cutoff-change", &O::max_cutoff_change,
       "integral ratio and second moment decline when their value changes by more than this fraction between the "
       "cutoffs 3 lmax/4 and lmax (not converged: correlations longer than the box measures)",
       positive()},
      {"--oz-no-background", switch_off(&O::oz_background), "Fit S0/(1+k^2 xi^2) without a constant background"},
      {"--bootstrap", &O::bootstrap, "Block-bootstrap replicates (0: none)", in_range(0, max_replicates)},
      {"--seed", &O::seed, "Seed of the bootstrap generator (GSL mt19937)"},
      {"-o,--output", &O::output, "Results file to write /xi into (default: the input)"},
      {"--json", &O::json, "Print the results as JSON instead of the table"},
  };
  return table;
}

// The curves of /corr (corr_curves.hpp), a bad one reported with its file.
Curve c_of_l(const formats::CorrResults& corr, const std::string& file, bool pair) {
  try {
    return curve_from_corr(corr, pair);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

std::optional<Curve> s_of_k(const formats::CorrResults& corr, const std::string& file) {
  try {
    return structure_factor_from_corr(corr);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

// The /corr estimate the lengths come from.
std::string source_of(const XiCommandOptions& o) {
  return formats::dataset_path(o.normalisation == "pair" ? formats::CorrQuantity::C_pair : formats::CorrQuantity::C);
}

struct Row {
  XiEstimate est;
  std::optional<XiRatio> ratio;
  double xi_el = std::numeric_limits<double>::quiet_NaN(), xi_el_se = std::numeric_limits<double>::quiet_NaN();
};

XiOptions xi_options(const XiCommandOptions& o, Estimator e) {
  XiOptions x;
  const bool k = uses_structure_factor(e);
  x.x_min = k ? o.kmin : o.lmin;
  x.x_max = k ? o.kmax : o.lmax;
  x.lmax_rule = parse_lmax_rule(o.lmax_rule);
  x.noise_sigma = o.noise_sigma;
  x.noise_run = o.noise_run;
  x.max_cutoff_change = o.max_cutoff_change;
  x.oz_background = o.oz_background;
  x.bootstrap = o.bootstrap > 0;
  x.bootstrap_options.replicates = o.bootstrap;
  x.bootstrap_options.seed = o.seed;
  return x;
}

// Runs the estimators on one results file.
std::vector<XiEstimate> estimate_all(const std::string& file, const XiCommandOptions& o,
                                     const std::vector<Estimator>& list, CutoffScan* scan, std::size_t* blocks,
                                     std::string* time_average = nullptr) {
  const formats::CorrResults corr = formats::read_corr(formats::ResultsReader(file));
  if (time_average) *time_average = corr.time_average;
  const Curve c = c_of_l(corr, file, o.normalisation == "pair");
  if (blocks) *blocks = c.blocks.size();
  const std::optional<Curve> s = s_of_k(corr, file);
  std::vector<XiEstimate> out;
  for (Estimator e : list) {
    if (uses_structure_factor(e) && !s) {
      XiEstimate na;
      na.estimator = e;
      na.not_applicable = "no S(k) in /corr/sk (the FFT method stores it: corr --method fft)";
      out.push_back(na);
      continue;
    }
    out.push_back(estimate_xi(e, uses_structure_factor(e) ? *s : c, xi_options(o, e)));
  }
  if (scan) *scan = integral_ratio_cutoff_scan(c, xi_options(o, Estimator::integral_ratio));
  return out;
}

// ξ_el per estimator: a number (the same for all), or from a reference results file (its stored
// /xi when present, else computed from its /corr with the same options).
struct XiEl {
  std::string source;
  std::string warning;                                   // e.g. a reference binned differently
  std::vector<std::pair<double, double>> per_estimator;  // value, se (NaN: not available)
};

XiEl resolve_xi_el(const XiCommandOptions& o, const std::vector<Estimator>& list) {
  XiEl el;
  if (o.xi_el.empty()) return el;
  std::size_t pos = 0;
  double v = 0;
  bool is_number = false;
  try {
    v = std::stod(o.xi_el, &pos);
    is_number = pos == o.xi_el.size();
  } catch (const std::exception&) {
    is_number = false;
  }
  if (is_number) {
    if (!(v > 0) || !std::isfinite(v)) throw std::runtime_error("--xi-el " + o.xi_el + ": must be a positive length");
    el.source = "value " + o.xi_el;
    el.per_estimator.assign(list.size(), {v, 0.0});
    return el;
  }
  el.source = o.xi_el;
  const auto nan = std::numeric_limits<double>::quiet_NaN();
  {
    const formats::ResultsReader r(o.xi_el);
    if (!r.has(formats::ResultsGroup::corr) && !r.has(formats::ResultsGroup::xi)) {
      if (r.exists("/h5md"))
        throw std::runtime_error(o.xi_el +
                                 ": a trajectory; run `grancorr-analyze corr` on it first and pass its results file");
      throw std::runtime_error(o.xi_el + ": neither /xi nor /corr: not a grancorr results file");
    }
    if (!r.has(formats::ResultsGroup::corr)) {
      const formats::XiResults ref = formats::read_xi(r);
      for (Estimator e : list) {
        const auto* x = ref.find(estimator_name(e));
        if (x && x->applicable)
          el.per_estimator.emplace_back(x->value, x->standard_error);
        else
          el.per_estimator.emplace_back(nan, nan);
      }
      el.source += " (/xi)";
      return el;
    }
  }
  {
    // ξ_el depends on the binning (the paper's 0.785σ is a binning convention): compare dℓ.
    const formats::ResultsReader ri(o.input), rr(o.xi_el);
    if (ri.has(formats::ResultsGroup::corr) && rr.has(formats::ResultsGroup::corr)) {
      const formats::CorrResults ci = formats::read_corr(ri), cr = formats::read_corr(rr);
      const double a = ci.dl, b = cr.dl;
      if (std::isfinite(a) && std::isfinite(b) && std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b)))
        el.warning = fmt::format(
            "warning: the reference was binned with dl = {:g}, the input with dl = {:g}; "
            "xi_el should come from the same binning",
            b, a);
      if (ci.time_average != cr.time_average)
        el.warning +=
            std::string(el.warning.empty() ? "" : "\n") +
            fmt::format(
                "warning: the reference's C was averaged over frames {}, the input's {} (corr --time-average); "
                "xi_el should come from the same time average",
                cr.time_average, ci.time_average);
    }
  }
  const auto ref = estimate_all(o.xi_el, o, list, nullptr, nullptr);
  for (const auto& e : ref)
    el.per_estimator.emplace_back(e.value.value_or(nan), e.applicable() ? e.standard_error : nan);
  el.source += " (/corr, same options)";
  return el;
}

std::string fmt_num(double v, int prec = 4) { return std::isfinite(v) ? fmt::format("{:.{}g}", v, prec) : "-"; }

void print_table(const std::vector<Row>& rows, const XiCommandOptions& o, const XiEl& el, const CutoffScan& scan,
                 std::size_t blocks, const std::string& time_average) {
  std::printf("%s: correlation lengths from /corr/%s (%s, time average %s), %zu block samples\n", o.input.c_str(),
              o.normalisation == "pair" ? "C_pair" : "C",
              o.normalisation == "pair" ? "per-pair normalisation" : "Eq. 2, area-normalised", time_average.c_str(),
              blocks);
  std::printf("%-19s %10s %10s %10s %8s %8s %19s %5s", "estimator", "xi", "se(boot)", "se(fit)", "chi2/dof", "p",
              "range", "pts");
  if (!el.source.empty()) std::printf(" %14s  %s", "xi/xi_el", "regime");
  std::printf("\n");
  for (const auto& r : rows) {
    const auto& e = r.est;
    if (!e.applicable()) {
      std::printf("%-19s %10s  not applicable: %s\n", std::string(estimator_name(e.estimator)).c_str(), "-",
                  e.not_applicable.c_str());
      continue;
    }
    const double rc = e.dof > 0 ? e.chi2 / e.dof : std::numeric_limits<double>::quiet_NaN();
    std::printf("%-19s %10s %10s %10s %8s %8s %19s %5zu", std::string(estimator_name(e.estimator)).c_str(),
                fmt_num(*e.value, 5).c_str(), fmt_num(e.standard_error, 3).c_str(),
                fmt_num(e.fit_standard_error, 3).c_str(), fmt_num(rc, 3).c_str(), fmt_num(e.p_value, 2).c_str(),
                fmt::format("[{}, {}]", fmt_num(e.range_min), fmt_num(e.range_max)).c_str(), e.points);
    if (r.ratio)
      std::printf(" %14s  %s%s",
                  fmt::format("{} ± {}", fmt_num(r.ratio->ratio, 4), fmt_num(r.ratio->standard_error, 2)).c_str(),
                  r.ratio->regime.c_str(), r.ratio->near_threshold ? " (within 2 se of 1.25)" : "");
    std::printf("\n");
  }
  for (const auto& r : rows) {
    if (r.est.estimator != Estimator::integral_ratio || !r.est.applicable()) continue;
    std::printf(
        "integral ratio cutoff sensitivity: xi(lmax/2) = %s, xi(3 lmax/4) = %s, xi(lmax = %s) = %s "
        "(change over the last quarter %s %%)\n",
        fmt_num(r.est.detail("xi_at_half_lmax")).c_str(), fmt_num(r.est.detail("xi_at_three_quarter_lmax")).c_str(),
        fmt_num(r.est.range_max).c_str(), fmt_num(*r.est.value).c_str(),
        fmt_num(100 * r.est.detail("relative_change_three_quarter_to_full"), 3).c_str());
  }
  if (!el.source.empty())
    std::printf("xi_el from %s; regime threshold xi/xi_el = 1.25 (seed paper, Eq. 3 ratio)\n", el.source.c_str());
  if (!el.warning.empty()) std::printf("%s\n", el.warning.c_str());
  (void)scan;
  std::string method = "-";
  for (const auto& r : rows)
    if (r.est.applicable()) {
      method = r.est.error_method;
      break;
    }
  std::printf("errors: %s\n", method.c_str());
}

nlohmann::json row_json(const Row& r) {
  const auto& e = r.est;
  nlohmann::json j = {{"estimator", std::string(estimator_name(e.estimator))}, {"applicable", e.applicable()}};
  if (!e.applicable()) {
    j["not_applicable"] = e.not_applicable;
    j["rule"] = e.rule;
    return j;
  }
  j["xi"] = *e.value;
  j["standard_error"] = num(e.standard_error);
  j["error_method"] = e.error_method;
  j["fit_standard_error"] = num(e.fit_standard_error);
  j["chi2"] = num(e.chi2);
  j["dof"] = num(e.dof);
  j["p_value"] = num(e.p_value);
  j["range"] = {num(e.range_min), num(e.range_max)};
  j["points"] = e.points;
  j["rule"] = e.rule;
  nlohmann::json d = nlohmann::json::object();
  for (const auto& [k, v] : e.details) d[k] = num(v);
  j["details"] = d;
  if (r.ratio) {
    j["xi_el"] = num(r.xi_el);
    j["xi_el_standard_error"] = num(r.xi_el_se);
    j["ratio_to_xi_el"] = num(r.ratio->ratio);
    j["ratio_standard_error"] = num(r.ratio->standard_error);
    j["regime"] = r.ratio->regime;
    j["near_threshold"] = r.ratio->near_threshold;
  }
  return j;
}

void write_results(const std::string& out, const XiCommandOptions& o, const CommandContext& ctx,
                   const std::vector<Row>& rows, const XiEl& el, const CutoffScan& scan) {
  std::vector<std::string> inputs{o.input};
  if (!el.source.empty() && el.source.rfind("value ", 0) != 0) inputs.push_back(o.xi_el);
  const formats::Provenance p = make_provenance("xi", ctx.command_line, xi_table().provenance(o), inputs);
  formats::XiResults x;
  x.source = source_of(o);
  x.xi_el_source = el.source;
  x.regime_threshold = network_threshold;
  for (const auto& r : rows) {
    const auto& e = r.est;
    formats::XiEstimatorResult f;
    f.name = std::string(estimator_name(e.estimator));
    f.applicable = e.applicable();
    f.value = e.value.value_or(std::numeric_limits<double>::quiet_NaN());
    f.standard_error = e.applicable() ? e.standard_error : std::numeric_limits<double>::quiet_NaN();
    f.fit_standard_error = e.fit_standard_error;
    f.chi2 = e.chi2;
    f.dof = e.dof;
    f.p_value = e.p_value;
    f.range_min = e.range_min;
    f.range_max = e.range_max;
    f.replicates = static_cast<std::int64_t>(e.replicates);
    f.replicates_applicable = static_cast<std::int64_t>(e.replicates_applicable);
    f.points = static_cast<std::int64_t>(e.points);
    f.not_applicable = e.not_applicable;
    f.rule = e.rule;
    f.error_method = e.error_method;
    f.details = e.details;
    if (r.ratio)
      f.ratio = formats::XiRatioResult{r.xi_el, r.xi_el_se, r.ratio->ratio, r.ratio->standard_error, r.ratio->regime};
    x.estimators.push_back(std::move(f));
  }
  x.cutoff_scan_lmax = scan.lmax;
  x.cutoff_scan_xi = scan.xi;
  formats::ResultsWriter w(out, formats::ResultsWriter::Mode::update);
  formats::write(w, p, x);
  w.commit();
}

// A trajectory as input: C is computed first by the corr subcommand itself (same library, same
// defaults, same /corr layout), into the output results file.
void compute_corr(const std::string& run, const std::string& out, const std::string& extra, CommandContext& ctx) {
  std::vector<std::string> args{"corr", run, "-o", out, "-q"};
  const auto forwarded = split_arguments(extra);
  // No second run to pool, no other output: the same rules as batch's forwarded options.
  check_subcommand_args(add_corr_command, args, forwarded, {}, "--corr-args '" + extra + "'");
  args.insert(args.end(), forwarded.begin(), forwarded.end());
  const std::string line =
      ctx.command_line + "  [corr step: corr " + run + " -o " + out + (extra.empty() ? "" : " " + extra) + "]";
  if (run_subcommand(add_corr_command, args, line, "--corr-args '" + extra + "'") != 0)
    throw std::runtime_error(run + ": the corr step failed");
}

void run_xi(XiCommandOptions o, CommandContext& ctx) {
  const std::vector<Estimator> list = parse_estimator_list(o.estimators);  // checked as parsed (xi_table)
  bool trajectory = false;
  {
    const formats::ResultsReader r(o.input);
    if (!r.has(formats::ResultsGroup::corr)) {
      if (!r.exists("/h5md")) r.require(formats::ResultsGroup::corr);
      trajectory = true;
    }
  }
  if (!trajectory && !o.corr_args.empty())
    throw std::runtime_error("--corr-args: only for a trajectory input (" + o.input + " already holds /corr)");
  const XiEl el = resolve_xi_el(o, list);  // before any output: a bad reference writes nothing
  if (trajectory) {
    if (o.output.empty()) {
      std::string stem = o.input;
      if (stem.size() > 3 && stem.ends_with(".h5")) stem.resize(stem.size() - 3);
      o.output = stem + ".results.h5";
    }
    compute_corr(o.input, o.output, o.corr_args, ctx);
    if (!o.json) std::printf("C(l) computed from the trajectory %s into %s /corr\n", o.input.c_str(), o.output.c_str());
    o.input = o.output;
  }
  CutoffScan scan;
  std::size_t blocks = 0;
  std::string time_average;
  const auto ests = estimate_all(o.input, o, list, &scan, &blocks, &time_average);
  std::vector<Row> rows;
  for (std::size_t i = 0; i < ests.size(); ++i) {
    Row r;
    r.est = ests[i];
    if (!el.per_estimator.empty() && r.est.applicable()) {
      r.xi_el = el.per_estimator[i].first;
      r.xi_el_se = el.per_estimator[i].second;
      if (std::isfinite(r.xi_el)) r.ratio = xi_ratio(*r.est.value, r.est.standard_error, r.xi_el, r.xi_el_se);
    }
    rows.push_back(r);
  }
  const std::string out = o.output.empty() ? o.input : o.output;
  write_results(out, o, ctx, rows, el, scan);
  if (o.json) {
    nlohmann::json j = {{"input", o.input},
                        {"output", out},
                        {"source", source_of(o)},
                        {"blocks", blocks},
                        {"xi_el_source", el.source},
                        {"xi_el_warning", el.warning},
                        {"time_average", time_average}};
    nlohmann::json a = nlohmann::json::array();
    for (const auto& r : rows) a.push_back(row_json(r));
    j["estimators"] = a;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_table(rows, o, el, scan, blocks, time_average);
    std::printf("written: %s /xi\n", out.c_str());
  }
}

}  // namespace

void add_xi_command(CLI::App& app, CommandContext& ctx) {
  add_table_command(
      app, ctx, "xi",
      "Correlation length xi from stored C(l) (the /corr group of `corr`), by five estimators side by side:\n"
      "integral_ratio (Eq. 3), envelope, damped_oscillation, ornstein_zernike (S(k), fft only), second_moment;\n"
      "each with a block-bootstrap error, fit quality and the range used. --xi-el adds xi/xi_el and the regime\n"
      "(binary-collision below 1.25, network above). Writes /xi (other groups kept). See docs/analyses/xi.md.",
      xi_table(), run_xi);
}

}  // namespace grancorr::analyze
