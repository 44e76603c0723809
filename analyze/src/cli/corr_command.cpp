// grancorr-analyze corr RUN.h5...: the force–force correlation C(ℓ), C(ℓ,θ) of the seed paper
// (Eq. 2), by direct pair sums or by FFT, with block errors; results in /corr of a results file.
// Layout and normalisations: docs/analyses/corr.md.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/correlation/correlation_method.hpp"
#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/correlator.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/correlation/frame_block_reduction.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/progress_line.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {

struct CorrOptions {
  std::vector<std::string> runs;
  std::string method = "auto";
  // Not given (NaN, 0): computed from the data; an explicit value must be valid (> 0).
  double split = std::numeric_limits<double>::quiet_NaN();  // hybrid: direct below this ℓ (5 mean diameters)
  double lmax = std::numeric_limits<double>::quiet_NaN();   // the box limit
  double dl = std::numeric_limits<double>::quiet_NaN();     // σ/20
  int ntheta = 16;
  std::string frames = ":";
  int grid = 0;  // not given: default_grid()
  std::string assignment = assignment_name(FftOptions{}.assignment);
  bool interlace = FftOptions{}.interlace;
  bool compensate = FftOptions{}.compensate;
  int threads = 0;  // not given: the cores of the node (shared among its MPI ranks)
  std::string output;
  std::string csv;
  std::string time_average = "per-frame";  // how C and C_pair average over frames (corr.md)
  std::string forces = "grain";  // grain: /particles/grains/force; contacts(-persistent, -new): from /contacts
  bool check_forces = false;
  double force_window = std::numeric_limits<double>::quiet_NaN();  // not given: the force of the step
  bool allow_mixed_states = false;
  bool json = false;
  bool quiet = false;
};

const OptionTable<CorrOptions>& corr_table() {
  using O = CorrOptions;
  static const OptionTable<O> table{
      {"runs", &O::runs, "trajectory files (several runs of one state are pooled)", required},
      {"--method", &O::method,
       "direct, fft, hybrid (direct below --split, FFT beyond) or auto (cost model; says what it chose and why)",
       one_of({"direct", "fft", "hybrid", "auto"})},
      {"--split", &O::split,
       "hybrid: exact direct pair sums below this |l|, FFT beyond, length, rounded up to a bin edge "
       "(default: 5 mean diameters)",
       positive()},
      {"--lmax", &O::lmax,
       "largest |l| (default: the box limit, half the smallest lattice-plane spacing of the sheared box over the "
       "selected frames, which is also the maximum)",
       positive()},
      {"--dl", &O::dl, "bin width in |l| (default: mean diameter / 20)", positive()},
      {"--ntheta", &O::ntheta, "angle bins in [0, pi)", in_range(1, 3600)},
      {"--frames", &O::frames, "START:STOP:STRIDE",
       parsed_by([](const std::string& s) { (void)FrameSelection::parse(s); })},
      {"--grid", &O::grid, "FFT grid size M (default: spacing <= dl/2 along the longer side, power of two)",
       parsed_by(
           [](const std::string& s) {
             int g = 0;
             if (CLI::detail::lexical_cast(s, g) && (g < 8 || g % 2 != 0 || g > 1 << 14))
               throw std::invalid_argument("expected an even size in [8, 16384], not " + s);
           },
           "EVEN IN [8, 16384]")},
      {"--assignment", &O::assignment, "FFT assignment window: ngp, cic, tsc or pcs",
       one_of({"ngp", "cic", "tsc", "pcs"})},
      {"--interlace", &O::interlace, "FFT: interlace two grids shifted by half a cell"},
      {"--no-compensate", switch_off(&O::compensate), "FFT: do not divide by the window"},
      {"--threads", &O::threads,
       "threads per process (default: all cores; under mpirun the cores of a node shared among its ranks)",
       in_range(1, 4096)},
      {"-o,--output", &O::output, "results file (HDF5; group /corr is created or replaced)"},
      {"--csv", &O::csv, "directory for corr_l.csv, corr_l_theta.csv (and corr_sk.csv)"},
      {"--time-average", &O::time_average,
       "per-frame: each frame normalised by its own sum of F.F, then the mean over frames (the paper's "
       "wording); pooled: the pair sums and the F.F of all frames summed before the division (weights frames by "
       "their F^2)",
       one_of({"per-frame", "pooled"})},
      {"--forces", &O::forces,
       "grain: the stored total forces; contacts: recomputed from /contacts (normal, force_normal, force_tangential); "
       "contacts-persistent / contacts-new: recomputed from only the contacts that did / did not carry a force at "
       "the step before (needs the frame of that step: a run recorded every step, frames from 1)",
       one_of({"grain", "contacts", "contacts-persistent", "contacts-new"})},
      {"--force-window", &O::force_window,
       "each grain's force averaged over the last TAU of time (its contacts' impulses over the steps of TAU, divided "
       "by TAU), a force that does not depend on dt as the force of one step does; recomputed from /contacts, needs "
       "a run recorded every step, TAU a whole number of steps (time units)",
       positive()},
      {"--check-forces", &O::check_forces,
       "compare the stored forces of the contacting grains with the contacts' sum; the largest deviation (relative "
       "to the rms force) is reported as force_check_max_relative_deviation"},
      {"--allow-mixed-states", &O::allow_mixed_states,
       "pool runs of different states (nu, e, mu, N, Delta); by default they are refused"},
      {"--json", &O::json, "print a JSON summary on stdout"},
      {"-q,--quiet", &O::quiet, "no summary table"},
  };
  return table;
}

double finite_or_nan(double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN(); }

void write_csv(const std::string& dir, const CorrelationResult& r, const std::optional<StructureFactorResult>& sk) {
  std::filesystem::create_directories(dir);
  const auto& b = r.binning;
  {
    std::ofstream o(std::filesystem::path(dir) / "corr_l.csv");
    o << "l,C,C_err,C_pair,C_pair_err,pair_count\n";
    for (int il = 0; il < b.n_l; ++il) {
      const auto k = static_cast<std::size_t>(il);
      o << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", b.l_center(il), r.C.value[k], r.C.error[k],
                       r.C_pair.value[k], r.C_pair.error[k], r.pair_count.value[k]);
    }
    if (!o) throw std::runtime_error(dir + "/corr_l.csv: write failed");
  }
  {
    std::ofstream o(std::filesystem::path(dir) / "corr_l_theta.csv");
    o << "l,theta,C,C_err,C_pair,C_pair_err,pair_count\n";
    for (int il = 0; il < b.n_l; ++il)
      for (int it = 0; it < b.n_theta; ++it) {
        const auto k = b.index(il, it);
        o << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", b.l_center(il),
                         b.theta_center(it), r.C_theta.value[k], r.C_theta.error[k], r.C_pair_theta.value[k],
                         r.C_pair_theta.error[k], r.pair_count_theta.value[k]);
      }
    if (!o) throw std::runtime_error(dir + "/corr_l_theta.csv: write failed");
  }
  if (sk) {
    std::ofstream o(std::filesystem::path(dir) / "corr_sk.csv");
    o << "k,S,S_err,modes\n";
    for (int j = 0; j < sk->binning.n_k; ++j) {
      const auto k = static_cast<std::size_t>(j);
      o << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g}\n", j * sk->binning.dk, sk->S[k], sk->S_err[k], sk->modes[k]);
    }
    if (!o) throw std::runtime_error(dir + "/corr_sk.csv: write failed");
  }
}

// What corr stores in /corr: the result, its binning and how it was computed.
struct CorrRun {
  std::string method, reason, forces, assignment;
  double box_limit = 0.0;
  std::int64_t runs = 0;
  std::optional<double> force_check;
  std::optional<std::int64_t> mpi_ranks;
  std::optional<formats::CorrHybridSettings> hybrid;
  std::optional<formats::CorrFftSettings> fft;
};

formats::CorrResults corr_results(const CorrelationResult& r, const std::optional<StructureFactorResult>& sk,
                                  const CorrRun& run) {
  formats::CorrResults c;
  const auto& b = r.binning;
  c.method = run.method;
  c.method_reason = run.reason;
  c.l_max = b.l_max();
  c.dl = b.dl;
  c.n_l = b.n_l;
  c.n_theta = b.n_theta;
  c.box_limit = run.box_limit;
  c.frames = r.frames;
  c.skipped_frames = r.skipped_frames;
  c.runs = run.runs;
  c.mean_grains = r.mean_grains;
  c.mean_norm = r.mean_norm;
  c.mean_FF = r.mean_FF;
  c.tau_int = r.blocks.tau_int;
  c.block_length = r.blocks.block_length;
  c.block_target_length = r.blocks.target_length;
  c.n_blocks = static_cast<std::int64_t>(r.blocks.n_blocks);
  c.forces = run.forces;
  c.time_average = time_average_name(r.time_average);
  if (r.time_average == TimeAverage::pooled) {
    c.normalisation_C =
        "Eq. 2: sum over frames of the pair sums / bin area (both +-l) / sum over frames of sum_i F^i.F^i";
    c.normalisation_C_pair = "<F^i.F^j>_bin / <F.F>, pooled over frames";
  } else {
    c.normalisation_C = "Eq. 2: pair sum / bin area (both +-l) / sum_i F^i.F^i, mean over frames";
    c.normalisation_C_pair = "sum over frames of the pair sums / <F.F> of their frame, per pair in the bin";
  }
  c.force_check_max_relative_deviation = run.force_check;
  c.mpi_ranks = run.mpi_ranks;
  c.hybrid = run.hybrid;
  c.fft = run.fft;
  const auto nl = static_cast<std::size_t>(b.n_l), nt = static_cast<std::size_t>(b.n_theta);
  c.l_edges.resize(nl + 1);
  c.l_centers.resize(nl);
  c.theta_edges.resize(nt + 1);
  c.theta_centers.resize(nt);
  for (std::size_t i = 0; i <= nl; ++i) c.l_edges[i] = b.dl * static_cast<double>(i);
  for (std::size_t i = 0; i < nl; ++i) c.l_centers[i] = b.l_center(static_cast<int>(i));
  for (std::size_t i = 0; i <= nt; ++i)
    c.theta_edges[i] = std::numbers::pi * static_cast<double>(i) / static_cast<double>(nt);
  for (std::size_t i = 0; i < nt; ++i) c.theta_centers[i] = b.theta_center(static_cast<int>(i));
  auto est = [](const Estimate& e) { return formats::BinnedEstimate{e.value, e.error}; };
  c.C = est(r.C);
  c.C_theta = est(r.C_theta);
  c.C_pair = est(r.C_pair);
  c.C_pair_theta = est(r.C_pair_theta);
  c.pair_count = est(r.pair_count);
  c.pair_sum = est(r.pair_sum);
  c.pair_count_theta = r.pair_count_theta.value;
  c.pair_sum_theta = r.pair_sum_theta.value;
  c.blocks = formats::CorrBlocks{r.block_frames,       r.block_C,     r.block_C_pair, r.block_C_theta,
                                 r.block_C_pair_theta, r.block_weight};
  c.frame_norm = r.frame_norm;
  c.frame_grains = r.frame_grains;
  c.frame_I0 = r.frame_I0;
  c.frame_I1 = r.frame_I1;
  if (sk) {
    // Block means of S over the same blocks as C (their frames: blocks.frames).
    if (sk->block_frames != r.block_frames) throw std::logic_error("corr: S(k) and C blocks differ");
    formats::CorrStructureFactor s;
    const auto nk = static_cast<std::size_t>(sk->binning.n_k);
    s.n_theta = sk->binning.n_theta;
    s.k_edges.resize(nk + 1);
    s.k_centers.resize(nk);
    for (std::size_t j = 0; j <= nk; ++j) s.k_edges[j] = sk->binning.edge(static_cast<int>(j));
    for (std::size_t j = 0; j < nk; ++j) s.k_centers[j] = sk->binning.dk * static_cast<double>(j);
    s.S = sk->S;
    s.S_err = sk->S_err;
    s.S_theta = sk->S_theta;
    s.modes = sk->modes;
    s.block_S = sk->block_S;
    c.sk = std::move(s);
  }
  return c;
}

// The attributes of /corr as JSON (the --json summary starts from them).
nlohmann::json attributes_json(const formats::CorrResults& c) {
  nlohmann::json j = {{"method", c.method},
                      {"method_reason", c.method_reason},
                      {"l_max", c.l_max},
                      {"dl", c.dl},
                      {"n_l", c.n_l},
                      {"n_theta", c.n_theta},
                      {"box_limit", c.box_limit},
                      {"frames", c.frames},
                      {"skipped_frames", c.skipped_frames},
                      {"runs", c.runs},
                      {"mean_grains", c.mean_grains},
                      {"mean_norm", c.mean_norm},
                      {"mean_FF", c.mean_FF},
                      {"tau_int", c.tau_int},
                      {"block_length", c.block_length},
                      {"block_target_length", c.block_target_length},
                      {"n_blocks", c.n_blocks},
                      {"forces", c.forces},
                      {"normalisation_C", c.normalisation_C},
                      {"normalisation_C_pair", c.normalisation_C_pair},
                      {"time_average", c.time_average}};
  if (c.force_check_max_relative_deviation)
    j["force_check_max_relative_deviation"] = *c.force_check_max_relative_deviation;
  if (c.mpi_ranks) j["mpi_ranks"] = *c.mpi_ranks;
  if (c.hybrid) {
    j["split"] = c.hybrid->split;
    j["split_bins"] = c.hybrid->split_bins;
  }
  if (c.fft) {
    j["grid"] = c.fft->grid;
    j["assignment"] = c.fft->assignment;
    j["interlace"] = c.fft->interlace;
    j["compensate"] = c.fft->compensate;
  }
  return j;
}

void write_results(const std::string& path, const formats::Provenance& prov, const formats::CorrResults& c) {
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::update);
  formats::write(w, prov, c);
  w.commit();
}

// The largest |ℓ| the sheared box allows over every selected frame (the offset changes from frame
// to frame), and where it is reached.
struct BoxLimit {
  double length = std::numeric_limits<double>::infinity();
  std::string where;
};

BoxLimit box_limit(const FrameSource& src) {
  BoxLimit limit;
  for (std::size_t k = 0; k < src.size(); ++k) {
    const auto box = src.box(k);
    if (const double l = box.max_unique_separation(); l < limit.length) {
      limit.length = l;
      const auto id = src.id(k);
      limit.where = fmt::format("{} frame {} (offset {:.6g})", src.run(id.run).path(), id.index, box.offset);
    }
  }
  return limit;
}

double mean_diameter(const FrameSource& src) {
  const auto& d0 = src.run(0).diameter();
  double sigma = 0.0;
  for (double d : d0) sigma += d;
  return sigma / static_cast<double>(std::max<std::size_t>(d0.size(), 1));
}

// --lmax (default: the box limit, never beyond it), --dl (default: σ/20), --ntheta.
CorrelationBinning corr_binning(const CorrOptions& o, const BoxLimit& limit, double sigma) {
  const double lmax = o.lmax > 0.0 ? o.lmax : limit.length;
  if (lmax > limit.length * (1.0 + 1e-12)) {
    throw std::invalid_argument(fmt::format(
        "--lmax {:.6g} exceeds {:.6g}, the largest separation the sheared box allows without double counting (half the "
        "smallest lattice-plane spacing), reached in {}",
        lmax, limit.length, limit.where));
  }
  return CorrelationBinning::make(lmax, o.dl > 0.0 ? o.dl : sigma / 20.0, o.ntheta);
}

// The forces of a frame: stored (--forces grain), or recomputed from its contacts (--forces
// contacts); with --check-forces the largest deviation between the two so far. --forces
// contacts-persistent / contacts-new first keep only the contacts of the frame that were (were not)
// in the frame of the step before: that splits enduring contacts from the one-step collisions of
// the rigid model (docs/measurements/sim-accuracy.md, "ξ against dt").
class FrameForces {
 public:
  FrameForces(const CorrOptions& o, const FrameSource& src)
      : stored_(o.forces == "grain" && !(o.force_window > 0.0)),
        check_(o.check_forces),
        src_(src),
        window_(o.force_window > 0.0 ? o.force_window : 0.0) {
    if (o.forces == "contacts-persistent") age_ = Age::persistent;
    if (o.forces == "contacts-new") age_ = Age::fresh;
  }
  // Filters fr.contacts first when a contact age is asked (with --force-window: replaces them by
  // the contacts of the window's steps, forces divided by the step count), so that the caller's
  // contacting grains are those of the kept contacts.
  std::vector<double> operator()(Frame& fr) {
    if (age_ != Age::any) keep_by_age(fr);
    if (window_ > 0.0) merge_window(fr);
    if (stored_ && !check_) return fr.force;
    const auto& c = fr.contacts;
    auto F = forces_from_contacts(fr.position.size() / 2, c.pair, c.normal, c.force_normal, c.force_tangential);
    if (check_) {  // over the grains that take part (≥ 1 contact)
      std::vector<double> a, b;
      std::vector<unsigned char> in(fr.position.size() / 2, 0);
      for (auto i : c.pair) in[static_cast<std::size_t>(i)] = 1;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (!in[i]) continue;
        a.insert(a.end(), {fr.force[2 * i], fr.force[2 * i + 1]});
        b.insert(b.end(), {F[2 * i], F[2 * i + 1]});
      }
      worst_deviation_ = std::max(worst_deviation_, max_relative_force_deviation(a, b));
    }
    return stored_ ? fr.force : F;
  }
  [[nodiscard]] double worst_deviation() const noexcept { return worst_deviation_; }

 private:
  enum class Age { any, persistent, fresh };
  static std::uint64_t key(std::int32_t i, std::int32_t j) {
    const auto a = static_cast<std::uint32_t>(std::min(i, j)), b = static_cast<std::uint32_t>(std::max(i, j));
    return (std::uint64_t{a} << 32) | b;
  }
  void keep_by_age(Frame& fr) const {
    const auto& run = src_.run(fr.run);
    const char* opt = age_ == Age::persistent ? "contacts-persistent" : "contacts-new";
    if (fr.index == 0)
      throw std::invalid_argument(
          fmt::format("--forces {}: {} frame 0 has no frame before it: select frames from 1 "
                      "(--frames 1:)",
                      opt, run.path()));
    const auto& steps = run.steps();
    const auto t = static_cast<std::size_t>(fr.index);
    if (steps[t] - steps[t - 1] != 1)
      throw std::invalid_argument(
          fmt::format("--forces {}: {} frames {} and {} are steps {} and {}, not consecutive "
                      "steps: record the run every step (grancorr-sim --record-every 1)",
                      opt, run.path(), t - 1, t, steps[t - 1], steps[t]));
    const auto before = run.contacts(fr.index - 1, false);
    std::unordered_set<std::uint64_t> was;
    was.reserve(2 * before.size());
    for (std::size_t k = 0; k < before.size(); ++k) was.insert(key(before.pair[2 * k], before.pair[2 * k + 1]));
    auto& c = fr.contacts;
    formats::FrameContacts kept;
    const bool tangential = !c.force_tangential.empty();
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (was.contains(key(c.pair[2 * k], c.pair[2 * k + 1])) != (age_ == Age::persistent)) continue;
      kept.pair.insert(kept.pair.end(), {c.pair[2 * k], c.pair[2 * k + 1]});
      kept.normal.insert(kept.normal.end(), {c.normal[2 * k], c.normal[2 * k + 1]});
      kept.force_normal.push_back(c.force_normal[k]);
      if (tangential) kept.force_tangential.push_back(c.force_tangential[k]);
    }
    c = std::move(kept);
  }
  // The contacts of the window's K = TAU/dt steps ending at this frame's, each force divided by K:
  // their sum per grain is the impulse over TAU divided by TAU.
  void merge_window(Frame& fr) const {
    const auto& run = src_.run(fr.run);
    const double dt = run.require_parameter("time_step");
    const double k_real = window_ / dt;
    const auto K = static_cast<std::int64_t>(std::llround(k_real));
    if (K < 1 || std::abs(k_real - static_cast<double>(K)) > 1e-6 * k_real)
      throw std::invalid_argument(
          fmt::format("--force-window {:.6g}: not a whole number of steps of {} (dt {:.6g})", window_, run.path(), dt));
    if (fr.index < K - 1)
      throw std::invalid_argument(
          fmt::format("--force-window {:.6g}: {} frame {} has fewer than the {} frames of the "
                      "window before it: select frames from {} (--frames {}:)",
                      window_, run.path(), fr.index, K - 1, K - 1, K - 1));
    const auto& steps = run.steps();
    const auto t = static_cast<std::size_t>(fr.index);
    const auto first = t + 1 - static_cast<std::size_t>(K);
    if (steps[t] - steps[first] != K - 1)
      throw std::invalid_argument(
          fmt::format("--force-window {:.6g}: {} frames {} to {} are not consecutive steps: "
                      "record the run every step (grancorr-sim --record-every 1)",
                      window_, run.path(), first, t));
    formats::FrameContacts all = std::move(fr.contacts);
    for (auto u = first; u < t; ++u) {
      const auto c = run.contacts(static_cast<std::int64_t>(u), false);
      all.pair.insert(all.pair.end(), c.pair.begin(), c.pair.end());
      all.normal.insert(all.normal.end(), c.normal.begin(), c.normal.end());
      all.force_normal.insert(all.force_normal.end(), c.force_normal.begin(), c.force_normal.end());
      all.force_tangential.insert(all.force_tangential.end(), c.force_tangential.begin(), c.force_tangential.end());
    }
    for (auto& f : all.force_normal) f /= static_cast<double>(K);
    for (auto& f : all.force_tangential) f /= static_cast<double>(K);
    fr.contacts = std::move(all);
  }
  bool stored_, check_;
  Age age_ = Age::any;
  const FrameSource& src_;
  double window_ = 0.0;
  double worst_deviation_ = 0.0;
};

// The run's method and its parameters, fixed by the options and the first frame.
struct CorrSetup {
  MethodPlan plan;
  FftOptions fft;      // its grid: plan.grid
  int threads = 0;     // resolved: never 0
  double split = 0.0;  // resolved (default 5 σ)
};

CorrSetup corr_setup(const CorrOptions& o, const support::MpiWorld& world, const CorrelationBinning& binning,
                     double sigma, const ForceFrame& first) {
  CorrSetup s;
  s.fft.assignment = parse_assignment(o.assignment);
  s.fft.interlace = o.interlace;
  s.fft.compensate = o.compensate;
  s.fft.threads = o.threads;
  // Default: the cores of this node shared among its MPI ranks (all cores without MPI).
  s.threads = o.threads > 0 ? o.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / world.node_size());
  s.split = o.split > 0.0 ? o.split : 5.0 * sigma;
  // The cost model (auto) sees the contacting grains of the first frame.
  s.plan = plan_method(o.method, static_cast<double>(std::max<std::size_t>(first.size(), 2)), binning, first.box, s.fft,
                       o.grid, s.threads, s.split);
  s.fft.grid = s.plan.grid;
  return s;
}

// The options as run: the provenance records the values used where a default depends on the run.
CorrOptions as_run(CorrOptions o, const CorrelationBinning& binning, const CorrSetup& setup) {
  o.lmax = binning.l_max();
  o.dl = binning.dl;
  o.grid = setup.fft.grid;
  o.threads = setup.threads;
  o.split = setup.split;
  return o;
}

void announce(const FrameSource& src, const CorrSetup& setup, const CorrelationBinning& binning,
              const support::MpiWorld& world) {
  std::fprintf(stderr,
               "corr: %zu frames from %zu run(s), method %s (%s), l_max %.6g in %d bins of %.4g, %d angle bins\n",
               src.size(), src.runs(), method_name(setup.plan.method), setup.plan.reason.c_str(), binning.l_max(),
               binning.n_l, binning.dl, binning.n_theta);
  if (world.parallel()) std::fprintf(stderr, "corr: frame blocks on %d MPI ranks\n", world.size());
}

// What a rank's block of frames adds up to besides its histograms.
struct BlockSums {
  double contacts = 0.0;                      // contacts in the frames
  double seconds_compute = 0.0;               // in Correlator::compute
  double worst_deviation = 0.0;               // --check-forces
  std::vector<double> seconds_compute_ranks;  // after gather_sums, under MPI: each rank's share
};

// The histograms of this rank's block of frames, into `reduction` in frame order (the next frame
// is read while one is computed); `first` is frame 0, already loaded. A progress line on a terminal.
BlockSums correlate_block(const FrameSource& src, Frame first, const support::RankBlock& block, FrameForces& forces,
                          Correlator& correlator, FrameBlockReduction& reduction, support::ProgressLine& progress,
                          std::chrono::steady_clock::time_point t_start) {
  BlockSums sums;
  FrameHistogram h;
  FrameStructureFactor sk;
  const bool with_sk = correlator.structure_factor().has_value();
  std::future<Frame> next;
  for (std::size_t k = block.begin; k < block.end; ++k) {
    Frame fr = k == 0 ? std::move(first) : (k == block.begin ? src.load(k) : next.get());
    if (k + 1 < block.end) next = std::async(std::launch::async, [&src, k] { return src.load(k + 1); });
    const auto F = forces(fr);  // first: it may filter the contacts
    sums.contacts += static_cast<double>(fr.contacts.size());
    const ForceFrame f = make_force_frame(fr.box, fr.position, F, fr.contacts.pair);
    const auto t0 = std::chrono::steady_clock::now();
    correlator.compute(f, h, sk);
    sums.seconds_compute += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reduction.add(h, with_sk ? &sk : nullptr);
    if (progress.due(k + 1 == block.end)) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      const double done = static_cast<double>(k + 1 - block.begin);
      progress.show(fmt::format("corr: frame {}/{}  {:.1f} frames/s", k + 1, block.end, done / el));
    }
  }
  sums.worst_deviation = forces.worst_deviation();
  return sums;
}

// The sums of every rank's block, on rank 0 (nothing on the others): contacts and compute time add
// up, the force check takes the worst.
std::optional<BlockSums> gather_sums(const support::MpiWorld& world, const BlockSums& mine) {
  const auto s = world.gather(std::vector<double>{mine.contacts, mine.seconds_compute, mine.worst_deviation});
  if (world.rank() != 0) return std::nullopt;
  BlockSums all;
  for (std::size_t i = 0; i + 2 < s.size(); i += 3) {
    all.contacts += s[i];
    all.seconds_compute += s[i + 1];
    all.seconds_compute_ranks.push_back(s[i + 1]);
    all.worst_deviation = std::max(all.worst_deviation, s[i + 2]);
  }
  return all;
}

// How this run computed its result: what /corr records beside the numbers.
CorrRun corr_run(const CorrOptions& o, const CorrSetup& setup, const Correlator& correlator, const BoxLimit& limit,
                 std::size_t runs, const BlockSums& sums, const support::MpiWorld& world) {
  CorrRun run;
  run.method = method_name(correlator.method());
  run.reason = setup.plan.reason;
  run.forces = o.force_window > 0.0 ? "contacts" : o.forces;  // the window is in the provenance
  run.box_limit = limit.length;
  run.runs = static_cast<std::int64_t>(runs);
  if (o.check_forces) run.force_check = sums.worst_deviation;
  if (world.parallel()) run.mpi_ranks = world.size();
  if (const auto split = correlator.split()) run.hybrid = formats::CorrHybridSettings{split->length, split->bins};
  if (const FftOptions* grid = correlator.grid())
    run.fft = formats::CorrFftSettings{grid->grid, o.assignment, grid->interlace, grid->compensate};
  return run;
}

// The summary on stdout: JSON (--json), or a table (unless --quiet).
void print_summary(const CorrOptions& o, const CorrelationResult& r, const nlohmann::json& attrs,
                   const nlohmann::json& options, const BlockSums& sums, double seconds,
                   const support::MpiWorld& world) {
  const auto& binning = r.binning;
  const double xi_C = integral_ratio(binning, r.C.value, binning.n_l);
  const double xi_pair = integral_ratio(binning, r.C_pair.value, binning.n_l);
  if (o.json) {
    nlohmann::json j = attrs;
    j["options"] = options;
    j["xi_eq3_C_full_range"] = num(xi_C);
    j["xi_eq3_C_pair_full_range"] = num(xi_pair);
    j["xi_note"] = "Eq. 3 over [0, l_max) without any cutoff rule: see grancorr-analyze xi for estimators";
    j["seconds_total"] = seconds;
    j["seconds_compute"] = sums.seconds_compute;  // summed over MPI ranks
    if (world.parallel()) j["seconds_compute_ranks"] = sums.seconds_compute_ranks;
    j["frames_per_second"] = static_cast<double>(r.frames + r.skipped_frames) / seconds;
    if (!o.output.empty()) j["output"] = o.output;
    if (!o.csv.empty()) j["csv"] = o.csv;
    for (auto& [k, v] : j.items())
      if (v.is_number_float()) v = num(v.get<double>());
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!o.quiet) {
    std::printf("# corr: %lld frames, %.1f contacting grains per frame, <F.F> = %.6g, method %s, time average %s\n",
                static_cast<long long>(r.frames), r.mean_grains, r.mean_FF, attrs["method"].get<std::string>().c_str(),
                time_average_name(r.time_average));
    std::printf("# block errors: tau_int %.3g frames, %zu blocks of %.3g frames\n", r.blocks.tau_int, r.blocks.n_blocks,
                r.blocks.block_length);
    std::printf("# Eq. 3 over [0, %.4g): xi(C) = %.5g, xi(C_pair) = %.5g (no cutoff rule)\n", binning.l_max(),
                finite_or_nan(xi_C), finite_or_nan(xi_pair));
    std::printf("# %.2f s (%.2f s computing)\n", seconds, sums.seconds_compute);
    std::printf("#        l            C        C_err       C_pair   C_pair_err   pairs/frame\n");
    const int step = std::max(1, binning.n_l / 40);
    for (int il = 0; il < binning.n_l; il += step) {
      const auto k = static_cast<std::size_t>(il);
      std::printf("%10.4f %12.5g %12.3g %12.5g %12.3g %12.5g\n", binning.l_center(il), r.C.value[k], r.C.error[k],
                  r.C_pair.value[k], r.C_pair.error[k], r.pair_count.value[k]);
    }
  }
}

void run_corr(const CorrOptions& o, CommandContext& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  const support::MpiWorld serial;  // in-process runs (xi, batch) have no MpiWorld: serial
  const support::MpiWorld& world = ctx.mpi ? *ctx.mpi : serial;
  FrameNeeds needs;
  if (o.check_forces && (o.forces.starts_with("contacts-") || o.force_window > 0.0))
    throw std::invalid_argument(
        "--check-forces compares the sum of a step's contacts with the stored forces: not with " +
        (o.force_window > 0.0 ? std::string("--force-window") : "--forces " + o.forces));
  if (o.force_window > 0.0 && o.forces.starts_with("contacts-"))
    throw std::invalid_argument("--force-window averages every contact of its steps: not with --forces " + o.forces);
  needs.force = (o.forces == "grain" && !(o.force_window > 0.0)) || o.check_forces;
  needs.contacts = true;
  FrameSource src(o.runs, FrameSelection::parse(o.frames), needs);
  check_pooled_runs(src, o.allow_mixed_states);
  if (src.size() == 0) throw std::out_of_range("--frames '" + o.frames + "' selects no frame");
  const BoxLimit limit = box_limit(src);
  const double sigma = mean_diameter(src);
  const auto binning = corr_binning(o, limit, sigma);

  // The first frame: contacting grains for the cost model; also catches a file without contacts early.
  FrameForces forces(o, src);
  Frame first = src.load(0);
  const CorrSetup setup = [&] {
    Frame probe = first;  // `first` itself is filtered when its block computes it
    const auto F = forces(probe);
    return corr_setup(o, world, binning, sigma, make_force_frame(probe.box, probe.position, F, probe.contacts.pair));
  }();
  const auto correlator = make_correlator(setup.plan.method, binning, setup.fft, setup.split, setup.threads, first.box);
  const bool talk = !o.quiet && !o.json && world.rank() == 0;
  if (talk) announce(src, setup, binning, world);

  CorrelationAccumulator acc(binning);
  std::optional<StructureFactorAccumulator> skacc;
  if (const auto skb = correlator->structure_factor()) skacc.emplace(*skb);
  // Under MPI each rank takes a contiguous block of the frames; rank 0 adds all in frame order.
  FrameBlockReduction reduction(world, acc, skacc ? &*skacc : nullptr);
  support::ProgressLine progress(talk);
  BlockSums mine;
  std::string block_error;
  try {
    mine = correlate_block(src, std::move(first), support::rank_block(src.size(), world.rank(), world.size()), forces,
                           *correlator, reduction, progress, t_start);
  } catch (const std::exception& e) {
    if (!world.parallel()) throw;
    block_error = e.what();
  }
  progress.end();
  // Every rank agrees on success before the frames travel; the first failure is reported by rank 0.
  if (const auto err = world.first_error(block_error); !err.empty()) {
    if (world.rank() == 0) throw std::runtime_error(err);
    ctx.exit_code = 2;
    return;
  }
  reduction.reduce();
  const auto sums = gather_sums(world, mine);
  if (!sums) return;  // rank 0 alone finishes, writes and prints
  if (sums->contacts == 0.0) {
    throw std::runtime_error(src.paths().front() + ": /contacts: no contact in any selected frame: C(l) is undefined");
  }
  const CorrelationResult r = acc.finish(parse_time_average(o.time_average));
  std::optional<StructureFactorResult> skr;
  if (skacc) skr = skacc->finish(r.blocks.target_length);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const nlohmann::json options = corr_table().provenance(as_run(o, binning, setup));
  const formats::CorrResults results =
      corr_results(r, skr, corr_run(o, setup, *correlator, limit, src.runs(), *sums, world));
  const nlohmann::json attrs = attributes_json(results);
  if (!o.output.empty()) {
    const formats::Provenance prov = make_provenance("corr", ctx.command_line, options, o.runs);
    write_results(o.output, prov, results);
  }
  if (!o.csv.empty()) write_csv(o.csv, r, skr);
  print_summary(o, r, attrs, options, *sums, seconds, world);
}

}  // namespace

void add_corr_command(CLI::App& app, CommandContext& ctx) {
  add_table_command(app, ctx, "corr",
                    "Force-force correlation C(l), C(l,theta) (seed paper Eq. 2) by direct pair sums or FFT, "
                    "with block errors; see docs/analyses/corr.md. Under mpirun each rank takes a block of "
                    "the frames and rank 0 writes the results (equal to a serial run's)",
                    corr_table(), run_corr);
}

}  // namespace grancorr::analyze
