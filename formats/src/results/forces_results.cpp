#include "grancorr/formats/results/forces_results.hpp"

#include "../results_io.hpp"
#include "../results_layout.hpp"

namespace grancorr::formats {

namespace L = results_layout::forces;
using results_io::In;
using results_io::join;

namespace {

// Attributes named once for the writer and the reader: a name and a member of T.
using results_io::Field;

constexpr Field<ForcesResults, std::int64_t> top_ints[] = {{"frames", &ForcesResults::frames},
                                                           {"contacts", &ForcesResults::contacts},
                                                           {"approaching", &ForcesResults::approaching},
                                                           {"blocks", &ForcesResults::blocks}};
constexpr Field<ForcesResults, double> top_doubles[] = {
    {"mean_force", &ForcesResults::mean_force},           {"mean_force_error", &ForcesResults::mean_force_error},
    {"mean_force_bc", &ForcesResults::mean_force_bc},     {"mean_force_bc_error", &ForcesResults::mean_force_bc_error},
    {"second_moment_f", &ForcesResults::second_moment_f}, {"block_tau_int", &ForcesResults::block_tau_int},
    {"block_length", &ForcesResults::block_length}};
using HistogramAt = Field<ForcesResults, ForceHistogram>;  // the name is the group's path
constexpr HistogramAt histograms[] = {{L::pdf_linear, &ForcesResults::pdf_linear},
                                      {L::pdf_log, &ForcesResults::pdf_log},
                                      {L::pdf_bc_linear, &ForcesResults::pdf_bc_linear},
                                      {L::pdf_bc_log, &ForcesResults::pdf_bc_log}};
constexpr Field<ForceHistogram, double> histogram_doubles[] = {{"fraction_below", &ForceHistogram::fraction_below},
                                                               {"fraction_above", &ForceHistogram::fraction_above}};
constexpr Field<ForceMode, double> mode_doubles[] = {{"f_max", &ForceMode::f_max},
                                                     {"ci_low", &ForceMode::ci_low},
                                                     {"ci_high", &ForceMode::ci_high},
                                                     {"confidence", &ForceMode::confidence},
                                                     {"bootstrap_sd", &ForceMode::bootstrap_sd},
                                                     {"p_zero", &ForceMode::p_zero},
                                                     {"bandwidth", &ForceMode::bandwidth},
                                                     {"grid_step", &ForceMode::grid_step},
                                                     {"density_at_max", &ForceMode::density_at_max},
                                                     {"density_at_zero", &ForceMode::density_at_zero}};
constexpr Field<ForceMode, std::int64_t> mode_ints[] = {{"replicates", &ForceMode::replicates},
                                                        {"blocks", &ForceMode::blocks}};
constexpr Field<ForceMode, bool> mode_flags[] = {{"at_zero", &ForceMode::at_zero},
                                                 {"blocks_were_chunks", &ForceMode::blocks_were_chunks}};
constexpr Field<ForceMode, std::string> mode_texts[] = {{"verdict", &ForceMode::verdict},
                                                        {"method", &ForceMode::method}};
constexpr Field<ForceComparison, double> comparison_doubles[] = {
    {"ks", &ForceComparison::ks},
    {"hellinger", &ForceComparison::hellinger},
    {"l1", &ForceComparison::l1},
    {"match_fraction", &ForceComparison::match_fraction},
    {"match_fraction_error", &ForceComparison::match_fraction_error},
    {"match_fraction_approaching", &ForceComparison::match_fraction_approaching},
    {"match_tolerance", &ForceComparison::match_tolerance},
    {"approaching_fraction", &ForceComparison::approaching_fraction}};
constexpr Field<ForceCoordination, double> coordination_doubles[] = {
    {"z", &ForceCoordination::z},
    {"z_error", &ForceCoordination::z_error},
    {"contacting_fraction", &ForceCoordination::contacting_fraction}};
constexpr Field<ForceClusters, double> cluster_doubles[] = {
    {"per_frame", &ForceClusters::per_frame},
    {"mean_size", &ForceClusters::mean_size},
    {"mean_size_error", &ForceClusters::mean_size_error},
    {"weighted_size", &ForceClusters::weighted_size},
    {"weighted_size_error", &ForceClusters::weighted_size_error},
    {"mean_rg", &ForceClusters::mean_rg},
    {"mean_rg_error", &ForceClusters::mean_rg_error},
    {"largest_mean", &ForceClusters::largest_mean},
    {"wrapping_frame_fraction", &ForceClusters::wrapping_frame_fraction}};
constexpr const char* wrapping_clusters = "wrapping_clusters";
constexpr Field<ForceFriction, double> friction_doubles[] = {
    {"sliding_fraction", &ForceFriction::sliding_fraction},
    {"sliding_fraction_error", &ForceFriction::sliding_fraction_error},
    {"slip_tolerance", &ForceFriction::slip_tolerance},
    {"coulomb_violation_fraction", &ForceFriction::coulomb_violation_fraction}};
constexpr const char* friction_contacts = "contacts";

void write_histogram(ResultsWriter& w, const std::string& at, const ForceHistogram& h) {
  const std::uint64_t nb = h.density.size();
  w.write(join(at, L::edges), h.edges, {nb + 1});
  w.write(join(at, L::centers), h.centers, {nb});
  w.write(join(at, L::density), h.density, {nb});
  w.write(join(at, L::error), h.error, {nb});
  w.write(join(at, L::count), h.count, {nb});
  results_io::write_attributes(w, at, h, histogram_doubles);
}

ForceHistogram read_histogram(const In& in, const std::string& at) {
  ForceHistogram h;
  h.density = in.doubles(join(at, L::density));
  const std::uint64_t nb = h.density.size();
  h.edges = in.doubles(join(at, L::edges), {nb + 1});
  h.centers = in.doubles(join(at, L::centers), {nb});
  h.error = in.doubles(join(at, L::error), {nb});
  h.count = in.doubles(join(at, L::count), {nb});
  results_io::read_attributes(in, at, h, histogram_doubles);
  return h;
}

void write_mode(ResultsWriter& w, const std::string& at, const ForceMode& m) {
  results_io::write_one(w, join(at, L::f_max), m.f_max);
  results_io::write_attributes(w, at, m, mode_doubles);
  results_io::write_attributes(w, at, m, mode_ints);
  results_io::write_attributes(w, at, m, mode_flags);
  results_io::write_attributes(w, at, m, mode_texts);
}

ForceMode read_mode(const In& in, const std::string& at) {
  ForceMode m;
  (void)in.doubles(join(at, L::f_max), {1});
  results_io::read_attributes(in, at, m, mode_doubles);
  results_io::read_attributes(in, at, m, mode_ints);
  results_io::read_attributes(in, at, m, mode_flags);
  results_io::read_attributes(in, at, m, mode_texts);
  return m;
}

}  // namespace

void write(ResultsWriter& w, const Provenance& provenance, const ForcesResults& r) {
  w.begin_group(std::string(group_name(ResultsGroup::forces)), provenance);
  const std::string g = L::group;
  results_io::write_attributes(w, g, r, top_ints);
  results_io::write_attributes(w, g, r, top_doubles);
  for (const auto& h : histograms) write_histogram(w, h.name, r.*h.member);
  const std::uint64_t np = r.kde_f.size();
  w.write(L::kde_f, r.kde_f, {np});
  w.write(L::kde_density, r.kde_density, {np});
  w.write(L::kde_density_bc, r.kde_density_bc, {np});
  write_mode(w, L::fmax, r.fmax);
  write_mode(w, L::fmax_bc, r.fmax_bc);
  results_io::write_one(w, L::comparison_ks, r.comparison.ks);
  results_io::write_attributes(w, L::comparison, r.comparison, comparison_doubles);
  const auto& c = r.coordination;
  results_io::write_one(w, L::coordination_z, c.z);
  results_io::write_attributes(w, L::coordination, c, coordination_doubles);
  w.write(L::coordination_contacts_per_grain, c.contacts_per_grain, {c.contacts_per_grain.size()});
  w.write(L::coordination_fraction, c.fraction, {c.contacts_per_grain.size()});
  const auto& cl = r.clusters;
  const std::uint64_t ns = cl.size.size();
  w.write(L::clusters_size, cl.size, {ns});
  w.write(L::clusters_count_per_frame, cl.count_per_frame, {ns});
  w.write(L::clusters_rg_mean, cl.rg_mean, {ns});
  results_io::write_attributes(w, L::clusters, cl, cluster_doubles);
  w.attribute(L::clusters, wrapping_clusters, cl.wrapping_clusters);
  if (r.friction) {
    const auto& f = *r.friction;
    write_histogram(w, L::friction_mobilisation, f.mobilisation);
    w.attribute(L::friction, friction_contacts, f.contacts);
    results_io::write_attributes(w, L::friction, f, friction_doubles);
  }
}

ForcesResults read_forces(const ResultsReader& reader) {
  reader.require(ResultsGroup::forces);
  const In in(reader);
  const std::string g = L::group;
  ForcesResults r;
  results_io::read_attributes(in, g, r, top_ints);
  results_io::read_attributes(in, g, r, top_doubles);
  for (const auto& h : histograms) r.*h.member = read_histogram(in, h.name);
  r.kde_f = in.doubles(L::kde_f);
  r.kde_density = in.doubles(L::kde_density, {r.kde_f.size()});
  r.kde_density_bc = in.doubles(L::kde_density_bc, {r.kde_f.size()});
  r.fmax = read_mode(in, L::fmax);
  r.fmax_bc = read_mode(in, L::fmax_bc);
  (void)in.doubles(L::comparison_ks, {1});
  results_io::read_attributes(in, L::comparison, r.comparison, comparison_doubles);
  auto& c = r.coordination;
  (void)in.doubles(L::coordination_z, {1});
  results_io::read_attributes(in, L::coordination, c, coordination_doubles);
  c.contacts_per_grain = in.ints(L::coordination_contacts_per_grain);
  c.fraction = in.doubles(L::coordination_fraction, {c.contacts_per_grain.size()});
  auto& cl = r.clusters;
  cl.size = in.ints(L::clusters_size);
  cl.count_per_frame = in.doubles(L::clusters_count_per_frame, {cl.size.size()});
  cl.rg_mean = in.doubles(L::clusters_rg_mean, {cl.size.size()});
  results_io::read_attributes(in, L::clusters, cl, cluster_doubles);
  cl.wrapping_clusters = in.integer(L::clusters, wrapping_clusters);
  if (in.exists(L::friction)) {
    ForceFriction f;
    f.mobilisation = read_histogram(in, L::friction_mobilisation);
    f.contacts = in.integer(L::friction, friction_contacts);
    results_io::read_attributes(in, L::friction, f, friction_doubles);
    r.friction = std::move(f);
  }
  return r;
}

}  // namespace grancorr::formats
