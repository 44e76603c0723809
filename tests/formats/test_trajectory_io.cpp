// Round trips, layout (attributes, hard links), partial reads of the trajectory format.
#include <hdf5.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "formats/random_run.hpp"

using namespace grancorr;
using formats::Element;

namespace {

constexpr int N = 37;
constexpr int T = 12;

std::string write_run(const test::TempDir& dir, const std::string& name, formats::WriterOptions opt, int frames = T) {
  const auto path = dir.file(name);
  test::write_random_run(path, N, frames, opt);
  return path;
}

// Float32 storage rounds each value to the nearest float: relative error ≤ 2^-24.
void check_close(const std::vector<double>& got, const std::vector<double>& want, bool single) {
  REQUIRE(got.size() == want.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    if (single) {
      REQUIRE(got[k] == static_cast<double>(static_cast<float>(want[k])));
    } else {
      REQUIRE(got[k] == want[k]);  // bit-exact in float64
    }
  }
}

void check_frame(const formats::TrajectoryReader& r, int t, bool single, bool frictional) {
  const auto f = test::random_frame(N, t, 20.0, frictional);
  CHECK(r.steps()[static_cast<std::size_t>(t)] == f.step);
  CHECK(r.times()[static_cast<std::size_t>(t)] == f.time);
  CHECK(r.offset(t) == f.offset);
  check_close(r.position(t), f.position, single);
  check_close(r.velocity(t), f.velocity, single);
  check_close(r.force(t), f.force, single);
  if (frictional) check_close(r.angular_velocity(t), f.angular_velocity, single);
  const auto c = r.contacts(t, true);
  REQUIRE(c.size() == f.force_normal.size());
  CHECK(c.pair == f.pair);
  check_close(c.normal, f.normal, single);
  check_close(c.force_normal, f.force_normal, single);
  if (frictional) check_close(c.force_tangential, f.force_tangential, single);
  check_close(c.velocity_normal_pre, f.velocity_normal_pre, single);
  check_close(c.velocity_tangential_pre, f.velocity_tangential_pre, single);
  const auto st = r.stress(t, 1);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) CHECK(st[static_cast<std::size_t>(2 * a + b)] == f.stress[a][b]);
  CHECK(r.observable("temperature", t, 1)[0] == f.scalars[0]);
  CHECK(r.observable("contact_count", t, 1)[0] == static_cast<double>(f.force_normal.size()));
}

}  // namespace

TEST_CASE("float64 round trip is bit-exact for every element", "[formats][roundtrip]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  opt.frictional = true;
  const auto path = write_run(dir, "f64.h5", opt);
  formats::TrajectoryReader r(path);
  CHECK(r.grains() == N);
  CHECK(r.frames() == T);
  CHECK(r.Lx() == 20.0);
  CHECK(r.frictional());
  CHECK(r.diameter() == test::random_run(N).diameter);
  CHECK(r.mass() == test::random_run(N).mass);
  CHECK(r.require_parameter("friction") == 0.3);
  CHECK(std::get<std::string>(r.parameters().at("command_line")) == "test");
  CHECK(r.creator().rfind("grancorr", 0) == 0);
  std::int64_t total = 0;
  for (int t = 0; t < T; ++t) {
    check_frame(r, t, false, true);
    total += r.contact_count(t);
  }
  CHECK(total == r.total_contacts());
}

TEST_CASE("float32 + gzip round trip is within float rounding", "[formats][roundtrip]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  opt.frictional = true;
  opt.single_precision = true;
  opt.compression = 4;
  const auto path = write_run(dir, "f32.h5", opt);
  formats::TrajectoryReader r(path);
  for (int t = 0; t < T; ++t) check_frame(r, t, true, true);
  bool saw_f32 = false;
  for (const auto& e : r.elements()) {
    if (e.path == "/particles/grains/position/value") {
      CHECK(e.type == "float32");
      saw_f32 = true;
    }
  }
  CHECK(saw_f32);
}

TEST_CASE("partial reads return exactly the written slices", "[formats][partial]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  const auto path = write_run(dir, "p.h5", opt);
  formats::TrajectoryReader r(path);
  const auto block = r.positions(4, 3);
  REQUIRE(block.size() == 3u * 2 * N);
  for (int k = 0; k < 3; ++k) {
    const auto want = test::random_frame(N, 4 + k, 20.0, false).position;
    const std::vector<double> got(block.begin() + k * 2 * N, block.begin() + (k + 1) * 2 * N);
    CHECK(got == want);
  }
  CHECK(r.observable("kinetic_energy", 2, 5).size() == 5);
  CHECK_THROWS_WITH(r.position(T), Catch::Contains("frame 12 out of range"));
  CHECK_THROWS_WITH(r.positions(10, 3), Catch::Contains("outside the file's 12"));
}

TEST_CASE("skipped elements are absent; frictionless runs carry no rotation or tangential data",
          "[formats][elements]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  opt.frictional = false;
  opt.elements = formats::parse_elements("force,contacts");
  const auto path = write_run(dir, "skip.h5", opt);
  formats::TrajectoryReader r(path);
  CHECK_FALSE(r.has(Element::velocity));
  CHECK(r.has(Element::force));
  CHECK_FALSE(r.has(Element::angular_velocity));
  CHECK(r.has(Element::contacts));
  CHECK_FALSE(r.has(Element::contact_velocities));
  CHECK_FALSE(r.has(Element::observables));
  CHECK_FALSE(r.frictional());
  CHECK(r.contacts(3).force_tangential.empty());
  CHECK_THROWS_WITH(r.velocity(0), Catch::Contains("absent"));
  CHECK_THROWS_WITH(r.contacts(0, true), Catch::Contains("velocity_normal_pre: absent"));
  CHECK_THROWS_AS(formats::parse_elements("force,bogus"), std::invalid_argument);
}

namespace {
haddr_t object_address(hid_t file, const char* path) {
  H5O_info_t info;
  REQUIRE(H5Oget_info_by_name2(file, path, &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0);
  return info.addr;
}
std::vector<int> int_attr(hid_t file, const char* obj, const char* name) {
  const hid_t a = H5Aopen_by_name(file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(a >= 0);
  const hid_t s = H5Aget_space(a);
  std::vector<int> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  H5Aread(a, H5T_NATIVE_INT, v.data());
  H5Sclose(s);
  H5Aclose(a);
  return v;
}
}  // namespace

TEST_CASE("layout: H5MD attributes, modules, box, and step/time hard links", "[formats][layout]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  opt.frictional = true;
  const auto path = write_run(dir, "layout.h5", opt, 3);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  CHECK(int_attr(f, "/h5md", "version") == std::vector<int>{1, 1});
  CHECK(int_attr(f, "/h5md/modules/lees_edwards", "version") == std::vector<int>{1, 0});
  CHECK(int_attr(f, "/h5md/modules/contacts", "version") == std::vector<int>{1, 0});
  CHECK(int_attr(f, "/particles/grains/box", "dimension") == std::vector<int>{2});
  CHECK(int_attr(f, "/particles/grains/lees_edwards/offset", "direction") == std::vector<int>{0});
  CHECK(int_attr(f, "/particles/grains/lees_edwards/offset", "normal") == std::vector<int>{1});
  {
    const hid_t a = H5Aopen_by_name(f, "/particles/grains/box", "boundary", H5P_DEFAULT, H5P_DEFAULT);
    const hid_t t = H5Aget_type(a);
    const std::size_t len = H5Tget_size(t);
    std::vector<char> buf(2 * len);
    H5Aread(a, t, buf.data());
    CHECK(std::string(buf.data()) == "periodic");
    CHECK(std::string(buf.data() + len) == "periodic");
    H5Tclose(t);
    H5Aclose(a);
  }
  for (const char* what : {"step", "time"}) {
    const std::string src = std::string("/particles/grains/position/") + what;
    const haddr_t addr = object_address(f, src.c_str());
    for (const char* g : {"/particles/grains/box/edges", "/particles/grains/velocity", "/particles/grains/force",
                          "/particles/grains/angular_velocity", "/particles/grains/lees_edwards/offset", "/contacts",
                          "/observables/stress", "/observables/temperature"}) {
      const std::string p = std::string(g) + "/" + what;
      INFO(p);
      CHECK(object_address(f, p.c_str()) == addr);  // one object: a hard link, not a copy
    }
  }
  // Box edges rows (Lx, 0) and (Δ, Ly).
  {
    const hid_t d = H5Dopen2(f, "/particles/grains/box/edges/value", H5P_DEFAULT);
    double e[3][2][2];
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e);
    for (int t = 0; t < 3; ++t) {
      CHECK(e[t][0][0] == 20.0);
      CHECK(e[t][0][1] == 0.0);
      CHECK(e[t][1][0] == test::random_frame(N, t).offset);
      CHECK(e[t][1][1] == 20.0);
    }
    H5Dclose(d);
  }
  // Per-frame data are chunked one frame per chunk.
  {
    const hid_t d = H5Dopen2(f, "/particles/grains/position/value", H5P_DEFAULT);
    const hid_t p = H5Dget_create_plist(d);
    hsize_t chunk[3];
    REQUIRE(H5Pget_chunk(p, 3, chunk) == 3);
    CHECK(chunk[0] == 1);
    CHECK(chunk[1] == static_cast<hsize_t>(N));
    CHECK(chunk[2] == 2);
    H5Pclose(p);
    H5Dclose(d);
  }
  H5Fclose(f);
}

TEST_CASE("writer rejects frames of the wrong size and non-increasing steps", "[formats][writer]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  formats::TrajectoryWriter w(dir.file("w.h5"), test::random_run(N), opt);
  auto f = test::random_frame(N, 0, 20.0, false);
  w.append(f);
  CHECK_THROWS_WITH(w.append(f), Catch::Contains("steps must increase"));
  auto g = test::random_frame(N, 1, 20.0, false);
  g.position.pop_back();
  CHECK_THROWS_WITH(w.append(g), Catch::Contains("position/value"));
  auto h = test::random_frame(N, 2, 20.0, false);
  h.offset = 20.0;
  CHECK_THROWS_WITH(w.append(h), Catch::Contains("outside [0, Lx)"));
}

TEST_CASE("resume keeps the first frames and appends after them", "[formats][resume]") {
  test::TempDir dir;
  formats::WriterOptions opt;
  opt.frictional = true;
  const auto path = write_run(dir, "r.h5", opt, 8);
  {
    formats::TrajectoryWriter w(path, opt, 5);
    for (int t = 5; t < T; ++t) w.append(test::random_frame(N, t, 20.0, true));
  }
  formats::TrajectoryReader r(path);
  REQUIRE(r.frames() == T);
  for (int t = 0; t < T; ++t) check_frame(r, t, false, true);
}
