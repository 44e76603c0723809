// grancorr-analyze corr RUN.h5...: the force–force correlation C(ℓ), C(ℓ,θ) of the seed paper
// (Eq. 2), by direct pair sums or by FFT, with block errors; results in /corr of a results file.
// Layout and normalisations: analyze/README-corr.md.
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
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/analyze/correlation/frame_block_reduction.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/analyze/correlation/hybrid_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/support/mpi_world.hpp"
#include "grancorr/support/progress_line.hpp"

namespace grancorr::analyze {

namespace {

struct CorrOptions {
  std::vector<std::string> runs;
  std::string method = "auto";
  double lmax = 0.0;  // 0: the box limit
  double dl = 0.0;    // 0: σ/20
  int ntheta = 16;
  std::string frames = ":";
  int grid = 0;  // 0: default_grid()
  std::string assignment = "tsc";
  double split = 0.0;  // hybrid: direct below this ℓ (0: 5 mean diameters)
  bool interlace = false;
  bool no_compensate = false;
  int threads = 0;
  std::string output;
  std::string csv;
  bool json = false;
  bool quiet = false;
  std::string forces = "grain";  // grain: /particles/grains/force; contacts: recomputed from /contacts
  bool check_forces = false;
};

std::vector<std::uint64_t> shape1(std::size_t n) { return {static_cast<std::uint64_t>(n)}; }
std::vector<std::uint64_t> shape2(std::size_t a, std::size_t b) {
  return {static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b)};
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
        o << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", b.l_center(il), b.theta_center(it),
                         r.C_theta.value[k], r.C_theta.error[k], r.C_pair_theta.value[k], r.C_pair_theta.error[k],
                         r.pair_count_theta.value[k]);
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

void write_results(const std::string& path, const formats::Provenance& prov, const CorrelationResult& r,
                   const std::optional<StructureFactorResult>& sk, const nlohmann::json& attrs) {
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::update);
  w.begin_group("corr", prov);
  for (const auto& [k, v] : attrs.items()) {
    if (v.is_string()) {
      w.attribute("/corr", k, v.get<std::string>());
    } else if (v.is_boolean()) {
      w.attribute("/corr", k, static_cast<std::int64_t>(v.get<bool>()));
    } else if (v.is_number_integer()) {
      w.attribute("/corr", k, v.get<std::int64_t>());
    } else if (v.is_number()) {
      w.attribute("/corr", k, v.get<double>());
    } else if (v.is_null()) {
      w.attribute("/corr", k, std::numeric_limits<double>::quiet_NaN());
    }
  }
  const auto& b = r.binning;
  const auto nl = static_cast<std::size_t>(b.n_l), nt = static_cast<std::size_t>(b.n_theta);
  std::vector<double> le(nl + 1), lc(nl), te(nt + 1), tc(nt);
  for (std::size_t i = 0; i <= nl; ++i) le[i] = b.dl * static_cast<double>(i);
  for (std::size_t i = 0; i < nl; ++i) lc[i] = b.l_center(static_cast<int>(i));
  for (std::size_t i = 0; i <= nt; ++i) te[i] = std::numbers::pi * static_cast<double>(i) / static_cast<double>(nt);
  for (std::size_t i = 0; i < nt; ++i) tc[i] = b.theta_center(static_cast<int>(i));
  w.write("/corr/l_edges", le, shape1(nl + 1));
  w.write("/corr/l_centers", lc, shape1(nl));
  w.write("/corr/theta_edges", te, shape1(nt + 1));
  w.write("/corr/theta_centers", tc, shape1(nt));
  auto est = [&](const std::string& name, const Estimate& e, bool theta, bool err) {
    const auto shape = theta ? shape2(nl, nt) : shape1(nl);
    w.write("/corr/" + name, e.value, shape);
    if (err) w.write("/corr/" + name + "_err", e.error, shape);
  };
  est("C", r.C, false, true);
  est("C_theta", r.C_theta, true, true);
  est("C_pair", r.C_pair, false, true);
  est("C_pair_theta", r.C_pair_theta, true, true);
  est("pair_count", r.pair_count, false, true);
  est("pair_count_theta", r.pair_count_theta, true, false);
  est("pair_sum", r.pair_sum, false, true);
  est("pair_sum_theta", r.pair_sum_theta, true, false);
  const std::size_t G = r.block_frames.size();
  w.write("/corr/blocks/C", r.block_C, shape2(G, nl));
  w.write("/corr/blocks/C_pair", r.block_C_pair, shape2(G, nl));
  w.write("/corr/blocks/C_theta", r.block_C_theta, {G, nl, nt});
  w.write("/corr/blocks/C_pair_theta", r.block_C_pair_theta, {G, nl, nt});
  w.write("/corr/blocks/frames", r.block_frames, shape1(G));
  w.write("/corr/frames/norm", r.frame_norm, shape1(r.frame_norm.size()));
  w.write("/corr/frames/grains", r.frame_grains, shape1(r.frame_grains.size()));
  w.write("/corr/frames/I0", r.frame_I0, shape1(r.frame_I0.size()));
  w.write("/corr/frames/I1", r.frame_I1, shape1(r.frame_I1.size()));
  if (sk) {
    const auto nk = static_cast<std::size_t>(sk->binning.n_k);
    std::vector<double> ke(nk + 1), kc(nk);
    for (std::size_t j = 0; j <= nk; ++j) ke[j] = sk->binning.edge(static_cast<int>(j));
    for (std::size_t j = 0; j < nk; ++j) kc[j] = sk->binning.dk * static_cast<double>(j);
    w.write("/corr/sk/k_edges", ke, shape1(nk + 1));
    w.write("/corr/sk/k_centers", kc, shape1(nk));
    w.write("/corr/sk/S", sk->S, shape1(nk));
    w.write("/corr/sk/S_err", sk->S_err, shape1(nk));
    w.write("/corr/sk/S_theta", sk->S_theta, shape2(nk, static_cast<std::size_t>(sk->binning.n_theta)));
    w.write("/corr/sk/modes", sk->modes, shape1(nk));
    // Block means of S over the same blocks as /corr/blocks/C (its frames: /corr/blocks/frames).
    if (sk->block_frames != r.block_frames) throw std::logic_error("corr: S(k) and C blocks differ");
    w.write("/corr/blocks/S", sk->block_S, shape2(sk->block_frames.size(), nk));
  }
  w.commit();
}

void run_corr(const CorrOptions& o, CommandContext& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  const support::MpiWorld serial;  // in-process runs (xi, batch) have no MpiWorld: serial
  const support::MpiWorld& world = ctx.mpi ? *ctx.mpi : serial;
  if (o.method != "direct" && o.method != "fft" && o.method != "hybrid" && o.method != "auto") {
    throw std::invalid_argument("--method '" + o.method + "': expected direct, fft, hybrid or auto");
  }
  const auto selection = FrameSelection::parse(o.frames);
  if (o.forces != "grain" && o.forces != "contacts") {
    throw std::invalid_argument("--forces '" + o.forces + "': expected grain or contacts");
  }
  FrameNeeds needs;
  needs.force = o.forces == "grain" || o.check_forces;
  needs.contacts = true;
  FrameSource src(o.runs, selection, needs);
  if (src.size() == 0) throw std::out_of_range("--frames '" + o.frames + "' selects no frame");

  // The box limit over every selected frame (the offset changes from frame to frame).
  double limit = std::numeric_limits<double>::infinity();
  std::string limit_where;
  for (std::size_t k = 0; k < src.size(); ++k) {
    const auto box = src.box(k);
    if (const double l = box.max_unique_separation(); l < limit) {
      limit = l;
      const auto id = src.id(k);
      limit_where = fmt::format("{} frame {} (offset {:.6g})", src.run(id.run).path(), id.index, box.offset);
    }
  }
  if (o.lmax < 0.0) throw std::invalid_argument("--lmax must be positive");
  const double lmax = o.lmax > 0.0 ? o.lmax : limit;
  if (lmax > limit * (1.0 + 1e-12)) {
    throw std::invalid_argument(fmt::format(
        "--lmax {:.6g} exceeds {:.6g}, the largest separation the sheared box allows without double counting (half the "
        "smallest lattice-plane spacing), reached in {}",
        lmax, limit, limit_where));
  }
  const auto& d0 = src.run(0).diameter();
  double sigma = 0.0;
  for (double d : d0) sigma += d;
  sigma /= static_cast<double>(std::max<std::size_t>(d0.size(), 1));
  const double dl = o.dl > 0.0 ? o.dl : sigma / 20.0;
  if (o.dl < 0.0) throw std::invalid_argument("--dl must be positive");
  const auto binning = CorrelationBinning::make(lmax, dl, o.ntheta);

  FftOptions fo;
  fo.assignment = parse_assignment(o.assignment);
  fo.interlace = o.interlace;
  fo.compensate = !o.no_compensate;
  fo.threads = o.threads;
  if (o.grid != 0 && (o.grid < 8 || o.grid % 2 != 0)) {
    throw std::invalid_argument("--grid " + std::to_string(o.grid) + ": expected an even size >= 8");
  }
  // Default: the cores of this node shared among its MPI ranks (all cores without MPI).
  const int threads = o.threads > 0 ? o.threads
                                    : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / world.node_size());

  // The forces of a frame: stored, or recomputed from its contacts (and optionally checked).
  double worst_deviation = 0.0;
  auto forces_of = [&](const Frame& fr) -> std::vector<double> {
    if (o.forces == "grain" && !o.check_forces) return fr.force;
    const auto& c = fr.contacts;
    auto F = forces_from_contacts(fr.position.size() / 2, c.pair, c.normal, c.force_normal, c.force_tangential);
    if (o.check_forces) {  // over the grains that take part (≥ 1 contact)
      std::vector<double> a, b;
      std::vector<unsigned char> in(fr.position.size() / 2, 0);
      for (auto i : c.pair) in[static_cast<std::size_t>(i)] = 1;
      for (std::size_t i = 0; i < in.size(); ++i) {
        if (!in[i]) continue;
        a.insert(a.end(), {fr.force[2 * i], fr.force[2 * i + 1]});
        b.insert(b.end(), {F[2 * i], F[2 * i + 1]});
      }
      worst_deviation = std::max(worst_deviation, max_relative_force_deviation(a, b));
    }
    return o.forces == "grain" ? fr.force : F;
  };
  // First frame: contacting grains for the cost model; also catches a file without contacts early.
  Frame first = src.load(0);
  const ForceFrame ff0 = make_force_frame(first.box, first.position, forces_of(first), first.contacts.pair);
  const formats::LeesEdwardsBox box0 = first.box;
  if (o.split < 0.0) throw std::invalid_argument("--split must be >= 0");
  const double split = o.split > 0.0 ? o.split : 5.0 * sigma;
  MethodChoice choice =
      choose_method(static_cast<double>(std::max<std::size_t>(ff0.size(), 2)), binning, box0, fo, o.grid, threads, split);
  const std::string method = o.method == "auto" ? choice.method() : o.method;
  const bool use_hybrid = method == "hybrid";
  const bool use_fft = method == "fft";
  std::string reason = o.method == "auto" ? "auto: " + choice.reason : "requested";
  fo.grid = use_hybrid ? (o.grid > 0 ? o.grid : hybrid_grid(binning, box0, split)) : choice.grid;

  std::unique_ptr<DirectCorrelator> direct;
  std::unique_ptr<FftCorrelator> fftc;
  std::unique_ptr<HybridCorrelator> hybc;
  std::optional<StructureFactorAccumulator> skacc;
  if (use_fft) {
    fftc = std::make_unique<FftCorrelator>(binning, fo);
    const auto skb = fftc->sk_binning(box0);
    fftc->set_sk_binning(skb);
    skacc.emplace(skb);
  } else if (use_hybrid) {
    hybc = std::make_unique<HybridCorrelator>(binning, split, fo, threads);
    const auto skb = hybc->sk_binning(box0);
    hybc->set_sk_binning(skb);
    skacc.emplace(skb);
  } else {
    direct = std::make_unique<DirectCorrelator>(binning, threads);
  }
  if (!o.quiet && !o.json && world.rank() == 0) {
    std::fprintf(stderr, "corr: %zu frames from %zu run(s), method %s (%s), l_max %.6g in %d bins of %.4g, %d angle bins\n",
                 src.size(), src.runs(), method.c_str(), reason.c_str(), binning.l_max(), binning.n_l,
                 binning.dl, binning.n_theta);
    if (world.parallel()) std::fprintf(stderr, "corr: frame blocks on %d MPI ranks\n", world.size());
  }

  CorrelationAccumulator acc(binning);
  // Under MPI each rank takes a contiguous block of the frames; rank 0 adds all in frame order.
  FrameBlockReduction reduction(world, acc, skacc ? &*skacc : nullptr);
  const support::RankBlock block = support::rank_block(src.size(), world.rank(), world.size());
  FrameHistogram h;
  FrameStructureFactor sk;
  support::ProgressLine progress(!o.quiet && !o.json && world.rank() == 0);
  double contacts_total = 0.0;
  double seconds_compute = 0.0;
  std::vector<double> seconds_compute_ranks;  // under MPI: each rank's share (load balance)
  std::future<Frame> next;
  std::string block_error;
  try {
    for (std::size_t k = block.begin; k < block.end; ++k) {
      Frame fr = k == 0 ? std::move(first) : (k == block.begin ? src.load(k) : next.get());
      if (k + 1 < block.end) next = std::async(std::launch::async, [&src, k] { return src.load(k + 1); });
      contacts_total += static_cast<double>(fr.contacts.size());
      const ForceFrame f = make_force_frame(fr.box, fr.position, forces_of(fr), fr.contacts.pair);
      const auto t0 = std::chrono::steady_clock::now();
      if (use_fft) {
        fftc->compute(f, h, &sk);
      } else if (use_hybrid) {
        hybc->compute(f, h, &sk);
      } else {
        direct->compute(f, h);
      }
      seconds_compute += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      reduction.add(h, skacc ? &sk : nullptr);
      if (progress.due(k + 1 == block.end)) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double done = static_cast<double>(k + 1 - block.begin);
        progress.show(fmt::format("corr: frame {}/{}  {:.1f} frames/s", k + 1, block.end, done / el));
      }
    }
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
  {  // Scalars of every block: contacts and compute time add up, the force check takes the worst.
    const auto s = world.gather(std::vector<double>{contacts_total, seconds_compute, worst_deviation});
    if (world.rank() != 0) return;  // rank 0 alone finishes, writes and prints
    contacts_total = seconds_compute = worst_deviation = 0.0;
    for (std::size_t i = 0; i + 2 < s.size(); i += 3) {
      contacts_total += s[i];
      seconds_compute += s[i + 1];
      seconds_compute_ranks.push_back(s[i + 1]);
      worst_deviation = std::max(worst_deviation, s[i + 2]);
    }
  }
  if (contacts_total == 0.0) {
    throw std::runtime_error(src.paths().front() + ": /contacts: no contact in any selected frame: C(l) is undefined");
  }
  const CorrelationResult r = acc.finish();
  std::optional<StructureFactorResult> skr;
  if (skacc) skr = skacc->finish(r.blocks.target_length);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  nlohmann::json options = {{"runs", o.runs},        {"method", o.method},       {"lmax", binning.l_max()},
                            {"dl", binning.dl},      {"ntheta", binning.n_theta}, {"frames", o.frames},
                            {"grid", fo.grid},       {"assignment", o.assignment}, {"interlace", o.interlace},
                            {"compensate", fo.compensate}, {"threads", threads},
                            {"forces", o.forces},    {"check_forces", o.check_forces}, {"split", split}};
  nlohmann::json attrs = {{"method", method},
                          {"method_reason", reason},
                          {"l_max", binning.l_max()},
                          {"dl", binning.dl},
                          {"n_l", binning.n_l},
                          {"n_theta", binning.n_theta},
                          {"box_limit", limit},
                          {"frames", r.frames},
                          {"skipped_frames", r.skipped_frames},
                          {"runs", static_cast<std::int64_t>(src.runs())},
                          {"mean_grains", r.mean_grains},
                          {"mean_norm", r.mean_norm},
                          {"mean_FF", r.mean_FF},
                          {"tau_int", r.blocks.tau_int},
                          {"block_length", r.blocks.block_length},
                          {"block_target_length", r.blocks.target_length},
                          {"n_blocks", static_cast<std::int64_t>(r.blocks.n_blocks)},
                          {"forces", o.forces},
                          {"normalisation_C", "Eq. 2: pair sum / bin area (both +-l) / sum_i F^i.F^i, mean over frames"},
                          {"normalisation_C_pair", "<F^i.F^j>_bin / <F.F>, pooled over frames"}};
  if (o.check_forces) attrs["force_check_max_relative_deviation"] = worst_deviation;
  if (world.parallel()) attrs["mpi_ranks"] = world.size();
  if (use_hybrid) {
    attrs["split"] = hybc->split_length();
    attrs["split_bins"] = hybc->split_bins();
  }
  if (use_fft || use_hybrid) {
    attrs["grid"] = fo.grid;
    attrs["assignment"] = o.assignment;
    attrs["interlace"] = o.interlace;
    attrs["compensate"] = fo.compensate;
  }
  if (!o.output.empty()) {
    const formats::Provenance prov = make_provenance("corr", ctx.command_line, options, o.runs);
    write_results(o.output, prov, r, skr, attrs);
  }
  if (!o.csv.empty()) write_csv(o.csv, r, skr);

  const double xi_C = integral_ratio(binning, r.C.value, binning.n_l);
  const double xi_pair = integral_ratio(binning, r.C_pair.value, binning.n_l);
  if (o.json) {
    nlohmann::json j = attrs;
    j["options"] = options;
    j["xi_eq3_C_full_range"] = num(xi_C);
    j["xi_eq3_C_pair_full_range"] = num(xi_pair);
    j["xi_note"] = "Eq. 3 over [0, l_max) without any cutoff rule: see grancorr-analyze xi for estimators";
    j["seconds_total"] = seconds;
    j["seconds_compute"] = seconds_compute;  // summed over MPI ranks
    if (world.parallel()) j["seconds_compute_ranks"] = seconds_compute_ranks;
    j["frames_per_second"] = static_cast<double>(r.frames + r.skipped_frames) / seconds;
    if (!o.output.empty()) j["output"] = o.output;
    if (!o.csv.empty()) j["csv"] = o.csv;
    for (auto& [k, v] : j.items())
      if (v.is_number_float()) v = num(v.get<double>());
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!o.quiet) {
    std::printf("# corr: %lld frames, %.1f contacting grains per frame, <F.F> = %.6g, method %s\n",
                static_cast<long long>(r.frames), r.mean_grains, r.mean_FF, method.c_str());
    std::printf("# block errors: tau_int %.3g frames, %zu blocks of %.3g frames\n", r.blocks.tau_int, r.blocks.n_blocks,
                r.blocks.block_length);
    std::printf("# Eq. 3 over [0, %.4g): xi(C) = %.5g, xi(C_pair) = %.5g (no cutoff rule)\n", binning.l_max(),
                finite_or_nan(xi_C), finite_or_nan(xi_pair));
    std::printf("# %.2f s (%.2f s computing)\n", seconds, seconds_compute);
    std::printf("#        l            C        C_err       C_pair   C_pair_err   pairs/frame\n");
    const int step = std::max(1, binning.n_l / 40);
    for (int il = 0; il < binning.n_l; il += step) {
      const auto k = static_cast<std::size_t>(il);
      std::printf("%10.4f %12.5g %12.3g %12.5g %12.3g %12.5g\n", binning.l_center(il), r.C.value[k], r.C.error[k],
                  r.C_pair.value[k], r.C_pair.error[k], r.pair_count.value[k]);
    }
  }
}

}  // namespace

void add_corr_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<CorrOptions>();
  auto* sub = app.add_subcommand("corr",
                                 "Force-force correlation C(l), C(l,theta) (seed paper Eq. 2) by direct pair sums or FFT, "
                                 "with block errors; see analyze/README-corr.md. Under mpirun each rank takes a block of "
                                 "the frames and rank 0 writes the results (equal to a serial run's)");
  sub->add_option("runs", o->runs, "trajectory files (several runs of one state are pooled)")->required();
  sub->add_option("--method", o->method,
                  "direct, fft, hybrid (direct below --split, FFT beyond) or auto (cost model; says what it chose and why)")
      ->capture_default_str();
  sub->add_option("--split", o->split,
                  "hybrid: exact direct pair sums below this |l|, FFT beyond, length, rounded up to a bin edge "
                  "(default: 5 mean diameters)");
  sub->add_option("--lmax", o->lmax, "largest |l| (default and maximum: the box limit, half the smallest lattice-plane "
                                     "spacing of the sheared box over the selected frames)");
  sub->add_option("--dl", o->dl, "bin width in |l| (default: mean diameter / 20)");
  sub->add_option("--ntheta", o->ntheta, "angle bins in [0, pi)")->capture_default_str();
  sub->add_option("--frames", o->frames, "START:STOP:STRIDE")->capture_default_str();
  sub->add_option("--grid", o->grid, "FFT grid size M (default: spacing <= dl/2 along the longer side, power of two)");
  sub->add_option("--assignment", o->assignment, "FFT assignment window: ngp, cic, tsc or pcs")->capture_default_str();
  sub->add_flag("--interlace", o->interlace, "FFT: interlace two grids shifted by half a cell");
  sub->add_flag("--no-compensate", o->no_compensate, "FFT: do not divide by the window");
  sub->add_option("--threads", o->threads, "threads per process (default: all cores; under mpirun the cores of a node "
                                           "shared among its ranks)");
  sub->add_option("-o,--output", o->output, "results file (HDF5; group /corr is created or replaced)");
  sub->add_option("--csv", o->csv, "directory for corr_l.csv, corr_l_theta.csv (and corr_sk.csv)");
  sub->add_option("--forces", o->forces,
                  "grain: the stored total forces; contacts: recomputed from /contacts (normal, force_normal, "
                  "force_tangential)")
      ->capture_default_str();
  sub->add_flag("--check-forces", o->check_forces,
                "compare the stored forces of the contacting grains with the contacts' sum; the largest deviation "
                "(relative to the rms force) is reported as force_check_max_relative_deviation");
  sub->add_flag("--json", o->json, "print a JSON summary on stdout");
  sub->add_flag("-q,--quiet", o->quiet, "no summary table");
  sub->callback([o, &ctx] {
    if (!ctx.check_only) run_corr(*o, ctx);
  });
}

}  // namespace grancorr::analyze
