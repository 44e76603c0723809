// grancorr-analyze aniso RESULTS.h5: the angular dependence ξ(θ) of the correlation length and the
// fit of Eq. 5 (seed paper), from the stored C(ℓ,θ) of the /corr group. Writes /aniso
// (docs/analyses/xi.md) and prints a summary.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/stats/bootstrap.hpp"
#include "grancorr/analyze/xi/anisotropy.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/analyze/xi/xi_estimators.hpp"
#include "grancorr/formats/results_file.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {

struct AnisoCommandOptions {
  std::string input;
  std::string estimator = std::string(estimator_name(AnisotropyOptions{}.estimator));
  std::string normalisation = "eq2";
  int harmonics = AnisotropyOptions{}.harmonics;
  double lmin = XiOptions{}.x_min;  // NaN: the estimator's default
  double lmax = XiOptions{}.x_max;
  std::string lmax_rule = "all";
  double noise_sigma = XiOptions{}.noise_sigma;
  std::size_t bootstrap = BootstrapOptions{}.replicates;
  std::uint64_t seed = BootstrapOptions{}.seed;
  std::string output;
  bool json = false;
};

const OptionTable<AnisoCommandOptions>& aniso_table() {
  using O = AnisoCommandOptions;
  static const OptionTable<O> table{
      {"input", &O::input, "Results file with a /corr group (from `grancorr-analyze corr`)", required},
      {"--estimator", &O::estimator,
       "Estimator of xi(theta): integral_ratio, envelope, damped_oscillation, second_moment",
       parsed_by([](const std::string& s) {
         if (uses_structure_factor(parse_estimator(s)))
           throw std::invalid_argument(s + ": xi(theta) needs an estimator of C(l,theta), not of S(k)");
       })},
      {"--normalisation", &O::normalisation, "eq2 (C_theta) or pair (C_pair_theta)", one_of({"eq2", "pair"})},
      {"--harmonics", &O::harmonics, "Highest harmonic n (cos 2n theta, sin 2n theta) of the extended fit",
       in_range(1, 100)},
      {"--lmin", &O::lmin, "Lower end of the l range", at_least(0.0)},
      {"--lmax", &O::lmax, "Upper end of the l range (default: --lmax-rule)", positive()},
      {"--lmax-rule", &O::lmax_rule, "all or noise (see `xi --help`)",
       parsed_by([](const std::string& s) { (void)parse_lmax_rule(s); })},
      {"--noise-sigma", &O::noise_sigma, "Noise floor of |C| in standard errors", positive()},
      {"--bootstrap", &O::bootstrap, "Bootstrap replicates (0: errors from the fit only)", in_range(0, max_replicates)},
      {"--seed", &O::seed, "Seed of the bootstrap generator (GSL mt19937)"},
      {"-o,--output", &O::output, "Results file to write /aniso into (default: the input)"},
      {"--json", &O::json, "Print the results as JSON instead of the summary"},
  };
  return table;
}

AngularCorrelation read_c_theta(const std::string& file, bool pair, std::string* blocks_note) {
  const formats::ResultsReader r(file);
  if (!r.has(formats::ResultsGroup::corr) && r.exists("/h5md"))
    throw std::runtime_error(file + ": a trajectory, not a results file; run `grancorr-analyze corr " + file +
                             " -o RESULTS.h5` first");
  const formats::CorrResults corr = formats::read_corr(r);
  const std::string name = pair ? "C_pair_theta" : "C_theta";
  const auto& c = pair ? corr.C_pair_theta : corr.C_theta;
  const std::size_t nl = corr.l_centers.size(), nt = corr.theta_centers.size();
  AngularCorrelation ac;
  ac.theta = corr.theta_centers;
  ac.curves.resize(nt);
  for (std::size_t it = 0; it < nt; ++it) {
    Curve& cv = ac.curves[it];
    cv.x = corr.l_centers;
    cv.edges = corr.l_edges;
    cv.y.resize(nl);
    cv.se.resize(nl);
    for (std::size_t il = 0; il < nl; ++il) {
      cv.y[il] = c.value[il * nt + it];
      cv.se[il] = c.error[il * nt + it];
    }
  }
  if (corr.blocks) {
    const auto& b = pair ? corr.blocks->C_pair_theta : corr.blocks->C_theta;
    const std::size_t G = corr.blocks->frames.size();
    for (std::size_t it = 0; it < nt; ++it) {
      auto& cv = ac.curves[it];
      cv.blocks.assign(G, std::vector<double>(nl));
      for (std::size_t k = 0; k < G; ++k)
        for (std::size_t il = 0; il < nl; ++il) cv.blocks[k][il] = b[(k * nl + il) * nt + it];
      cv.block_weights = pair ? corr.blocks->frames : corr.blocks->weight;  // as xi (FORMAT.md)
    }
    *blocks_note = fmt::format("{} block samples of {}", G, name);
  } else {
    *blocks_note = fmt::format(
        "no block samples of {} in the file: parametric bootstrap from the per-bin errors "
        "(ignores correlations between bins)",
        name);
  }
  *blocks_note += "; time average " + corr.time_average;
  for (std::size_t it = 0; it < nt; ++it) {  // e.g. fft below the grid spacing (FORMAT.md)
    std::vector<double> count(nl);
    for (std::size_t il = 0; il < nl; ++il) count[il] = corr.pair_count_theta[il * nt + it];
    ac.curves[it] = without_empty_bins(ac.curves[it], count);
  }
  return ac;
}

void run_aniso(const AnisoCommandOptions& o, const CommandContext& ctx) {
  AnisotropyOptions ao;
  ao.estimator = parse_estimator(o.estimator);  // the options are checked as parsed (aniso_table)
  ao.harmonics = o.harmonics;
  ao.xi.x_min = o.lmin;
  ao.xi.x_max = o.lmax;
  ao.xi.lmax_rule = parse_lmax_rule(o.lmax_rule);
  ao.xi.noise_sigma = o.noise_sigma;
  ao.xi.bootstrap_options.replicates = o.bootstrap;
  ao.xi.bootstrap_options.seed = o.seed;
  std::string blocks_note;
  const AngularCorrelation ac = read_c_theta(o.input, o.normalisation == "pair", &blocks_note);
  AnisotropyResult r;
  try {
    r = anisotropy(ac, ao);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(o.input + ": /corr: " + e.what());
  }

  const std::string out = o.output.empty() ? o.input : o.output;
  {
    const formats::Provenance p = make_provenance("aniso", ctx.command_line, aniso_table().provenance(o), {o.input});
    formats::AnisoResults a;
    a.theta = r.theta;
    for (const auto& e : r.xi) {
      a.xi.push_back(e.value.value_or(std::numeric_limits<double>::quiet_NaN()));
      a.xi_se.push_back(e.standard_error);
      a.xi_not_applicable.push_back(e.not_applicable);
    }
    a.estimator = std::string(estimator_name(ao.estimator));
    a.source = formats::dataset_path(o.normalisation == "pair" ? formats::CorrQuantity::C_pair_theta
                                                               : formats::CorrQuantity::C_theta);
    a.not_applicable = r.not_applicable;
    a.error_method = r.error_method;
    a.blocks = blocks_note;
    a.model =
        "xi(theta)/<xi> = 1 - a0 sin 2(theta - theta0), linear in a0 cos 2theta0, a0 sin 2theta0; weights 1/se^2 "
        "of the ratios";
    if (r.applicable()) {
      formats::AnisoFit f{.ratio = r.ratio,
                          .ratio_se = r.ratio_se,
                          .mean_xi = r.mean_xi,
                          .mean_xi_se = r.mean_xi_se,
                          .a0 = r.a0,
                          .a0_se = r.a0_se,
                          .a0_fit_se = r.a0_fit_se,
                          .theta0 = r.theta0,
                          .theta0_se = r.theta0_se,
                          .theta0_fit_se = r.theta0_fit_se,
                          .chi2 = r.chi2,
                          .dof = r.dof,
                          .p_value = r.p_value,
                          .extended_chi2 = r.extended_chi2,
                          .extended_dof = r.extended_dof,
                          .extended_p_value = r.extended_p_value,
                          .theta_max = r.theta_max,
                          .theta_max_se = r.theta_max_se,
                          .theta_max_bin = r.theta_max_bin,
                          .compression_offset = r.compression_offset,
                          .harmonics = {}};
      for (const auto& h : r.harmonics)
        f.harmonics.push_back({h.n, h.cos_coef, h.sin_coef, h.amplitude, h.amplitude_se});
      a.fit = std::move(f);
    }
    formats::ResultsWriter w(out, formats::ResultsWriter::Mode::update);
    formats::write(w, p, a);
    w.commit();
  }

  if (o.json) {
    nlohmann::json j = {{"input", o.input},
                        {"output", out},
                        {"estimator", std::string(estimator_name(ao.estimator))},
                        {"applicable", r.applicable()},
                        {"blocks", blocks_note},
                        {"error_method", r.error_method}};
    if (!r.applicable()) {
      j["not_applicable"] = r.not_applicable;
    } else {
      j["theta"] = r.theta;
      nlohmann::json xs = nlohmann::json::array(), es = nlohmann::json::array();
      for (const auto& e : r.xi) {
        xs.push_back(num(e.value.value_or(std::numeric_limits<double>::quiet_NaN())));
        es.push_back(num(e.standard_error));
      }
      j["xi"] = xs;
      j["xi_se"] = es;
      j["mean_xi"] = {num(r.mean_xi), num(r.mean_xi_se)};
      j["a0"] = {num(r.a0), num(r.a0_se)};
      j["theta0"] = {num(r.theta0), num(r.theta0_se)};
      j["theta_max"] = {num(r.theta_max), num(r.theta_max_se)};
      j["compression_offset"] = num(r.compression_offset);
      j["eq5_chi2_dof_p"] = {num(r.chi2), num(r.dof), num(r.p_value)};
      nlohmann::json hs = nlohmann::json::array();
      for (const auto& h : r.harmonics)
        hs.push_back({{"n", h.n}, {"amplitude", num(h.amplitude)}, {"amplitude_se", num(h.amplitude_se)}});
      j["harmonics"] = hs;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s: xi(theta) by %s from /corr/%s; %s\n", o.input.c_str(),
              std::string(estimator_name(ao.estimator)).c_str(), o.normalisation == "pair" ? "C_pair_theta" : "C_theta",
              blocks_note.c_str());
  if (!r.applicable()) {
    std::printf("not applicable: %s\nwritten: %s /aniso\n", r.not_applicable.c_str(), out.c_str());
    return;
  }
  std::printf("%10s %10s %10s %10s %10s\n", "theta", "xi", "se", "xi/<xi>", "se");
  for (std::size_t j = 0; j < r.theta.size(); ++j)
    std::printf("%10.4f %10.4g %10.3g %10.4f %10.3g\n", r.theta[j], *r.xi[j].value, r.xi[j].standard_error, r.ratio[j],
                r.ratio_se[j]);
  std::printf("<xi> = %.4g ± %.2g\n", r.mean_xi, r.mean_xi_se);
  std::printf("Eq. 5: a0 = %.4f ± %.4f (fit %.4f), theta0 = %.4f ± %.4f rad; chi2/dof = %.3g/%g, p = %.3g\n", r.a0,
              r.a0_se, r.a0_fit_se, r.theta0, r.theta0_se, r.chi2, r.dof, r.p_value);
  std::printf("max of xi at theta = %.4f ± %.4f rad (bin %.4f); offset from the compressional axis 3pi/4: %+.4f rad\n",
              r.theta_max, r.theta_max_se, r.theta_max_bin, r.compression_offset);
  for (const auto& h : r.harmonics)
    std::printf("harmonic n=%d (cos/sin %dtheta): amplitude %.4f ± %.4f (%.1f se)\n", h.n, 2 * h.n, h.amplitude,
                h.amplitude_se, h.significance());
  std::printf("extended fit (n <= %zu): chi2/dof = %.3g/%g, p = %.3g\nerrors: %s\nwritten: %s /aniso\n",
              r.harmonics.size(), r.extended_chi2, r.extended_dof, r.extended_p_value, r.error_method.c_str(),
              out.c_str());
}

}  // namespace

void add_aniso_command(CLI::App& app, CommandContext& ctx) {
  add_table_command(
      app, ctx, "aniso",
      "Anisotropy of the correlation length from stored C(l,theta) (/corr of `corr`): xi(theta) per angular bin\n"
      "(default estimator: integral_ratio), xi(theta)/<xi>, the Eq. 5 fit 1 - a0 sin 2(theta - theta0) with\n"
      "block-bootstrap errors, higher pi-periodic harmonics, and the angle of maximum xi against 3pi/4.\n"
      "Writes /aniso (other groups kept). See docs/analyses/xi.md.",
      aniso_table(), run_aniso);
}

}  // namespace grancorr::analyze
