// grancorr-analyze aniso RESULTS.h5: the angular dependence ξ(θ) of the correlation length and the
// fit of Eq. 5 (seed paper), from the stored C(ℓ,θ) of the /corr group. Writes /aniso
// (analyze/README-xi.md) and prints a summary.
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
      {"--estimator", &O::estimator, "Estimator of xi(theta): integral_ratio, envelope, damped_oscillation, second_moment",
       parsed_by([](const std::string& s) {
         if (uses_structure_factor(parse_estimator(s)))
           throw std::invalid_argument(s + ": xi(theta) needs an estimator of C(l,theta), not of S(k)");
       })},
      {"--normalisation", &O::normalisation, "eq2 (C_theta) or pair (C_pair_theta)", one_of({"eq2", "pair"})},
      {"--harmonics", &O::harmonics, "Highest harmonic n (cos 2n theta, sin 2n theta) of the extended fit", at_least(1)},
      {"--lmin", &O::lmin, "Lower end of the l range"},
      {"--lmax", &O::lmax, "Upper end of the l range (default: --lmax-rule)"},
      {"--lmax-rule", &O::lmax_rule, "all or noise (see `xi --help`)",
       parsed_by([](const std::string& s) { (void)parse_lmax_rule(s); })},
      {"--noise-sigma", &O::noise_sigma, "Noise floor of |C| in standard errors", positive()},
      {"--bootstrap", &O::bootstrap, "Bootstrap replicates (0: errors from the fit only)", at_least(0)},
      {"--seed", &O::seed, "Seed of the bootstrap generator (GSL mt19937)"},
      {"-o,--output", &O::output, "Results file to write /aniso into (default: the input)"},
      {"--json", &O::json, "Print the results as JSON instead of the summary"},
  };
  return table;
}

AngularCorrelation read_c_theta(const std::string& file, bool pair, std::string* blocks_note) {
  formats::ResultsReader r(file);
  if (!r.exists("/corr")) {
    if (r.exists("/h5md"))
      throw std::runtime_error(file + ": a trajectory, not a results file; run `grancorr-analyze corr " + file +
                               " -o RESULTS.h5` first");
    bad(file, "/corr", "no correlation results in this file (run `grancorr-analyze corr`)");
  }
  const auto l = need_corr_dataset(r, file, "/corr/l_centers");
  const auto le = need_corr_dataset(r, file, "/corr/l_edges");
  const auto th = need_corr_dataset(r, file, "/corr/theta_centers");
  const std::string name = pair ? "C_pair_theta" : "C_theta";
  const auto c = need_corr_dataset(r, file, "/corr/" + name);
  const auto ce = need_corr_dataset(r, file, "/corr/" + name + "_err");
  const std::size_t nl = l.data.size(), nt = th.data.size();
  if (le.data.size() != nl + 1) bad(file, "/corr/l_edges", fmt::format("{} edges for {} bins", le.data.size(), nl));
  for (const auto* d : {&c, &ce})
    if (d->shape.size() != 2 || d->shape[0] != nl || d->shape[1] != nt)
      bad(file, "/corr/" + name, fmt::format("expected shape [{}, {}]", nl, nt));
  AngularCorrelation ac;
  ac.theta = th.data;
  ac.curves.resize(nt);
  for (std::size_t it = 0; it < nt; ++it) {
    Curve& cv = ac.curves[it];
    cv.x = l.data;
    cv.edges = le.data;
    cv.y.resize(nl);
    cv.se.resize(nl);
    for (std::size_t il = 0; il < nl; ++il) {
      cv.y[il] = c.data[il * nt + it];
      cv.se[il] = ce.data[il * nt + it];
    }
  }
  const std::string bl = "/corr/blocks/" + name;
  if (r.exists(bl)) {
    const auto b = r.read(bl);
    if (b.shape.size() != 3 || b.shape[1] != nl || b.shape[2] != nt)
      bad(file, bl, fmt::format("expected shape [blocks, {}, {}]", nl, nt));
    std::vector<double> w;
    if (r.exists("/corr/blocks/frames")) w = r.read("/corr/blocks/frames").data;
    for (std::size_t it = 0; it < nt; ++it) {
      auto& cv = ac.curves[it];
      cv.blocks.assign(b.shape[0], std::vector<double>(nl));
      for (std::size_t k = 0; k < b.shape[0]; ++k)
        for (std::size_t il = 0; il < nl; ++il) cv.blocks[k][il] = b.data[(k * nl + il) * nt + it];
      if (w.size() == b.shape[0]) cv.block_weights = w;
    }
    *blocks_note = fmt::format("{} block samples of {}", b.shape[0], name);
  } else {
    *blocks_note = fmt::format("no block samples of {} in the file: parametric bootstrap from the per-bin errors "
                               "(ignores correlations between bins)",
                               name);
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
    const formats::Provenance p =
        make_provenance("aniso", ctx.command_line, aniso_table().provenance(o),
                        {o.input});
    formats::ResultsWriter w(out, formats::ResultsWriter::Mode::update);
    w.begin_group("aniso", p);
    const std::string g = "/aniso";
    const auto nt = static_cast<std::uint64_t>(r.theta.size());
    w.write(g + "/theta", r.theta, {nt});
    std::vector<double> xi(r.xi.size()), xse(r.xi.size());
    std::vector<std::string> why(r.xi.size());
    for (std::size_t j = 0; j < r.xi.size(); ++j) {
      xi[j] = r.xi[j].value.value_or(std::numeric_limits<double>::quiet_NaN());
      xse[j] = r.xi[j].standard_error;
      why[j] = r.xi[j].not_applicable;
    }
    w.write(g + "/xi", xi, {xi.size()});
    w.write(g + "/xi_se", xse, {xse.size()});
    w.write_strings(g + "/xi_not_applicable", why);
    // Text as string datasets (see xi_command.cpp: HDF5 1.10.8 cannot copy dense vlen-string attributes).
    w.write_strings(g + "/info/estimator", {std::string(estimator_name(ao.estimator))});
    w.write_strings(g + "/info/source", {std::string(o.normalisation == "pair" ? "/corr/C_pair_theta" : "/corr/C_theta")});
    w.write_strings(g + "/info/not_applicable", {r.not_applicable});
    w.write_strings(g + "/info/error_method", {r.error_method});
    w.write_strings(g + "/info/blocks", {blocks_note});
    w.write_strings(g + "/info/model", {std::string("xi(theta)/<xi> = 1 - a0 sin 2(theta - theta0), linear in a0 cos 2theta0, "
                                                    "a0 sin 2theta0; weights 1/se^2 of the ratios")});
    w.attribute(g, "applicable", static_cast<std::int64_t>(r.applicable() ? 1 : 0));
    if (r.applicable()) {
      w.write(g + "/ratio", r.ratio, {nt});
      w.write(g + "/ratio_se", r.ratio_se, {nt});
      for (const auto& [k, v] : std::vector<std::pair<std::string, double>>{
               {"mean_xi", r.mean_xi}, {"mean_xi_se", r.mean_xi_se}, {"a0", r.a0}, {"a0_se", r.a0_se},
               {"a0_fit_se", r.a0_fit_se}, {"theta0", r.theta0}, {"theta0_se", r.theta0_se},
               {"theta0_fit_se", r.theta0_fit_se}, {"chi2", r.chi2}, {"dof", r.dof}, {"p_value", r.p_value},
               {"extended_chi2", r.extended_chi2}, {"extended_dof", r.extended_dof},
               {"extended_p_value", r.extended_p_value}, {"theta_max", r.theta_max}, {"theta_max_se", r.theta_max_se},
               {"theta_max_bin", r.theta_max_bin}, {"compression_offset", r.compression_offset}})
        w.attribute(g, k, v);
      std::vector<std::int64_t> n;
      std::vector<double> cc, ss, amp, ase;
      for (const auto& h : r.harmonics) {
        n.push_back(h.n);
        cc.push_back(h.cos_coef);
        ss.push_back(h.sin_coef);
        amp.push_back(h.amplitude);
        ase.push_back(h.amplitude_se);
      }
      const auto nh = static_cast<std::uint64_t>(n.size());
      w.write(g + "/harmonics/n", n, {nh});
      w.write(g + "/harmonics/cos", cc, {nh});
      w.write(g + "/harmonics/sin", ss, {nh});
      w.write(g + "/harmonics/amplitude", amp, {nh});
      w.write(g + "/harmonics/amplitude_se", ase, {nh});
    }
    w.commit();
  }

  if (o.json) {
    nlohmann::json j = {{"input", o.input}, {"output", out}, {"estimator", std::string(estimator_name(ao.estimator))},
                        {"applicable", r.applicable()}, {"blocks", blocks_note}, {"error_method", r.error_method}};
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
  std::printf("%s: xi(theta) by %s from /corr/%s; %s\n", o.input.c_str(), std::string(estimator_name(ao.estimator)).c_str(),
              o.normalisation == "pair" ? "C_pair_theta" : "C_theta", blocks_note.c_str());
  if (!r.applicable()) {
    std::printf("not applicable: %s\nwritten: %s /aniso\n", r.not_applicable.c_str(), out.c_str());
    return;
  }
  std::printf("%10s %10s %10s %10s %10s\n", "theta", "xi", "se", "xi/<xi>", "se");
  for (std::size_t j = 0; j < r.theta.size(); ++j)
    std::printf("%10.4f %10.4g %10.3g %10.4f %10.3g\n", r.theta[j], *r.xi[j].value, r.xi[j].standard_error, r.ratio[j],
                r.ratio_se[j]);
  std::printf("<xi> = %.4g ± %.2g\n", r.mean_xi, r.mean_xi_se);
  std::printf("Eq. 5: a0 = %.4f ± %.4f (fit %.4f), theta0 = %.4f ± %.4f rad; chi2/dof = %.3g/%g, p = %.3g\n", r.a0, r.a0_se,
              r.a0_fit_se, r.theta0, r.theta0_se, r.chi2, r.dof, r.p_value);
  std::printf("max of xi at theta = %.4f ± %.4f rad (bin %.4f); offset from the compressional axis 3pi/4: %+.4f rad\n",
              r.theta_max, r.theta_max_se, r.theta_max_bin, r.compression_offset);
  for (const auto& h : r.harmonics)
    std::printf("harmonic n=%d (cos/sin %dtheta): amplitude %.4f ± %.4f (%.1f se)\n", h.n, 2 * h.n, h.amplitude,
                h.amplitude_se, h.significance());
  std::printf("extended fit (n <= %zu): chi2/dof = %.3g/%g, p = %.3g\nerrors: %s\nwritten: %s /aniso\n",
              r.harmonics.size(), r.extended_chi2, r.extended_dof, r.extended_p_value, r.error_method.c_str(), out.c_str());
}

}  // namespace

void add_aniso_command(CLI::App& app, CommandContext& ctx) {
  auto opt = std::make_shared<AnisoCommandOptions>();
  auto* sub = app.add_subcommand(
      "aniso",
      "Anisotropy of the correlation length from stored C(l,theta) (/corr of `corr`): xi(theta) per angular bin\n"
      "(default estimator: integral_ratio), xi(theta)/<xi>, the Eq. 5 fit 1 - a0 sin 2(theta - theta0) with\n"
      "block-bootstrap errors, higher pi-periodic harmonics, and the angle of maximum xi against 3pi/4.\n"
      "Writes /aniso (other groups kept). See analyze/README-xi.md.");
  aniso_table().add_to(*sub, *opt);
  sub->callback([opt, &ctx] {
    if (!ctx.check_only) run_aniso(*opt, ctx);
  });
}

}  // namespace grancorr::analyze
