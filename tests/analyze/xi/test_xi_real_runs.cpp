// Issue 20 §1: the ξ estimators on real sheared runs. C(ℓ) of hard grains starts with a contact
// shell (no pair closer than the smallest contact distance, then a lobe ending abruptly at the
// largest one) whose structure is the size distribution, not a decay; before the fix the envelope
// fitted that lobe (0.1–0.5 here, 0.06–0.19σ on 2500-grain runs) and the noise rule stopped at its
// end (ℓ ≈ 1.75). Every estimator must now fit beyond the shell and return a decay length there, or
// decline. Known answers: the largest contact distance from the run's own diameters; an
// independent χ² scan written here; the integral ratio of the tail where it has a single sign.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "test_xi_synthetic.hpp"
#include "xi_real_runs.hpp"

using namespace grancorr;
using namespace grancorr::analyze;

namespace {

const std::string analyze_exe = GRANCORR_ANALYZE_EXE;
const std::string samples = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/";
const char* const runs[] = {"dense_nu0.80_e0.5_mu0", "transition_nu0.70_e0.5_mu0", "dilute_nu0.30_e0.9_mu0",
                            "frictional_nu0.76_e0_mu0.5"};

// corr of a data sample (direct, all frames; extra corr options), computed once per test process.
const formats::CorrResults& corr_of(const std::string& run, const std::string& options = "") {
  static test::TempDir dir;
  static std::map<std::string, formats::CorrResults> cache;
  const std::string key = run + options;
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const std::string out = dir.file(std::to_string(cache.size()) + ".results.h5");
  const auto r = test::run_command(analyze_exe + " corr " + samples + run + ".h5 --method direct --threads 1 -q " +
                                   options + " -o " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return cache.emplace(key, xi_real::read(out)).first->second;
}

// The largest |y_b − Σ_k w_k y_kb / Σ_k w_k| over the curve's bins, relative to its largest |y|.
double reaveraging_error(const Curve& c, const std::vector<double>& w) {
  double worst = 0, scale = 0;
  for (std::size_t b = 0; b < c.y.size(); ++b) {
    double num = 0, den = 0;
    for (std::size_t k = 0; k < c.blocks.size(); ++k) num += w[k] * c.blocks[k][b], den += w[k];
    worst = std::max(worst, std::abs(c.y[b] - num / den));
    scale = std::max(scale, std::abs(c.y[b]));
  }
  return worst / scale;
}

// The largest and smallest possible contact distances (d_i + d_j)/2 of the run's grains.
std::pair<double, double> contact_distances(const std::string& run) {
  formats::TrajectoryReader t(samples + run + ".h5");
  std::vector<double> d = t.diameter();
  std::sort(d.begin(), d.end());
  return {0.5 * (d[0] + d[1]), 0.5 * (d[d.size() - 1] + d[d.size() - 2])};
}

XiOptions opts() {
  XiOptions o;
  o.bootstrap_options.replicates = 100;
  return o;
}

// Independent of the envelope's fit: the weighted χ² of A e^(−ℓ/ξ) on the same bins, minimised over
// a fine logarithmic grid of ξ with A in closed form, then refined by golden section.
double chi2_scan_xi(const Curve& c, double lo, double hi) {
  auto chi2 = [&](double xi) {
    double sxy = 0, sxx = 0;
    for (std::size_t b = 0; b < c.x.size(); ++b) {
      if (c.x[b] < lo - 1e-12 || c.x[b] > hi + 1e-12 || !(c.se[b] > 0)) continue;
      const double f = std::exp(-(c.x[b] - lo) / xi), w = 1 / (c.se[b] * c.se[b]);
      sxy += w * f * c.y[b];
      sxx += w * f * f;
    }
    const double a = sxy / sxx;
    double s = 0;
    for (std::size_t b = 0; b < c.x.size(); ++b) {
      if (c.x[b] < lo - 1e-12 || c.x[b] > hi + 1e-12 || !(c.se[b] > 0)) continue;
      const double r = (c.y[b] - a * std::exp(-(c.x[b] - lo) / xi)) / c.se[b];
      s += r * r;
    }
    return s;
  };
  double best = 0.01, best_v = chi2(best);
  for (int j = 1; j <= 2000; ++j) {
    const double xi = 0.01 * std::pow(1e4, j / 2000.0);
    if (const double v = chi2(xi); v < best_v) best_v = v, best = xi;
  }
  double a = best / 1.01, b = best * 1.01;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 100; ++it) {
    const double x1 = b - g * (b - a), x2 = a + g * (b - a);
    (chi2(x1) < chi2(x2) ? b : a) = chi2(x1) < chi2(x2) ? x2 : x1;
  }
  return 0.5 * (a + b);
}

}  // namespace

TEST_CASE("real runs: the curve's block samples re-average to it with their stored weights", "[xi][real]") {
  // The bootstrap averages resampled blocks with Curve::block_weights, so these must be the
  // weights whose weighted mean of the blocks is the curve itself (FORMAT.md /corr/blocks/weight).
  // Pooled C = Σ_t S_t / Σ_t N_t: each block's C is its own ratio, and re-averages exactly only
  // weighted by its Σ F·F; weighted by its frames it gives another curve (a dense run's force
  // scale varies from block to block). Exact identities: 1e-10 of max|C| is rounding of sums
  // over ~10 blocks of doubles; the frames' misfit on this run is 0.13, far above it.
  const std::string run = "dense_nu0.80_e0.5_mu0";
  const formats::CorrResults& pooled = corr_of(run, "--time-average pooled");
  REQUIRE(pooled.time_average == "pooled");
  REQUIRE(pooled.blocks);
  REQUIRE(pooled.blocks->frames.size() >= 4);
  const Curve c = curve_from_corr(pooled, false);
  CHECK(c.block_weights == pooled.blocks->weight);
  CHECK(reaveraging_error(c, c.block_weights) < 1e-10);
  const double with_frames = reaveraging_error(c, pooled.blocks->frames);
  INFO("re-averaged with the frames: " << with_frames);
  CHECK(with_frames > 1e-4);  // the case under test occurs: the frames would give another curve

  // Per-frame C is a mean over frames: its weights are the frames.
  const formats::CorrResults& per_frame = corr_of(run);
  REQUIRE(per_frame.time_average == "per-frame");
  REQUIRE(per_frame.blocks);
  const Curve cf = curve_from_corr(per_frame, false);
  CHECK(cf.block_weights == per_frame.blocks->frames);
  CHECK(reaveraging_error(cf, cf.block_weights) < 1e-10);

  // C_pair is a ratio estimator: re-averaged with the frames, as documented.
  const Curve cp = curve_from_corr(pooled, true);
  CHECK(cp.block_weights == pooled.blocks->frames);
}

TEST_CASE("real runs: the contact shell is found from the data, at the run's contact distances", "[xi][real]") {
  for (const char* run : runs) {
    INFO(run);
    const Curve c = xi_real::c_of_l(corr_of(run));
    const ContactShell sh = contact_shell(c);
    INFO(sh.rule);
    REQUIRE(sh.found);
    const auto [dmin, dmax] = contact_distances(run);
    const double dl = c.edges[1] - c.edges[0];
    // The shell starts at the lower edge of the first bin holding a pair, and ends within [d_max − dl, d_max + 3 dl]:
    // the edge is found in the bin holding d_max (or one before, when its few contacts are within the noise), and the
    // shell keeps one bin of margin after it. (A pair at d_min puts a value in the bin holding it; when the two
    // smallest grains never touched, the first value lies a little higher.)
    CHECK(sh.start > dmin - dl);
    CHECK(sh.start <= dmin + 2 * dl);
    CHECK(sh.end >= dmax - dl);
    CHECK(sh.end <= dmax + 3 * dl);
  }
}

TEST_CASE("real runs: every estimator fits beyond the contact shell, or declines with a reason", "[xi][real]") {
  for (const char* run : runs) {
    INFO(run);
    const formats::CorrResults& corr = corr_of(run);
    for (bool pair : {false, true}) {
      INFO("C_pair " << pair);
      const Curve c = xi_real::c_of_l(corr, pair);
      const ContactShell sh = contact_shell(c);
      REQUIRE(sh.found);
      for (Estimator e : {Estimator::envelope, Estimator::damped_oscillation}) {
        const XiEstimate r = estimate_xi(e, c, opts());
        INFO(estimator_name(e) << ": " << (r.applicable() ? std::to_string(*r.value) : r.not_applicable) << " range ["
                               << r.range_min << ", " << r.range_max << "]");
        if (!r.applicable()) {
          CHECK_FALSE(r.not_applicable.empty());
          continue;
        }
        // Before the fix: the envelope fitted [1.355, 1.703] (dense) and [1.494, 1.703] (transition),
        // inside the shell, giving 0.51 and 0.10.
        CHECK(r.range_min >= sh.end);
        CHECK(r.range_max > r.range_min);
        CHECK(*r.value > 0);
        CHECK(std::isfinite(r.standard_error));
      }
      for (Estimator e : {Estimator::integral_ratio, Estimator::second_moment}) {
        // Eq. 3 and its second-moment variant integrate C from ℓ = 0, shell included (the paper's
        // definition, on which ξ_el and the 1.25 threshold rest): the length must lie beyond the
        // shell's start, since C vanishes below it.
        const XiEstimate r = estimate_xi(e, c, opts());
        INFO(estimator_name(e) << ": " << (r.applicable() ? std::to_string(*r.value) : r.not_applicable));
        if (!r.applicable()) {
          CHECK_FALSE(r.not_applicable.empty());
          continue;
        }
        if (e == Estimator::integral_ratio) CHECK(*r.value > sh.start);
      }
    }
  }
}

TEST_CASE("real runs: the envelope's decay fit equals an independent χ² scan on its own bins", "[xi][real]") {
  int applicable = 0;
  for (const char* run : runs) {
    INFO(run);
    const Curve c = xi_real::c_of_l(corr_of(run));
    const XiEstimate r = xi_envelope(c, opts());
    if (!r.applicable() || r.detail("extrema_mode") != 0.0) continue;
    ++applicable;
    const double scan = chi2_scan_xi(c, r.range_min, r.range_max);
    INFO("envelope " << *r.value << ", scan " << scan);
    // Both minimise the same χ²; the scan's golden section ends at 10⁻⁶ relative and the fit at
    // its 10⁻⁸ tolerances.
    CHECK(*r.value == Approx(scan).epsilon(1e-4));
  }
  CHECK(applicable >= 1);  // the case under test occurs (the dense and transition runs)
}

TEST_CASE("real runs: where the tail beyond the shell has one sign, the envelope agrees with its integral ratio",
          "[xi][real]") {
  // For C = A e^(−(ℓ−ℓ0)/ξ) on [ℓ0, L], ∫(ℓ−ℓ0)C/∫C = ξ[1 − x e^(−x)/(1 − e^(−x))], x = (L − ℓ0)/ξ:
  // the integral ratio of the tail, another estimator of the same decay length, with its own
  // bootstrap error. Compared within 3 combined standard errors (plus the truncation factor).
  int compared = 0;
  for (const char* run : runs) {
    INFO(run);
    const Curve c = xi_real::c_of_l(corr_of(run));
    const XiEstimate env = xi_envelope(c, opts());
    if (!env.applicable() || env.detail("extrema_mode") != 0.0) continue;
    Curve tail = c;
    for (double& v : tail.x) v -= env.range_min;
    for (double& v : tail.edges) v -= env.range_min;
    XiOptions o = opts();
    o.x_min = 0;
    o.x_max = env.range_max - env.range_min;
    const XiEstimate ratio = xi_integral_ratio(tail, o);
    INFO("envelope " << *env.value << " ± " << env.standard_error << ", tail ratio "
                     << (ratio.applicable() ? *ratio.value : -1) << " ± " << ratio.standard_error << " "
                     << ratio.not_applicable);
    if (!ratio.applicable()) continue;
    ++compared;
    const double x = o.x_max / *env.value;
    const double trunc = 1 - x * std::exp(-x) / (1 - std::exp(-x));
    CHECK(std::abs(*env.value * trunc - *ratio.value) <=
          3 * std::hypot(env.standard_error * trunc, ratio.standard_error));
  }
  CHECK(compared >= 1);
}

TEST_CASE("real runs: the noise rule searches beyond the contact shell", "[xi][real]") {
  for (const char* run : {"dense_nu0.80_e0.5_mu0", "transition_nu0.70_e0.5_mu0"}) {
    INFO(run);
    const Curve c = xi_real::c_of_l(corr_of(run));
    const ContactShell sh = contact_shell(c);
    XiOptions o = opts();
    o.lmax_rule = LmaxRule::noise;
    const XiEstimate r = xi_integral_ratio(c, o);
    INFO(r.rule << " → " << r.range_max);
    REQUIRE(r.applicable());
    // Before the fix the rule ended inside the shell (range_max = 1.738, the upper edge of its
    // last bin with |C| > 3 se). Now it never ends inside it; where the tail beyond is significant
    // (dense: −0.005 ± 0.0018 per bin from 2.3 to 3.2, a coherent tail to ℓ ≈ 4.5) it follows the
    // tail; where it is not (transition: 300 grains, |C| < 2 se beyond the shell) it ends with
    // the shell and says so.
    CHECK(r.range_max >= sh.end - 1e-9);
    if (std::string(run).rfind("dense", 0) == 0) CHECK(r.range_max > sh.end + 2.0);
    if (r.range_max < sh.end + 1e-9) CHECK_THAT(r.rule, Catch::Contains("end of the contact shell"));
  }
}

TEST_CASE("synthetic shell: a hard core, a contact lobe and an exponential tail", "[xi][real]") {
  // C = 0 below ℓ = 1 (no pairs), −0.5 on [1, 1.4) (the contact lobe), then 0.1 e^(−(ℓ−1.4)/2).
  xi_test::Spec s;
  s.noise = 0.0005;
  s.seed = 11;
  const auto truth = [](double l) { return l < 1.0 ? 0.0 : l < 1.4 ? -0.5 : 0.1 * std::exp(-(l - 1.4) / 2.0); };
  Curve c = xi_test::make_curve(s, truth);
  for (std::size_t b = 0; b < c.x.size(); ++b)  // no pair below contact: no value and no error
    if (c.x[b] < 1.0) {
      c.y[b] = 0;
      c.se[b] = 0;
      for (auto& blk : c.blocks) blk[b] = 0;
    }
  const ContactShell sh = contact_shell(c);
  INFO(sh.rule);
  REQUIRE(sh.found);
  CHECK(sh.start == Approx(1.0));
  CHECK(sh.end == Approx(1.5));  // the edge bin [1.4, 1.45) and one of margin belong to the shell
  XiOptions o = opts();
  const XiEstimate env = xi_envelope(c, o);
  INFO(env.rule << " " << env.not_applicable);
  REQUIRE(env.applicable());
  // Noise 0.0005 per bin against a tail of 0.1: ξ to a few per cent (bootstrap error checked).
  CHECK(std::abs(*env.value - 2.0) <= 3 * env.standard_error);
  CHECK(env.standard_error < 0.1);
  o.skip_contact_shell = false;  // the old behaviour: the lobe itself
  const XiEstimate old = xi_envelope(c, o);
  CHECK((!old.applicable() || old.range_min < 1.4));
}

TEST_CASE("synthetic: an exponential from ℓ = 0 has no shell and is not cut", "[xi][real]") {
  xi_test::Spec s;
  s.noise = 0.001;
  const Curve c = xi_test::make_curve(s, xi_test::exponential(1.0));
  CHECK_FALSE(contact_shell(c).found);
  XiOptions o = opts();
  o.bootstrap = false;
  const XiEstimate env = xi_envelope(c, o);
  REQUIRE(env.applicable());
  CHECK(env.range_min < 0.05);
  CHECK(*env.value == Approx(1.0).epsilon(0.02));  // noise 0.1 % of C(0): ξ to ≈ 0.5 %
}
