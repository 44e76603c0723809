// Every kind of bad input gives one FormatError naming the file, the object and the problem.
#include <hdf5.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/temp_dir.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "formats/random_run.hpp"

using namespace grancorr;

namespace {
constexpr int N = 20;

std::string good_file(const test::TempDir& dir, const std::string& name) {
  const auto path = dir.file(name);
  test::write_random_run(path, N, 4);
  return path;
}

// Opens a closed file read-write for surgery.
struct Surgery {
  hid_t f;
  explicit Surgery(const std::string& p) : f(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) { REQUIRE(f >= 0); }
  ~Surgery() { H5Fclose(f); }
  void remove(const char* path) const { REQUIRE(H5Ldelete(f, path, H5P_DEFAULT) >= 0); }
  // Overwrites the block start..start+count of a rank-`rank` dataset with `v` (memory type `mem`).
  void write_values(const char* path, const hsize_t* start, const hsize_t* count, int rank, hid_t mem,
                    const void* v) const {
    const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    const hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t ms = H5Screate_simple(rank, count, nullptr);
    REQUIRE(H5Dwrite(d, mem, ms, fs, H5P_DEFAULT, v) >= 0);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
  }
};

// The error message: "FILE: OBJECT: problem", one line.
void expect_error(const std::string& path, const std::string& object, const std::string& problem) {
  try {
    formats::TrajectoryReader r(path);
    // Some problems show only when the frame is read.
    for (std::int64_t t = 0; t < r.frames(); ++t) {
      (void)r.position(t);
      if (r.has(formats::Element::contacts)) (void)r.contacts(t);
    }
    FAIL("no error for " << object << ": " << problem);
  } catch (const formats::FormatError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find(path) == 0);
    CHECK(msg.find(object) != std::string::npos);
    CHECK(msg.find(problem) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
}
}  // namespace

TEST_CASE("bad input: a path that does not exist", "[formats][bad]") {
  test::TempDir dir;
  expect_error(dir.file("nope.h5"), "", "no such file");
}

TEST_CASE("bad input: a file that is not HDF5", "[formats][bad]") {
  test::TempDir dir;
  const auto p = dir.file("text.h5");
  std::ofstream(p) << "this is not HDF5\n";
  expect_error(p, "", "not an HDF5 file");
}

TEST_CASE("bad input: a truncated file", "[formats][bad]") {
  test::TempDir dir;
  const auto p = good_file(dir, "trunc.h5");
  std::filesystem::resize_file(p, std::filesystem::file_size(p) / 2);
  try {
    formats::TrajectoryReader r(p);
    for (std::int64_t t = 0; t < r.frames(); ++t) (void)r.position(t), (void)r.contacts(t, true);
    FAIL("a truncated file was read without error");
  } catch (const formats::FormatError& e) {
    CHECK(std::string(e.what()).find(p) == 0);
  }
}

TEST_CASE("bad input: a missing group or dataset", "[formats][bad]") {
  test::TempDir dir;
  {
    const auto p = good_file(dir, "noh5md.h5");
    Surgery(p).remove("/h5md");
    expect_error(p, "/h5md", "missing group");
  }
  {
    const auto p = good_file(dir, "nopos.h5");
    Surgery(p).remove("/particles/grains/position/value");
    expect_error(p, "/particles/grains/position/value", "missing dataset");
  }
  {
    const auto p = good_file(dir, "nopair.h5");
    Surgery(p).remove("/contacts/pair");
    expect_error(p, "/contacts/pair", "missing dataset");
  }
}

TEST_CASE("bad input: a wrong rank or shape", "[formats][bad]") {
  test::TempDir dir;
  {
    const auto p = good_file(dir, "rank.h5");
    Surgery s(p);
    s.remove("/particles/grains/mass");
    const hsize_t dims[2] = {static_cast<hsize_t>(N), 2};
    const hid_t sp = H5Screate_simple(2, dims, nullptr);
    const hid_t d =
        H5Dcreate2(s.f, "/particles/grains/mass", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<double> ones(2 * N, 1.0);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ones.data());
    H5Dclose(d);
    H5Sclose(sp);
  }
  expect_error(dir.file("rank.h5"), "/particles/grains/mass", "expected shape [20]");
  {
    const auto p = good_file(dir, "dim3.h5");
    Surgery s(p);
    s.remove("/particles/grains/velocity/value");
    const hsize_t dims[3] = {4, static_cast<hsize_t>(N), 3};
    const hid_t sp = H5Screate_simple(3, dims, nullptr);
    const hid_t d =
        H5Dcreate2(s.f, "/particles/grains/velocity/value", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(sp);
  }
  expect_error(dir.file("dim3.h5"), "/particles/grains/velocity/value", "dimension 2 is 3, expected 2");
}

TEST_CASE("bad input: an out-of-range contact index", "[formats][bad]") {
  test::TempDir dir;
  const auto p = good_file(dir, "idx.h5");
  {
    const hsize_t start[2] = {0, 1}, count[2] = {1, 1};
    const int bad = N;  // one past the last grain
    Surgery(p).write_values("/contacts/pair", start, count, 2, H5T_NATIVE_INT, &bad);
  }
  expect_error(p, "/contacts/pair", "invalid for 20 grains");
}

TEST_CASE("bad input: a NaN position", "[formats][bad]") {
  test::TempDir dir;
  const auto p = good_file(dir, "nan.h5");
  {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const hsize_t start[3] = {2, 5, 1}, count[3] = {1, 1, 1};
    Surgery(p).write_values("/particles/grains/position/value", start, count, 3, H5T_NATIVE_DOUBLE, &nan);
  }
  expect_error(p, "/particles/grains/position/value", "non-finite value (nan) at frame 2, item 5");
}

TEST_CASE("bad input: decreasing steps and bad contact offsets", "[formats][bad]") {
  test::TempDir dir;
  {
    const auto p = good_file(dir, "steps.h5");
    const hsize_t start[1] = {1}, count[1] = {1};
    const long long v = 0;  // below step[0] = 3
    Surgery(p).write_values("/particles/grains/position/step", start, count, 1, H5T_NATIVE_LLONG, &v);
  }
  expect_error(dir.file("steps.h5"), "/particles/grains/position/step", "not strictly increasing");
  {
    const auto p = good_file(dir, "offs.h5");
    const hsize_t start[1] = {0}, count[1] = {1};
    const long long v = 2;
    Surgery(p).write_values("/contacts/offset", start, count, 1, H5T_NATIVE_LLONG, &v);
  }
  expect_error(dir.file("offs.h5"), "/contacts/offset", "must start at 0");
}

TEST_CASE("bad input: a contact column shorter than the complete frames need, not a shorter file",
          "[formats][bad][hostile]") {
  test::TempDir dir;
  const auto p = good_file(dir, "short.h5");
  {
    const Surgery s(p);
    const hid_t d = H5Dopen2(s.f, "/contacts/force_normal", H5P_DEFAULT);
    const hsize_t rows = 2;  // the 4 frames own 1 + 4 + 7 + 10 = 22 rows (random_frame)
    REQUIRE(H5Dset_extent(d, &rows) >= 0);
    H5Dclose(d);
  }
  expect_error(p, "/contacts/force_normal", "2 rows, but the 4 complete frames own 22 contacts");
}

TEST_CASE("a killed writer's trailing unwritten step ends the file; one in the middle is an error",
          "[formats][bad][hostile]") {
  test::TempDir dir;
  const long long fill = -1;
  const hsize_t count[1] = {1};
  {
    const auto p = good_file(dir, "tail.h5");
    const hsize_t start[1] = {3};
    Surgery(p).write_values("/particles/grains/position/step", start, count, 1, H5T_NATIVE_LLONG, &fill);
    const formats::TrajectoryReader r(p);
    CHECK(r.frames() == 3);
    CHECK(r.steps().size() == 3);
  }
  {
    const auto p = good_file(dir, "mid.h5");
    const hsize_t start[1] = {1};
    Surgery(p).write_values("/particles/grains/position/step", start, count, 1, H5T_NATIVE_LLONG, &fill);
    expect_error(p, "/particles/grains/position/step", "frame 2: step 23 after the unwritten step of frame 1");
  }
}

TEST_CASE("a results file is recognised where a trajectory is expected", "[formats][bad][hostile]") {
  test::TempDir dir;
  const auto traj = good_file(dir, "t.h5");
  const auto res = dir.file("r.h5");
  {
    const hid_t f = H5Fcreate(res.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(H5Gcreate2(f, "/corr", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Fclose(f);
  }
  CHECK(formats::is_results_file(res));
  CHECK_FALSE(formats::is_results_file(traj));
  CHECK_FALSE(formats::is_results_file(dir.file("missing.h5")));
  CHECK_FALSE(formats::is_results_file(dir.path().string()));
  try {
    formats::TrajectoryReader r(res);
    FAIL("a results file opened as a trajectory");
  } catch (const formats::FormatError& e) {
    CHECK(std::string(e.what()) == res + ": a results file, not a trajectory");
  }
}

TEST_CASE("a file written by another tool with only the required layout is accepted", "[formats][foreign]") {
  // The minimal layout, written with the raw C API as a user's script would: no parameters, no
  // Lees–Edwards element (the offset then comes from the box edges), no contacts.
  test::TempDir dir;
  const auto p = dir.file("foreign.h5");
  const hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  auto group = [&](const char* g) { H5Gclose(H5Gcreate2(f, g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)); };
  auto dataset = [&](const char* path, hid_t type, int rank, const hsize_t* dims, const void* data, hid_t mem) {
    const hid_t s = H5Screate_simple(rank, dims, nullptr);
    const hid_t d = H5Dcreate2(f, path, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(d);
    H5Sclose(s);
  };
  group("/h5md");
  {
    const hsize_t two = 2;
    const hid_t s = H5Screate_simple(1, &two, nullptr);
    const hid_t h = H5Gopen2(f, "/h5md", H5P_DEFAULT);
    const hid_t a2 = H5Acreate2(h, "version", H5T_STD_I32LE, s, H5P_DEFAULT, H5P_DEFAULT);
    const int v[2] = {1, 1};
    H5Awrite(a2, H5T_NATIVE_INT, v);
    H5Aclose(a2);
    H5Gclose(h);
    H5Sclose(s);
  }
  group("/particles");
  group("/particles/grains");
  group("/particles/grains/box");
  {
    const hid_t b = H5Gopen2(f, "/particles/grains/box", H5P_DEFAULT);
    const hid_t s = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(b, "dimension", H5T_STD_I32LE, s, H5P_DEFAULT, H5P_DEFAULT);
    const int two = 2;
    H5Awrite(a, H5T_NATIVE_INT, &two);
    H5Aclose(a);
    H5Sclose(s);
    H5Gclose(b);
  }
  group("/particles/grains/box/edges");
  group("/particles/grains/position");
  const hsize_t n = 3, t = 2;
  const double d[3] = {1.0, 1.2, 1.4}, m[3] = {1, 1, 1};
  dataset("/particles/grains/diameter", H5T_IEEE_F64LE, 1, &n, d, H5T_NATIVE_DOUBLE);
  dataset("/particles/grains/mass", H5T_IEEE_F64LE, 1, &n, m, H5T_NATIVE_DOUBLE);
  const hsize_t edims[3] = {t, 2, 2};
  const double edges[2][2][2] = {{{10, 0}, {2.5, 10}}, {{10, 0}, {2.6, 10}}};
  dataset("/particles/grains/box/edges/value", H5T_IEEE_F64LE, 3, edims, edges, H5T_NATIVE_DOUBLE);
  const hsize_t pdims[3] = {t, n, 2};
  const double pos[2][3][2] = {{{0, 0}, {1, 1}, {2, 2}}, {{0.1, 0}, {1.1, 1}, {2.1, 2}}};
  dataset("/particles/grains/position/value", H5T_IEEE_F64LE, 3, pdims, pos, H5T_NATIVE_DOUBLE);
  const long long steps[2] = {0, 5};
  const double times[2] = {0.0, 0.5};
  dataset("/particles/grains/position/step", H5T_STD_I64LE, 1, &t, steps, H5T_NATIVE_LLONG);
  dataset("/particles/grains/position/time", H5T_IEEE_F64LE, 1, &t, times, H5T_NATIVE_DOUBLE);
  H5Fclose(f);

  formats::TrajectoryReader r(p);
  CHECK(r.grains() == 3);
  CHECK(r.frames() == 2);
  CHECK(r.offset(1) == 2.6);
  CHECK(r.position(1)[0] == 0.1);
  CHECK_FALSE(r.has(formats::Element::contacts));
  CHECK_FALSE(r.parameter("time_step").has_value());
  CHECK_THROWS_WITH(r.require_parameter("time_step"), Catch::Contains("/parameters@time_step: missing run parameter"));
}
