// The typed results groups (/corr, /xi, /aniso, /forces, /batch, /batch_run): each struct reads back
// equal to what was written, optional parts present or absent; a damaged group (wrong shape,
// missing dataset or attribute, wrong type) or a missing one gives one line naming the file and
// the object. The damage is done with the HDF5 C API, independently of formats/.
#include <hdf5.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "common/temp_dir.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/batch_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;

namespace {

formats::Provenance prov(const std::string& analysis) {
  formats::Provenance p;
  p.analysis = analysis;
  p.command_line = "grancorr-analyze " + analysis + " in.h5";
  p.options_json = "{}";
  return p;
}

// Distinct finite values 1, 2, 3, ... (from `start`), so that a swapped array is seen.
std::vector<double> seq(std::size_t n, double start = 1.0) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + static_cast<double>(i);
  return v;
}

// n_l = 4, n_theta = 2, 3 blocks, 5 frames; with `full`, every optional part (S(k) with 3 |k| bins
// and 2 angles, its block means, the FFT and hybrid settings, the force check, MPI ranks).
formats::CorrResults corr_sample(bool full) {
  formats::CorrResults c;
  c.method = full ? "hybrid" : "direct";
  c.method_reason = "requested";
  c.l_max = 0.2;
  c.dl = 0.05;
  c.n_l = 4;
  c.n_theta = 2;
  c.box_limit = 7.5;
  c.frames = 5;
  c.skipped_frames = 1;
  c.runs = 2;
  c.mean_grains = 40.5;
  c.mean_norm = 3.25;
  c.mean_FF = 0.08;
  c.tau_int = 0.7;
  c.block_length = 1.5;
  c.block_target_length = 2.0;
  c.n_blocks = 3;
  c.forces = "grain";
  c.normalisation_C = "Eq. 2";
  c.normalisation_C_pair = "per pair";
  c.time_average = full ? "pooled" : "per-frame";
  c.l_edges = seq(5, 0.0);
  c.l_centers = seq(4, 0.5);
  c.theta_edges = seq(3, 0.0);
  c.theta_centers = seq(2, 0.5);
  double s = 10.0;
  for (auto* e : {&c.C, &c.C_pair, &c.pair_count, &c.pair_sum}) {
    *e = {seq(4, s), seq(4, s + 100.0)};
    s += 10.0;
  }
  for (auto* e : {&c.C_theta, &c.C_pair_theta}) {
    *e = {seq(8, s), seq(8, s + 100.0)};
    s += 10.0;
  }
  c.pair_count_theta = seq(8, 300.0);
  c.pair_sum_theta = seq(8, 400.0);
  c.frame_norm = seq(5, 500.0);
  c.frame_grains = seq(5, 600.0);
  c.frame_I0 = seq(5, 700.0);
  c.frame_I1 = seq(5, 800.0);
  if (!full) return c;
  c.blocks = formats::CorrBlocks{{2.0, 2.0, 1.0}, seq(12, 1000.0), seq(12, 2000.0),
                                 seq(24, 3000.0), seq(24, 4000.0), {4.0, 5.0, 6.0}};
  c.force_check_max_relative_deviation = 1e-12;
  c.mpi_ranks = 4;
  c.hybrid = formats::CorrHybridSettings{0.1, 2};
  c.fft = formats::CorrFftSettings{64, "tsc", true, false};
  formats::CorrStructureFactor k;
  k.n_theta = 2;
  k.k_edges = seq(4, 0.0);
  k.k_centers = seq(3, 0.25);
  k.S = seq(3, 5000.0);
  k.S_err = seq(3, 6000.0);
  k.S_theta = seq(6, 7000.0);
  k.modes = seq(3, 8000.0);
  k.block_S = seq(9, 9000.0);
  c.sk = std::move(k);
  return c;
}

formats::XiResults xi_sample() {
  formats::XiResults x;
  x.source = "/corr/C";
  x.xi_el_source = "value 0.8";
  x.regime_threshold = 1.25;
  formats::XiEstimatorResult a;
  a.name = "integral_ratio";
  a.applicable = true;
  a.value = 1.1;
  a.standard_error = 0.05;
  a.fit_standard_error = 0.04;
  a.chi2 = 3.0;
  a.dof = 2.0;
  a.p_value = 0.2;
  a.range_min = 0.0;
  a.range_max = 6.0;
  a.replicates = 400;
  a.replicates_applicable = 399;
  a.points = 120;
  a.rule = "midpoint rule";
  a.error_method = "block bootstrap";
  a.details = {{"integral_C", 0.5}, {"xi_at_half_lmax", 1.05}};  // in name order, as read back
  a.ratio = formats::XiRatioResult{0.8, 0.01, 1.375, 0.07, "network"};
  formats::XiEstimatorResult b;
  b.name = "ornstein_zernike";
  b.applicable = false;
  b.value = -1.0;  // NaN in real files; finite here so that == compares
  b.standard_error = -1.0;
  b.fit_standard_error = b.chi2 = b.dof = b.p_value = b.range_min = b.range_max = -1.0;
  b.not_applicable = "no S(k)";
  x.estimators = {a, b};
  x.cutoff_scan_lmax = {1.0, 2.0, 3.0};
  x.cutoff_scan_xi = {0.9, 1.0, 1.1};
  return x;
}

formats::AnisoResults aniso_sample(bool applicable) {
  formats::AnisoResults a;
  a.theta = seq(4, 0.25);
  a.xi = seq(applicable ? 4 : 2, 1.0);
  a.xi_se = seq(applicable ? 4 : 2, 0.1);
  a.xi_not_applicable.assign(a.xi.size(), "");
  if (!applicable) a.xi_not_applicable.back() = "too few points";
  a.estimator = "integral_ratio";
  a.source = "/corr/C_theta";
  a.not_applicable = applicable ? "" : "not applicable in the bin theta = 1.25";
  a.error_method = "block bootstrap";
  a.blocks = "3 block samples of C_theta";
  a.model = "xi(theta)/<xi> = 1 - a0 sin 2(theta - theta0)";
  if (!applicable) return a;
  formats::AnisoFit f;
  f.ratio = seq(4, 0.9);
  f.ratio_se = seq(4, 0.01);
  double v = 1.0;
  for (double* m : {&f.mean_xi, &f.mean_xi_se, &f.a0, &f.a0_se, &f.a0_fit_se, &f.theta0, &f.theta0_se, &f.theta0_fit_se,
                    &f.chi2, &f.dof, &f.p_value, &f.extended_chi2, &f.extended_dof, &f.extended_p_value, &f.theta_max,
                    &f.theta_max_se, &f.theta_max_bin, &f.compression_offset})
    *m = v++;
  f.harmonics = {{1, 0.1, 0.2, 0.3, 0.04}, {2, 0.5, 0.6, 0.7, 0.08}};
  a.fit = std::move(f);
  return a;
}

formats::ForceHistogram histogram(std::size_t nb, double start) {
  return {seq(nb + 1, start),
          seq(nb, start + 0.5),
          seq(nb, start + 10),
          seq(nb, start + 20),
          seq(nb, start + 30),
          0.01,
          0.02};
}

formats::ForceMode mode(double f) {
  formats::ForceMode m;
  m.f_max = f;
  m.ci_low = f - 0.1;
  m.ci_high = f + 0.1;
  m.confidence = 0.95;
  m.bootstrap_sd = 0.05;
  m.at_zero = f == 0.0;
  m.verdict = "peak at f > 0";
  m.p_zero = 0.0;
  m.bandwidth = 0.07;
  m.grid_step = 0.001;
  m.density_at_max = 0.9;
  m.density_at_zero = 0.3;
  m.replicates = 200;
  m.blocks = 17;
  m.blocks_were_chunks = true;
  m.method = "Gaussian KDE";
  return m;
}

formats::ForcesResults forces_sample(bool friction) {
  formats::ForcesResults r;
  r.frames = 20;
  r.contacts = 4000;
  r.approaching = 1200;
  r.mean_force = 1.5;
  r.mean_force_error = 0.01;
  r.mean_force_bc = 1.7;
  r.mean_force_bc_error = 0.02;
  r.second_moment_f = 1.4;
  r.block_tau_int = 0.6;
  r.block_length = 2.0;
  r.blocks = 10;
  r.pdf_linear = histogram(5, 0.0);
  r.pdf_log = histogram(4, 100.0);
  r.pdf_bc_linear = histogram(5, 200.0);
  r.pdf_bc_log = histogram(4, 300.0);
  r.kde_f = seq(6, 0.0);
  r.kde_density = seq(6, 1.0);
  r.kde_density_bc = seq(6, 2.0);
  r.fmax = mode(0.6);
  r.fmax_bc = mode(0.0);
  r.comparison = {0.1, 0.2, 0.3, 0.4, 0.05, 0.6, 1e-4, 0.3};
  r.coordination = {3.1, 0.02, 0.9, {0, 1, 2, 3}, {0.1, 0.2, 0.3, 0.4}};
  r.clusters.size = {2, 3, 7};
  r.clusters.count_per_frame = {5.0, 2.0, 0.5};
  r.clusters.rg_mean = {0.7, 0.9, 1.6};
  r.clusters.per_frame = 7.5;
  r.clusters.mean_size = 2.9;
  r.clusters.wrapping_clusters = 1;
  if (friction) r.friction = formats::ForceFriction{histogram(3, 400.0), 2500, 0.3, 0.01, 1e-4, 0.001};
  return r;
}

formats::BatchResults batch_sample() {
  formats::BatchResults b;
  const std::size_t n = formats::batch_float_columns().size();
  b.runs.push_back({"a.h5", "ok", "", "network", seq(n, 0.5)});
  b.runs.push_back({"b.h5", "failed", "b.h5: truncated", "", seq(n, 100.0)});
  b.nu_bc = {{0.5, 0.0, 0.61, 0.02}, {0.9, 0.0, 0.66, 0.03}};
  b.nu_c = {{0.5, 0.0, 0.84, 0.01, 1.1, 0.2, 1.3, ""}, {0.9, 0.0, 0.86, 0.02, 1.3, 0.3, 0.9, "few points"}};
  b.info = {{"xi_el", "default: 0.785 x mean diameter"}, {"z_note", "text"}};  // in name order
  return b;
}

template <class T>
void write_one(const std::string& path, const std::string& analysis, const T& x,
               formats::ResultsWriter::Mode mode = formats::ResultsWriter::Mode::create) {
  formats::ResultsWriter w(path, mode);
  formats::write(w, prov(analysis), x);
  w.commit();
}

// Independent damage with the HDF5 C API.
void h5_check(bool ok) { REQUIRE(ok); }

void replace_doubles(const std::string& file, const std::string& path, const std::vector<hsize_t>& dims) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  h5_check(f >= 0);
  h5_check(H5Ldelete(f, path.c_str(), H5P_DEFAULT) >= 0);
  const hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, path.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  h5_check(d >= 0);
  H5Dclose(d);
  H5Sclose(s);
  H5Fclose(f);
}

void replace_with_ints(const std::string& file, const std::string& path, hsize_t n) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  h5_check(f >= 0);
  h5_check(H5Ldelete(f, path.c_str(), H5P_DEFAULT) >= 0);
  const hid_t s = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, path.c_str(), H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  h5_check(d >= 0);
  H5Dclose(d);
  H5Sclose(s);
  H5Fclose(f);
}

void remove_object(const std::string& file, const std::string& path) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  h5_check(f >= 0);
  h5_check(H5Ldelete(f, path.c_str(), H5P_DEFAULT) >= 0);
  H5Fclose(f);
}

void remove_attribute(const std::string& file, const std::string& object, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  h5_check(f >= 0);
  h5_check(H5Adelete_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT) >= 0);
  H5Fclose(f);
}

void string_attribute(const std::string& file, const std::string& object, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  h5_check(f >= 0);
  H5Adelete_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT);
  const hid_t o = H5Oopen(f, object.c_str(), H5P_DEFAULT);
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, 4);
  const hid_t s = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(o, name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT);
  h5_check(a >= 0);
  H5Awrite(a, t, "abc");
  H5Aclose(a);
  H5Sclose(s);
  H5Tclose(t);
  H5Oclose(o);
  H5Fclose(f);
}

// The one line of the FormatError that reading `file` with `read` throws.
template <class Read>
std::string error_of(const std::string& file, Read read) {
  try {
    (void)read(formats::ResultsReader(file));
  } catch (const formats::FormatError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("results groups: each struct reads back equal, optional parts present or absent", "[formats][results]") {
  test::TempDir dir;
  const auto file = dir.file("res.h5");
  for (const bool full : {false, true}) {
    INFO("full " << full);
    const auto c = corr_sample(full);
    write_one(file, "corr", c);
    const formats::ResultsReader r(file);
    const auto back = formats::read_corr(r);
    CHECK(back.blocks.has_value() == full);
    CHECK(back.sk.has_value() == full);
    CHECK(back == c);
    CHECK(r.provenance(formats::ResultsGroup::corr).analysis == "corr");
  }
  // Blocks without block means of S: S(k) read without them.
  {
    auto c = corr_sample(true);
    c.sk->block_S.clear();
    write_one(file, "corr", c);
    CHECK(formats::read_corr(formats::ResultsReader(file)) == c);
  }
  // Every group in one file: an update keeps the others.
  const auto x = xi_sample();
  write_one(file, "xi", x, formats::ResultsWriter::Mode::update);
  for (const bool applicable : {true, false}) {
    const auto a = aniso_sample(applicable);
    write_one(file, "aniso", a, formats::ResultsWriter::Mode::update);
    CHECK(formats::read_aniso(formats::ResultsReader(file)) == a);
  }
  for (const bool friction : {true, false}) {
    const auto f = forces_sample(friction);
    write_one(file, "forces", f, formats::ResultsWriter::Mode::update);
    CHECK(formats::read_forces(formats::ResultsReader(file)) == f);
  }
  const formats::BatchRunResults br{{"corr", "xi"}, {"{\"a\":1}", "{}"}};
  write_one(file, "batch_run", br, formats::ResultsWriter::Mode::update);
  const formats::ResultsReader r(file);
  const auto xb = formats::read_xi(r);
  CHECK(xb == x);
  REQUIRE(xb.find("integral_ratio") != nullptr);
  CHECK(xb.find("integral_ratio")->ratio->regime == "network");
  CHECK(xb.find("envelope") == nullptr);
  CHECK(formats::read_batch_run(r) == br);
  CHECK(formats::read_corr(r).sk.has_value());
  for (const auto g : {formats::ResultsGroup::corr, formats::ResultsGroup::xi, formats::ResultsGroup::aniso,
                       formats::ResultsGroup::forces, formats::ResultsGroup::batch_run}) {
    CHECK(r.has(g));
    CHECK(formats::results_group(formats::group_name(g)) == g);
  }
  CHECK_FALSE(r.has(formats::ResultsGroup::batch));

  const auto table = dir.file("table.h5");
  const auto b = batch_sample();
  write_one(table, "batch", b);
  const auto bb = formats::read_batch(formats::ResultsReader(table));
  CHECK(bb == b);
  CHECK(bb.column("e_t") == std::vector<double>{2.5, 102.0});
  CHECK_THROWS_AS(bb.column("bogus"), std::out_of_range);
  // An empty table.
  write_one(table, "batch", formats::BatchResults{});
  CHECK(formats::read_batch(formats::ResultsReader(table)) == formats::BatchResults{});
}

TEST_CASE("results groups: a writer refuses sizes that do not match the group's dimensions", "[formats][results]") {
  test::TempDir dir;
  const auto file = dir.file("res.h5");
  auto c = corr_sample(true);
  c.C.error.pop_back();
  formats::ResultsWriter w(file, formats::ResultsWriter::Mode::create);
  CHECK_THROWS_AS(formats::write(w, prov("corr"), c), formats::FormatError);
  auto b = batch_sample();
  b.runs[1].values.pop_back();
  CHECK_THROWS_WITH(formats::write(w, prov("batch"), b), Catch::Contains("b.h5"));
  auto a = aniso_sample(true);
  a.xi_not_applicable.pop_back();
  CHECK_THROWS_AS(formats::write(w, prov("aniso"), a), formats::FormatError);
}

TEST_CASE("results groups: damage is one line naming the file and the object", "[formats][results][bad]") {
  test::TempDir dir;
  const auto file = dir.file("res.h5");
  auto fresh = [&] {
    write_one(file, "corr", corr_sample(true));
    write_one(file, "xi", xi_sample(), formats::ResultsWriter::Mode::update);
    write_one(file, "aniso", aniso_sample(true), formats::ResultsWriter::Mode::update);
    write_one(file, "forces", forces_sample(true), formats::ResultsWriter::Mode::update);
  };
  auto corr = [](const formats::ResultsReader& r) { return formats::read_corr(r); };
  SECTION("wrong shape") {
    fresh();
    replace_doubles(file, "/corr/C_err", {3});
    CHECK(error_of(file, corr) == file + ": /corr/C_err: expected shape [4], found [3]");
    replace_doubles(file, "/corr/blocks/C_theta", {3, 4, 3});
    replace_doubles(file, "/corr/C_err", {4});
    CHECK(error_of(file, corr) == file + ": /corr/blocks/C_theta: expected shape [3, 4, 2], found [3, 4, 3]");
    replace_doubles(file, "/forces/pdf/log/edges", {4});
    CHECK(error_of(file, [](const auto& r) { return formats::read_forces(r); }) ==
          file + ": /forces/pdf/log/edges: expected shape [5], found [4]");
    replace_doubles(file, "/aniso/ratio", {4, 1});
    CHECK(error_of(file, [](const auto& r) { return formats::read_aniso(r); }) ==
          file + ": /aniso/ratio: expected shape [4], found [4, 1]");
  }
  SECTION("missing dataset or attribute") {
    fresh();
    remove_object(file, "/corr/l_edges");
    CHECK(error_of(file, corr) == file + ": /corr/l_edges: missing dataset");
    fresh();
    remove_attribute(file, "/corr", "dl");
    CHECK(error_of(file, corr) == file + ": /corr: missing attribute 'dl'");
    remove_object(file, "/xi/integral_ratio/rule");
    CHECK(error_of(file, [](const auto& r) { return formats::read_xi(r); }) ==
          file + ": /xi/integral_ratio/rule: missing dataset");
    fresh();
    remove_object(file, "/xi/ornstein_zernike");
    CHECK(error_of(file, [](const auto& r) { return formats::read_xi(r); }) ==
          file + ": /xi/ornstein_zernike: missing");
  }
  SECTION("wrong type") {
    fresh();
    replace_with_ints(file, "/corr/C", 4);
    CHECK(error_of(file, corr) == file + ": /corr/C: expected float64, found int64");
    fresh();
    string_attribute(file, "/corr", "n_l");
    CHECK(error_of(file, corr) == file + ": /corr: attribute 'n_l': expected an integer, found a string");
    string_attribute(file, "/forces/fmax", "f_max");
    CHECK(error_of(file, [](const auto& r) { return formats::read_forces(r); }) ==
          file + ": /forces/fmax: attribute 'f_max': expected a number, found a string");
    fresh();
    replace_doubles(file, "/forces/clusters/size", {3});
    CHECK(error_of(file, [](const auto& r) { return formats::read_forces(r); }) ==
          file + ": /forces/clusters/size: expected int64, found float64");
  }
  SECTION("missing group: which command writes it") {
    write_one(file, "forces", forces_sample(false));
    CHECK(error_of(file, corr) ==
          file + ": /corr: no correlation results in this file (run `grancorr-analyze corr` first)");
    CHECK_THAT(error_of(file, [](const auto& r) { return formats::read_xi(r); }),
               Catch::Contains("/xi: ") && Catch::Contains("`grancorr-analyze xi` first"));
    CHECK_THAT(error_of(file, [](const auto& r) { return formats::read_batch(r); }),
               Catch::Contains("/batch: ") && Catch::Contains("`grancorr-analyze batch` first"));
  }
  // Every message is one line.
  CHECK(error_of(file, corr).find('\n') == std::string::npos);
}

TEST_CASE("results groups: /corr before the time average reads as per-frame, block weights the frames",
          "[formats][results]") {
  // A file written before corr --time-average has neither the attribute nor blocks/weight: its C
  // was the per-frame mean, and its block rows re-average with their frames.
  test::TempDir dir;
  const auto file = dir.file("res.h5");
  const auto c = corr_sample(true);
  write_one(file, "corr", c);
  remove_attribute(file, "/corr", "time_average");
  remove_object(file, "/corr/blocks/weight");
  const auto old = formats::read_corr(formats::ResultsReader(file));
  CHECK(old.time_average == "per-frame");
  REQUIRE(old.blocks);
  CHECK(old.blocks->weight == c.blocks->frames);
  // An unknown value is refused, naming the attribute; so is writing one.
  write_one(file, "corr", c);
  string_attribute(file, "/corr", "time_average");
  CHECK(error_of(file, [](const auto& r) { return formats::read_corr(r); }) ==
        file + ": /corr: attribute 'time_average': expected per-frame or pooled, found 'abc'");
  auto bad = c;
  bad.time_average = "mean";
  CHECK_THROWS_AS(write_one(file, "corr", bad), formats::FormatError);
}

TEST_CASE("results groups: quantity paths name the /corr datasets", "[formats][results]") {
  CHECK(formats::dataset_path(formats::CorrQuantity::C) == "/corr/C");
  CHECK(formats::dataset_path(formats::CorrQuantity::C_pair_theta) == "/corr/C_pair_theta");
  CHECK(formats::dataset_path(formats::CorrQuantity::S) == "/corr/sk/S");
}
