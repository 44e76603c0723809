#include "grancorr/formats/results/corr_results.hpp"

#include "../results_io.hpp"
#include "../results_layout.hpp"

namespace grancorr::formats {

namespace L = results_layout::corr;
using results_io::In;
using results_io::Shape;

namespace {

// The scalar attributes of /corr, named once for the writer and the reader.
using results_io::Field;
constexpr Field<CorrResults, double> double_attrs[] = {{"l_max", &CorrResults::l_max},
                                                       {"dl", &CorrResults::dl},
                                                       {"box_limit", &CorrResults::box_limit},
                                                       {"mean_grains", &CorrResults::mean_grains},
                                                       {"mean_norm", &CorrResults::mean_norm},
                                                       {"mean_FF", &CorrResults::mean_FF},
                                                       {"tau_int", &CorrResults::tau_int},
                                                       {"block_length", &CorrResults::block_length},
                                                       {"block_target_length", &CorrResults::block_target_length}};
constexpr Field<CorrResults, std::int64_t> int_attrs[] = {
    {"n_l", &CorrResults::n_l},       {"n_theta", &CorrResults::n_theta},
    {"frames", &CorrResults::frames}, {"skipped_frames", &CorrResults::skipped_frames},
    {"runs", &CorrResults::runs},     {"n_blocks", &CorrResults::n_blocks}};
constexpr Field<CorrResults, std::string> text_attrs[] = {{"method", &CorrResults::method},
                                                          {"method_reason", &CorrResults::method_reason},
                                                          {"forces", &CorrResults::forces},
                                                          {"normalisation_C", &CorrResults::normalisation_C},
                                                          {"normalisation_C_pair", &CorrResults::normalisation_C_pair}};
constexpr const char* time_average = "time_average";
constexpr const char* force_check = "force_check_max_relative_deviation";
constexpr const char* mpi_ranks = "mpi_ranks";
constexpr const char* split = "split";
constexpr const char* split_bins = "split_bins";
constexpr const char* grid = "grid";
constexpr const char* assignment = "assignment";
constexpr const char* interlace = "interlace";
constexpr const char* compensate = "compensate";

// The estimates with errors and the arrays without, with whether they are (ℓ,θ) arrays.
struct EstimateSet {
  const char* path;
  BinnedEstimate CorrResults::*member;
  bool theta;
};
constexpr EstimateSet estimates[] = {{L::C, &CorrResults::C, false},
                                     {L::C_theta, &CorrResults::C_theta, true},
                                     {L::C_pair, &CorrResults::C_pair, false},
                                     {L::C_pair_theta, &CorrResults::C_pair_theta, true},
                                     {L::pair_count, &CorrResults::pair_count, false},
                                     {L::pair_sum, &CorrResults::pair_sum, false}};
using ArraySet = Field<CorrResults, std::vector<double>>;  // the name is the dataset's path
constexpr ArraySet theta_arrays[] = {{L::pair_count_theta, &CorrResults::pair_count_theta},
                                     {L::pair_sum_theta, &CorrResults::pair_sum_theta}};
constexpr ArraySet frame_arrays[] = {{L::frames_norm, &CorrResults::frame_norm},
                                     {L::frames_grains, &CorrResults::frame_grains},
                                     {L::frames_I0, &CorrResults::frame_I0},
                                     {L::frames_I1, &CorrResults::frame_I1}};

std::string err(const char* path) { return std::string(path) + L::error_suffix; }

std::uint64_t u(std::int64_t v) { return v < 0 ? 0 : static_cast<std::uint64_t>(v); }

}  // namespace

std::string dataset_path(CorrQuantity q) {
  switch (q) {
    case CorrQuantity::C:
      return L::C;
    case CorrQuantity::C_pair:
      return L::C_pair;
    case CorrQuantity::C_theta:
      return L::C_theta;
    case CorrQuantity::C_pair_theta:
      return L::C_pair_theta;
    case CorrQuantity::S:
      return L::sk_S;
  }
  return L::C;
}

void write(ResultsWriter& w, const Provenance& provenance, const CorrResults& r) {
  w.begin_group(std::string(group_name(ResultsGroup::corr)), provenance);
  const std::string g = L::group;
  results_io::write_attributes(w, g, r, double_attrs);
  results_io::write_attributes(w, g, r, int_attrs);
  results_io::write_attributes(w, g, r, text_attrs);
  if (r.time_average != "per-frame" && r.time_average != "pooled")
    throw FormatError(w.path(), g, "time_average '" + r.time_average + "': expected per-frame or pooled");
  w.attribute(g, time_average, r.time_average);
  if (r.force_check_max_relative_deviation) w.attribute(g, force_check, *r.force_check_max_relative_deviation);
  if (r.mpi_ranks) w.attribute(g, mpi_ranks, *r.mpi_ranks);
  if (r.hybrid) {
    w.attribute(g, split, r.hybrid->split);
    w.attribute(g, split_bins, r.hybrid->split_bins);
  }
  if (r.fft) {
    w.attribute(g, grid, r.fft->grid);
    w.attribute(g, assignment, r.fft->assignment);
    results_io::write_flag(w, g, interlace, r.fft->interlace);
    results_io::write_flag(w, g, compensate, r.fft->compensate);
  }
  const std::uint64_t nl = u(r.n_l), nt = u(r.n_theta);
  const Shape iso{nl}, aniso{nl, nt};
  w.write(L::l_edges, r.l_edges, {nl + 1});
  w.write(L::l_centers, r.l_centers, iso);
  w.write(L::theta_edges, r.theta_edges, {nt + 1});
  w.write(L::theta_centers, r.theta_centers, {nt});
  for (const auto& e : estimates) {
    const auto& v = r.*e.member;
    w.write(e.path, v.value, e.theta ? aniso : iso);
    w.write(err(e.path), v.error, e.theta ? aniso : iso);
  }
  for (const auto& a : theta_arrays) w.write(a.name, r.*a.member, aniso);
  if (r.blocks) {
    const auto& b = *r.blocks;
    const std::uint64_t G = b.frames.size();
    w.write(L::blocks_C, b.C, {G, nl});
    w.write(L::blocks_C_pair, b.C_pair, {G, nl});
    w.write(L::blocks_C_theta, b.C_theta, {G, nl, nt});
    w.write(L::blocks_C_pair_theta, b.C_pair_theta, {G, nl, nt});
    w.write(L::blocks_frames, b.frames, {G});
    w.write(L::blocks_weight, b.weight, {G});
  }
  for (const auto& a : frame_arrays) w.write(a.name, r.*a.member, {(r.*a.member).size()});
  if (r.sk) {
    const auto& s = *r.sk;
    const std::uint64_t nk = s.k_centers.size();
    w.write(L::sk_k_edges, s.k_edges, {nk + 1});
    w.write(L::sk_k_centers, s.k_centers, {nk});
    w.write(L::sk_S, s.S, {nk});
    w.write(L::sk_S_err, s.S_err, {nk});
    w.write(L::sk_S_theta, s.S_theta, {nk, u(s.n_theta)});
    w.write(L::sk_modes, s.modes, {nk});
    if (!s.block_S.empty()) {
      if (!r.blocks) throw FormatError(w.path(), L::blocks_S, "block means of S without blocks");
      w.write(L::blocks_S, s.block_S, {r.blocks->frames.size(), nk});
    }
  }
}

CorrResults read_corr(const ResultsReader& reader) {
  reader.require(ResultsGroup::corr);
  const In in(reader);
  const std::string g = L::group;
  CorrResults r;
  results_io::read_attributes(in, g, r, double_attrs);
  results_io::read_attributes(in, g, r, int_attrs);
  results_io::read_attributes(in, g, r, text_attrs);
  if (r.n_l < 1) in.fail(g, "attribute 'n_l': expected at least 1, found " + std::to_string(r.n_l));
  if (r.n_theta < 1) in.fail(g, "attribute 'n_theta': expected at least 1, found " + std::to_string(r.n_theta));
  if (in.has_attribute(g, time_average)) {
    r.time_average = in.text(g, time_average);
    if (r.time_average != "per-frame" && r.time_average != "pooled")
      in.fail(g, "attribute 'time_average': expected per-frame or pooled, found '" + r.time_average + "'");
  }
  r.force_check_max_relative_deviation = in.optional_number(g, force_check);
  if (in.has_attribute(g, mpi_ranks)) r.mpi_ranks = in.integer(g, mpi_ranks);
  if (in.has_attribute(g, split)) r.hybrid = CorrHybridSettings{in.number(g, split), in.integer(g, split_bins)};
  if (in.has_attribute(g, grid))
    r.fft = CorrFftSettings{in.integer(g, grid), in.text(g, assignment), in.flag(g, interlace), in.flag(g, compensate)};

  const std::uint64_t nl = u(r.n_l), nt = u(r.n_theta);
  const Shape iso{nl}, aniso{nl, nt};
  r.l_edges = in.doubles(L::l_edges, {nl + 1});
  r.l_centers = in.doubles(L::l_centers, iso);
  r.theta_edges = in.doubles(L::theta_edges, {nt + 1});
  r.theta_centers = in.doubles(L::theta_centers, {nt});
  for (const auto& e : estimates) {
    auto& v = r.*e.member;
    v.value = in.doubles(e.path, e.theta ? aniso : iso);
    v.error = in.doubles(err(e.path), e.theta ? aniso : iso);
  }
  for (const auto& a : theta_arrays) r.*a.member = in.doubles(a.name, aniso);
  if (in.exists(L::blocks)) {
    CorrBlocks b;
    b.frames = in.doubles(L::blocks_frames);
    const std::uint64_t G = b.frames.size();
    b.weight = in.exists(L::blocks_weight) ? in.doubles(L::blocks_weight, {G}) : b.frames;
    b.C = in.doubles(L::blocks_C, {G, nl});
    b.C_pair = in.doubles(L::blocks_C_pair, {G, nl});
    b.C_theta = in.doubles(L::blocks_C_theta, {G, nl, nt});
    b.C_pair_theta = in.doubles(L::blocks_C_pair_theta, {G, nl, nt});
    r.blocks = std::move(b);
  }
  r.frame_norm = in.doubles(L::frames_norm);
  const std::uint64_t F = r.frame_norm.size();
  for (const auto& a : frame_arrays)
    if (a.member != &CorrResults::frame_norm) r.*a.member = in.doubles(a.name, {F});
  if (in.exists(L::sk)) {
    CorrStructureFactor s;
    s.k_centers = in.doubles(L::sk_k_centers);
    const std::uint64_t nk = s.k_centers.size();
    s.k_edges = in.doubles(L::sk_k_edges, {nk + 1});
    s.S = in.doubles(L::sk_S, {nk});
    s.S_err = in.doubles(L::sk_S_err, {nk});
    s.modes = in.doubles(L::sk_modes, {nk});
    // S_theta [n_k][n]: its angle bins are S's own.
    const Shape st = in.shape(L::sk_S_theta);
    if (st.size() != 2 || st[0] != nk)
      in.fail(L::sk_S_theta,
              "expected shape [" + std::to_string(nk) + ", n_theta], found " + results_io::shape_text(st));
    s.n_theta = static_cast<std::int64_t>(st[1]);
    s.S_theta = in.doubles(L::sk_S_theta, st);
    if (r.blocks && in.exists(L::blocks_S)) s.block_S = in.doubles(L::blocks_S, {r.blocks->frames.size(), nk});
    r.sk = std::move(s);
  }
  return r;
}

}  // namespace grancorr::formats
