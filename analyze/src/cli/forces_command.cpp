// grancorr-analyze forces RUN.h5...: contact-force statistics of archived runs: P(f)
// and f_max, binary-collision forces and their distance to the real ones, coordination, force
// networks, friction mobilisation. Results layout: docs/analyses/forces.md.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_support.hpp"
#include "commands.hpp"
#include "grancorr/analyze/forces/force_clusters.hpp"
#include "grancorr/analyze/forces/force_statistics.hpp"
#include "grancorr/analyze/frames/frame_source.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/analyze/stats/kde.hpp"
#include "grancorr/formats/results_file.hpp"
#include "option_table.hpp"

namespace grancorr::analyze {

namespace {

struct ForcesCommandOptions {
  std::vector<std::string> files;
  std::string frames = ":";
  std::size_t bins = ForceOptions{}.bins;
  double range = ForceOptions{}.range;
  std::size_t log_bins = ForceOptions{}.log_bins;
  double log_min = ForceOptions{}.log_min;
  int bootstrap = KdeOptions{}.bootstrap;
  double confidence = KdeOptions{}.confidence;
  std::uint64_t seed = KdeOptions{}.seed;
  double bandwidth = KdeOptions{}.bandwidth;  // 0: Silverman's rule
  double bc_tolerance = ForceOptions{}.bc_tolerance;
  bool friction = false;
  bool no_friction = false;
  std::size_t friction_bins = ForceOptions{}.friction_bins;
  double slip_tolerance = ForceOptions{}.slip_tolerance;
  std::string output;
  std::string csv;
  bool allow_mixed_states = false;
  bool json = false;
};

const OptionTable<ForcesCommandOptions>& forces_table() {
  using O = ForcesCommandOptions;
  static const OptionTable<O> table{
      {"files", &O::files, "Trajectory files (H5MD, grancorr layout) with contacts and pre-solve velocities", required},
      {"--frames", &O::frames, "Frames START:STOP:STRIDE of each run (default: all)",
       parsed_by([](const std::string& s) { (void)FrameSelection::parse(s); })},
      {"--bins", &O::bins, "Linear bins of P(f) on [0, --range]", in_range(1, max_bins)},
      {"--range", &O::range, "Upper edge of the linear bins, in units of <F_n>", positive()},
      {"--log-bins", &O::log_bins, "Logarithmic bins of P(f), from --log-min to the largest f", in_range(1, max_bins)},
      {"--log-min", &O::log_min, "Lower edge of the logarithmic bins", positive()},
      {"--bootstrap", &O::bootstrap, "Block-bootstrap replicates for the f_max interval (0: none)",
       in_range(0, max_replicates)},
      {"--confidence", &O::confidence, "Confidence level of the f_max interval", in_range(0.5, 0.999)},
      {"--seed", &O::seed, "Seed of the bootstrap generator (GSL mt19937)"},
      {"--bandwidth", &O::bandwidth, "KDE bandwidth in units of <F> (0: Silverman's rule)", at_least(0.0),
       [](double h) { return h == 0.0 ? nlohmann::json("silverman") : nlohmann::json(h); }},
      {"--bc-tolerance", &O::bc_tolerance, "Relative tolerance of 'F_n equals F_bc'", at_least(0.0)},
      {"--friction", &O::friction, "Require the friction statistics (error for a frictionless run)"},
      {"--no-friction", &O::no_friction, "Skip the friction statistics even for frictional runs"},
      {"--friction-bins", &O::friction_bins, "Bins of |F_t|/(mu F_n) on [0, 1]", in_range(1, max_bins)},
      {"--slip-tolerance", &O::slip_tolerance,
       "| |F_t|/(mu F_n) - 1 | <= tol counts as sliding (above 1 + tol: Coulomb violation)", at_least(0.0)},
      {"-o,--output", &O::output, "Results file (HDF5): group /forces, replaced; other groups kept"},
      {"--csv", &O::csv, "Also write CSV tables into this directory"},
      {"--allow-mixed-states", &O::allow_mixed_states,
       "Pool runs of different states (nu, e, mu, N, Delta); by default they are refused"},
      {"--json", &O::json, "Print the summary as JSON instead of text"},
  };
  return table;
}

nlohmann::json mode_json(const ModeEstimate& m) {
  return {{"f_max", num(m.mode)},
          {"ci", {num(m.ci_low), num(m.ci_high)}},
          {"bootstrap_sd", num(m.bootstrap_sd)},
          {"at_zero", m.at_zero},
          {"p_zero", num(m.p_zero)},
          {"bandwidth", num(m.bandwidth)},
          {"grid_step", num(m.grid_step)},
          {"density_at_max", num(m.density_at_mode)},
          {"density_at_zero", num(m.density_at_zero)},
          {"replicates", m.replicates},
          {"blocks", m.blocks},
          {"blocks_were_chunks", m.blocks_were_chunks}};
}

nlohmann::json summary_json(const ForceStatisticsResult& f, const NetworkResult& n, const ForcesCommandOptions& o) {
  nlohmann::json j;
  j["files"] = o.files;
  j["frames"] = f.frames;
  j["contacts"] = f.contacts;
  j["approaching"] = f.approaching;
  j["approaching_fraction"] = num(f.approaching_fraction);
  j["mean_force"] = {num(f.mean_force), num(f.mean_force_error)};
  j["mean_force_bc"] = {num(f.mean_force_bc), num(f.mean_force_bc_error)};
  j["second_moment_f"] = num(f.second_moment);
  j["fmax"] = mode_json(f.fmax);
  j["fmax_bc"] = mode_json(f.fmax_bc);
  j["ks"] = num(f.ks);
  j["hellinger"] = num(f.hellinger);
  j["l1"] = num(f.l1);
  j["match_fraction"] = {num(f.match_fraction), num(f.match_fraction_error)};
  j["match_fraction_approaching"] = num(f.match_fraction_approaching);
  j["pdf_overflow_fraction"] = num(f.pdf.above);
  j["coordination"] = {{"z", num(n.z)},
                       {"z_error", num(n.z_error)},
                       {"contacting_fraction", num(n.contacting_fraction)},
                       {"degree_fraction", n.degree_fraction}};
  j["clusters"] = {{"per_frame", num(n.clusters_mean)},
                   {"mean_size", {num(n.mean_size), num(n.mean_size_error)}},
                   {"weighted_size", {num(n.weighted_size), num(n.weighted_size_error)}},
                   {"mean_rg", {num(n.mean_rg), num(n.mean_rg_error)}},
                   {"largest_mean", num(n.largest_mean)},
                   {"wrapping_frame_fraction", num(n.wrapping_frame_fraction)},
                   {"wrapping_clusters", n.wrapping_clusters}};
  if (f.has_friction) {
    j["friction"] = {{"contacts", f.frictional_contacts},
                     {"sliding_fraction", {num(f.sliding_fraction), num(f.sliding_fraction_error)}},
                     {"coulomb_violation_fraction", num(f.mobilisation.above)}};
  }
  j["blocks"] = {{"tau_int_frames", num(f.blocks.tau_int)},
                 {"block_length_frames", num(f.blocks.block_length)},
                 {"blocks", f.blocks.n_blocks}};
  return j;
}

std::string verdict(const ModeEstimate& m) {
  if (m.at_zero) return fmt::format("maximum at f = 0 within resolution (f_max <= h = {:.3g})", m.bandwidth);
  return "peak at f > 0";
}

void print_summary(const ForceStatisticsResult& f, const NetworkResult& n, const ForcesCommandOptions& o) {
  auto pm = [](double v, double e) {
    return std::isfinite(e) ? fmt::format("{:.4g} ± {:.2g}", v, e) : fmt::format("{:.4g}", v);
  };
  std::printf("forces: %zu run%s, %zu frames, %zu contacts (%.1f %% approaching)\n", o.files.size(),
              o.files.size() == 1 ? "" : "s", f.frames, f.contacts, 100.0 * f.approaching_fraction);
  std::printf("  <F_n>  = %s    <F_bc> = %s    <f^2> = %.4g\n", pm(f.mean_force, f.mean_force_error).c_str(),
              pm(f.mean_force_bc, f.mean_force_bc_error).c_str(), f.second_moment);
  auto mode_line = [&](const char* name, const ModeEstimate& m) {
    std::printf("  %-8s = %.4g  [%.4g, %.4g] (%.0f %% block bootstrap, %d replicates of %zu blocks%s)\n", name, m.mode,
                m.ci_low, m.ci_high, 100.0 * o.confidence, m.replicates, m.blocks,
                m.blocks_were_chunks ? " cut from too few frame blocks" : "");
    std::printf("             h = %.3g (%s, Gaussian kernel reflected at 0); %s; P(f_max <= h) = %.2f\n", m.bandwidth,
                o.bandwidth > 0 ? "given" : "Silverman", verdict(m).c_str(), m.p_zero);
  };
  mode_line("f_max", f.fmax);
  mode_line("f_bc max", f.fmax_bc);
  std::printf("  P(f) vs P(f_bc): KS = %.4f, Hellinger = %.4f, L1 = %.4f (%zu bins on [0, %g] + overflow)\n", f.ks,
              f.hellinger, f.l1, o.bins, o.range);
  std::printf("  F_n = F_bc within %.1e: %.2f %% of contacts (%.2f %% of approaching ones)\n", o.bc_tolerance,
              100.0 * f.match_fraction, 100.0 * f.match_fraction_approaching);
  std::printf("  f > %g: %.3f %% of contacts\n", o.range, 100.0 * f.pdf.above);
  std::printf("  coordination z = %s (grains with >= 1 contact: %.2f %%)\n", pm(n.z, n.z_error).c_str(),
              100.0 * n.contacting_fraction);
  std::printf("  clusters: %.3g per frame, mean size %s, grain-weighted %s, largest %.3g on average\n", n.clusters_mean,
              pm(n.mean_size, n.mean_size_error).c_str(), pm(n.weighted_size, n.weighted_size_error).c_str(),
              n.largest_mean);
  std::printf("            R_g = %s; percolating (winding) clusters in %.2f %% of frames\n",
              pm(n.mean_rg, n.mean_rg_error).c_str(), 100.0 * n.wrapping_frame_fraction);
  if (f.has_friction) {
    std::printf(
        "  friction: sliding %s %% of %zu contacts (|F_t|/(mu F_n) = 1 within %.0e); Coulomb violations %.3f %%\n",
        pm(100.0 * f.sliding_fraction, 100.0 * f.sliding_fraction_error).c_str(), f.frictional_contacts,
        o.slip_tolerance, 100.0 * f.mobilisation.above);
  }
  std::printf("  errors: block jackknife, tau_int = %.2f frames, %zu blocks of %.1f frames\n", f.blocks.tau_int,
              f.blocks.n_blocks, f.blocks.block_length);
}

std::vector<double> centers(const std::vector<double>& edges, bool geometric) {
  std::vector<double> c;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    c.push_back(geometric ? std::sqrt(edges[b] * edges[b + 1]) : 0.5 * (edges[b] + edges[b + 1]));
  }
  return c;
}

formats::ForceHistogram histogram(const Histogram& h, bool geometric) {
  return {h.edges, centers(h.edges, geometric), h.density, h.error, h.count, h.below, h.above};
}

formats::ForceMode mode(const ModeEstimate& m, double confidence) {
  formats::ForceMode f;
  f.f_max = m.mode;
  f.ci_low = m.ci_low;
  f.ci_high = m.ci_high;
  f.confidence = confidence;
  f.bootstrap_sd = m.bootstrap_sd;
  f.at_zero = m.at_zero;
  f.verdict = verdict(m);
  f.p_zero = m.p_zero;
  f.bandwidth = m.bandwidth;
  f.grid_step = m.grid_step;
  f.density_at_max = m.density_at_mode;
  f.density_at_zero = m.density_at_zero;
  f.replicates = m.replicates;
  f.blocks = static_cast<std::int64_t>(m.blocks);
  f.blocks_were_chunks = m.blocks_were_chunks;
  f.method = "Gaussian KDE reflected at 0, linear binning; maximum by GSL Brent; block bootstrap";
  return f;
}

formats::ForcesResults forces_results(const ForcesCommandOptions& o, const ForceStatisticsResult& f,
                                      const NetworkResult& n) {
  formats::ForcesResults r;
  r.frames = static_cast<std::int64_t>(f.frames);
  r.contacts = static_cast<std::int64_t>(f.contacts);
  r.approaching = static_cast<std::int64_t>(f.approaching);
  r.mean_force = f.mean_force;
  r.mean_force_error = f.mean_force_error;
  r.mean_force_bc = f.mean_force_bc;
  r.mean_force_bc_error = f.mean_force_bc_error;
  r.second_moment_f = f.second_moment;
  r.block_tau_int = f.blocks.tau_int;
  r.block_length = f.blocks.block_length;
  r.blocks = static_cast<std::int64_t>(f.blocks.n_blocks);
  r.pdf_linear = histogram(f.pdf, false);
  r.pdf_log = histogram(f.log_pdf, true);
  r.pdf_bc_linear = histogram(f.pdf_bc, false);
  r.pdf_bc_log = histogram(f.log_pdf_bc, true);
  r.kde_f = f.curve_f;
  r.kde_density = f.curve_density;
  r.kde_density_bc = f.curve_density_bc;
  r.fmax = mode(f.fmax, o.confidence);
  r.fmax_bc = mode(f.fmax_bc, o.confidence);
  r.comparison = {f.ks,
                  f.hellinger,
                  f.l1,
                  f.match_fraction,
                  f.match_fraction_error,
                  f.match_fraction_approaching,
                  o.bc_tolerance,
                  f.approaching_fraction};
  auto& c = r.coordination;
  c.z = n.z;
  c.z_error = n.z_error;
  c.contacting_fraction = n.contacting_fraction;
  for (std::size_t i = 0; i < n.degree_fraction.size(); ++i)
    c.contacts_per_grain.push_back(static_cast<std::int64_t>(i));
  c.fraction = n.degree_fraction;
  auto& cl = r.clusters;
  cl.size = n.sizes;
  cl.count_per_frame = n.clusters_per_frame;
  cl.rg_mean = n.rg_by_size;
  cl.per_frame = n.clusters_mean;
  cl.mean_size = n.mean_size;
  cl.mean_size_error = n.mean_size_error;
  cl.weighted_size = n.weighted_size;
  cl.weighted_size_error = n.weighted_size_error;
  cl.mean_rg = n.mean_rg;
  cl.mean_rg_error = n.mean_rg_error;
  cl.largest_mean = n.largest_mean;
  cl.wrapping_frame_fraction = n.wrapping_frame_fraction;
  cl.wrapping_clusters = static_cast<std::int64_t>(n.wrapping_clusters);
  if (f.has_friction) {
    formats::ForceFriction fr;
    fr.mobilisation = histogram(f.mobilisation, false);
    fr.contacts = static_cast<std::int64_t>(f.frictional_contacts);
    fr.sliding_fraction = f.sliding_fraction;
    fr.sliding_fraction_error = f.sliding_fraction_error;
    fr.slip_tolerance = o.slip_tolerance;
    fr.coulomb_violation_fraction = f.mobilisation.above;
    r.friction = std::move(fr);
  }
  return r;
}

void write_results(const ForcesCommandOptions& o, const CommandContext& ctx, const ForceStatisticsResult& f,
                   const NetworkResult& n) {
  const formats::Provenance p = make_provenance("forces", ctx.command_line, forces_table().provenance(o), o.files);
  formats::ResultsWriter w(o.output, formats::ResultsWriter::Mode::update);
  formats::write(w, p, forces_results(o, f, n));
  w.commit();
}

void write_csv(const std::string& dir, const ForceStatisticsResult& f, const NetworkResult& n) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("--csv " + dir + ": cannot create the directory: " + ec.message());
  auto open = [&](const std::string& name) {
    const auto path = (fs::path(dir) / name).string();
    std::ofstream out(path);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out.precision(10);
    return out;
  };
  auto hist_pair = [&](const std::string& name, const Histogram& a, const Histogram& b, bool geometric) {
    auto out = open(name);
    out << "f_low,f_high,f_center,p,p_error,p_bc,p_bc_error\n";
    const auto cen = centers(a.edges, geometric);
    for (std::size_t k = 0; k < a.density.size(); ++k) {
      out << a.edges[k] << ',' << a.edges[k + 1] << ',' << cen[k] << ',' << a.density[k] << ',' << a.error[k] << ','
          << b.density[k] << ',' << b.error[k] << '\n';
    }
  };
  hist_pair("pdf_linear.csv", f.pdf, f.pdf_bc, false);
  hist_pair("pdf_log.csv", f.log_pdf, f.log_pdf_bc, true);
  {
    auto out = open("kde.csv");
    out << "f,density,density_bc\n";
    for (std::size_t k = 0; k < f.curve_f.size(); ++k)
      out << f.curve_f[k] << ',' << f.curve_density[k] << ',' << f.curve_density_bc[k] << '\n';
  }
  {
    auto out = open("coordination.csv");
    out << "contacts_per_grain,fraction\n";
    for (std::size_t k = 0; k < n.degree_fraction.size(); ++k) out << k << ',' << n.degree_fraction[k] << '\n';
  }
  {
    auto out = open("clusters.csv");
    out << "size,count_per_frame,rg_mean\n";
    for (std::size_t k = 0; k < n.sizes.size(); ++k)
      out << n.sizes[k] << ',' << n.clusters_per_frame[k] << ',' << n.rg_by_size[k] << '\n';
  }
  if (f.has_friction) {
    auto out = open("mobilisation.csv");
    out << "m_low,m_high,density,error\n";
    for (std::size_t k = 0; k < f.mobilisation.density.size(); ++k) {
      out << f.mobilisation.edges[k] << ',' << f.mobilisation.edges[k + 1] << ',' << f.mobilisation.density[k] << ','
          << f.mobilisation.error[k] << '\n';
    }
  }
}

void run_forces(const ForcesCommandOptions& o, const CommandContext& ctx) {
  FrameNeeds needs;
  needs.contacts = true;
  needs.contact_velocities = true;
  const FrameSource src(o.files, FrameSelection::parse(o.frames), needs);
  check_pooled_runs(src, o.allow_mixed_states);
  std::vector<RunForceParameters> params(src.runs());
  bool all_frictional = true;
  for (std::size_t r = 0; r < src.runs(); ++r) {
    const auto& run = src.run(r);
    params[r].collision.restitution = run.require_parameter("restitution_normal");
    params[r].collision.time_step = run.require_parameter("time_step");
    params[r].friction = run.parameter("friction").value_or(0.0);
    const bool frictional = params[r].friction > 0.0 && run.frictional();
    if (o.friction && !frictional) {
      throw std::invalid_argument(
          run.path() + ": friction statistics (--friction) asked of a frictionless run (friction = " +
          fmt::format("{:g}", params[r].friction) + (run.frictional() ? ")" : ", no tangential contact forces)"));
    }
    all_frictional = all_frictional && frictional;
  }
  ForceOptions fo;
  fo.bins = o.bins;
  fo.range = o.range;
  fo.log_bins = o.log_bins;
  fo.log_min = o.log_min;
  fo.bc_tolerance = o.bc_tolerance;
  fo.friction = o.friction || (all_frictional && !o.no_friction);
  fo.friction_bins = o.friction_bins;
  fo.slip_tolerance = o.slip_tolerance;
  fo.kde.bootstrap = o.bootstrap;
  fo.kde.confidence = o.confidence;
  fo.kde.seed = o.seed;
  fo.kde.bandwidth = o.bandwidth;
  ForceStatistics stats(fo);
  ForceNetworkStatistics network;
  for (std::size_t k = 0; k < src.size(); ++k) {
    const Frame f = src.load(k);
    const auto& run = src.run(f.run);
    try {
      stats.add(f.contacts, run.mass(), params[f.run]);
      network.add(f.contacts.pair, static_cast<std::size_t>(run.grains()), f.position, f.box);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(run.path() + ": frame " + std::to_string(f.index) + ": " + e.what());
    }
  }
  ForceStatisticsResult fr;
  NetworkResult nr;
  try {
    fr = stats.finish();
    nr = network.finish();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(o.files.front() + (o.files.size() > 1 ? " (and the other runs)" : "") + ", frames " +
                                o.frames + ": " + e.what());
  }
  // All computed: now the outputs.
  if (!o.output.empty()) write_results(o, ctx, fr, nr);
  if (!o.csv.empty()) write_csv(o.csv, fr, nr);
  if (o.json) {
    std::printf("%s\n", summary_json(fr, nr, o).dump(2).c_str());
  } else {
    print_summary(fr, nr, o);
    // Imported soft-sphere runs store relative velocities at the recorded step, not before a
    // collision (FORMAT.md, contact_velocity_definition).
    for (std::size_t r = 0; r < src.runs(); ++r) {
      if (src.run(r).parameters().count("contact_velocity_definition")) {
        std::printf(
            "  note: %s: contact velocities at the recorded step (imported soft-sphere run): F_bc (Eq. 4) is an "
            "approximation\n",
            src.run(r).path().c_str());
      }
    }
  }
}

}  // namespace

void add_forces_command(CLI::App& app, CommandContext& ctx) {
  auto* sub = add_table_command(
      app, ctx, "forces",
      "Contact-force statistics (seed paper, section on contact forces): P(f) with f = F_n/<F_n>, f_max\n"
      "(reflected KDE, block bootstrap, verdict 'at f = 0 within resolution'), binary-collision forces\n"
      "F_bc = (1+e) mu_ij (-u_n)/dt (Eq. 4) and their distance to P(f), coordination z, force-network\n"
      "clusters (Lees-Edwards aware), friction mobilisation |F_t|/(mu F_n). Pools the selected frames of all runs.",
      forces_table(), run_forces);
  sub->get_option("--friction")->excludes(sub->get_option("--no-friction"));
}

}  // namespace grancorr::analyze
