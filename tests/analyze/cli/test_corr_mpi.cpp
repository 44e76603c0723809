// grancorr-analyze corr under mpirun (frame blocks): the results file of 2 (and 3) ranks
// equals the serial one, dataset by dataset over all of /corr; a failure in one rank's block is
// reported once, with exit code 2 and no results file. Registered only when built with MPI.
#include <hdf5.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/mpirun.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
// A real simulator run (300 grains, 200 frames; data-samples/make_samples.sh).
const std::string sample = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dense_nu0.80_e0.5_mu0.h5";

herr_t collect(hid_t group, const char* name, const H5L_info_t*, void* out) {
  const hid_t obj = H5Oopen(group, name, H5P_DEFAULT);
  if (obj < 0) return -1;
  if (H5Iget_type(obj) == H5I_DATASET) static_cast<std::vector<std::string>*>(out)->push_back(name);
  H5Oclose(obj);
  return 0;
}

// Every dataset below /corr (relative names, e.g. "blocks/C"), provenance excluded (it records
// the command line and time).
std::vector<std::string> corr_datasets(const std::string& path) {
  std::vector<std::string> names;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t g = H5Gopen(f, "/corr", H5P_DEFAULT);
  REQUIRE(g >= 0);
  H5Lvisit(g, H5_INDEX_NAME, H5_ITER_INC, collect, &names);
  H5Gclose(g);
  H5Fclose(f);
  names.erase(
      std::remove_if(names.begin(), names.end(), [](const std::string& n) { return n.rfind("provenance", 0) == 0; }),
      names.end());
  return names;
}

// Largest |a − b| over the largest |a| of a dataset (NaN in both places counts as equal; NaN in
// one only as infinitely different).
double relative_difference(const formats::DatasetValues& a, const formats::DatasetValues& b) {
  if (a.shape != b.shape || a.data.size() != b.data.size()) return INFINITY;
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    const bool na = std::isnan(a.data[i]), nb = std::isnan(b.data[i]);
    if (na || nb) {
      if (na != nb) return INFINITY;
      continue;
    }
    diff = std::max(diff, std::abs(a.data[i] - b.data[i]));
    scale = std::max(scale, std::abs(a.data[i]));
  }
  return diff == 0.0 ? 0.0 : diff / scale;
}

// Runs corr serially and under mpirun with the same options; returns the worst relative
// difference over the datasets of /corr (all of which must exist in both files).
double serial_vs_mpi(const test::TempDir& dir, const std::string& options, int ranks) {
  const auto serial = dir.file("serial.h5"), mpi = dir.file("mpi" + std::to_string(ranks) + ".h5");
  const auto s = test::run_command(exe + " corr " + sample + " " + options + " -q -o " + serial);
  INFO(s.output);
  REQUIRE(s.exit_code == 0);
  const auto m =
      test::run_command(test::mpirun_prefix(ranks) + exe + " corr " + sample + " " + options + " -q -o " + mpi);
  INFO(m.output);
  REQUIRE(m.exit_code == 0);
  const auto names = corr_datasets(serial);
  REQUIRE(names == corr_datasets(mpi));
  REQUIRE(names.size() >= 20);  // C, C_err, ..., blocks/*, frames/* (docs/analyses/corr.md)
  formats::ResultsReader rs(serial), rm(mpi);
  CHECK(std::get<std::int64_t>(rm.attribute("/corr", "mpi_ranks")) == ranks);
  CHECK(std::get<std::int64_t>(rm.attribute("/corr", "frames")) ==
        std::get<std::int64_t>(rs.attribute("/corr", "frames")));
  double worst = 0.0;
  for (const auto& n : names) {
    const double d = relative_difference(rs.read("/corr/" + n), rm.read("/corr/" + n));
    INFO("/corr/" << n);
    CHECK(std::isfinite(d));
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace

TEST_CASE("corr under mpirun: the direct method's results equal serial bit for bit (2 and 3 ranks)", "[corr][mpi]") {
  test::TempDir dir;
  // Same --threads on both sides: the direct kernel's per-thread partial sums are added in thread
  // order, so the thread count (not the rank count) decides the rounding of a frame's histogram.
  // Rank 0 adds the same histograms in the same order as the serial loop: no rounding difference.
  CHECK(serial_vs_mpi(dir, "--method direct --threads 1", 2) == 0.0);
  // 200 frames on 3 ranks: blocks of 67, 67, 66, not aligned with the error blocks.
  CHECK(serial_vs_mpi(dir, "--method direct --threads 1 --ntheta 8", 3) == 0.0);
  // The pooled time average reads the same histograms in the same order: bit for bit too.
  CHECK(serial_vs_mpi(dir, "--method direct --threads 1 --time-average pooled", 2) == 0.0);
}

TEST_CASE("corr under mpirun: the FFT and hybrid methods equal serial to rounding", "[corr][mpi]") {
  test::TempDir dir;
  // Each process plans its FFTs with FFTW_MEASURE, which may pick a different algorithm in each,
  // so a frame's spectrum differs at rounding: ~ε log2(M²) ≈ 4e-15 of the largest value for
  // M = 128. 1e-11 leaves a margin of >1000 while a lost, doubled or reordered frame changes
  // C(ℓ) and its block errors at the 1e-3 level.
  CHECK(serial_vs_mpi(dir, "--method fft --grid 128 --threads 1", 2) < 1e-11);
  // Hybrid: the direct part is exact, the FFT part as above.
  CHECK(serial_vs_mpi(dir, "--method hybrid --grid 128 --threads 1", 2) < 1e-11);
}

TEST_CASE("corr under mpirun: a bad frame in the block of rank 1 is reported once with exit code 2 and no results file",
          "[corr][mpi]") {
  test::TempDir dir;
  const auto run = dir.file("run.h5");
  std::filesystem::copy_file(sample, run);
  {  // A NaN force in the last frame: read (and rejected) only by the rank holding the last block.
    const hid_t f = H5Fopen(run.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t d = H5Dopen(f, "/particles/grains/force/value", H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t dims[3];
    H5Sget_simple_extent_dims(space, dims, nullptr);
    const hsize_t start[3] = {dims[0] - 1, 0, 0}, count[3] = {1, 1, 1};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t mem = H5Screate_simple(3, count, nullptr);
    const double nan = NAN;
    REQUIRE(H5Dwrite(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, &nan) >= 0);
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
  }
  const auto out = dir.file("out.h5");
  const auto r = test::run_command(test::mpirun_prefix(2) + exe + " corr " + run + " --method direct -q -o " + out);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  std::size_t lines = 0;
  for (std::size_t p = r.output.find("grancorr-analyze: "); p != std::string::npos;
       p = r.output.find("grancorr-analyze: ", p + 1))
    ++lines;
  CHECK(lines == 1);
  CHECK(r.output.find("non-finite value") != std::string::npos);
  CHECK(r.output.find("frame 199") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}
