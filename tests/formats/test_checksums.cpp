// Fletcher32 checksums: every chunked dataset written carries one, a flipped byte in a chunk fails
// the read with one line naming the file, the dataset and the frame, and files written without the
// filter (foreign writers) are read as before.
#include <hdf5.h>
#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "common/temp_dir.hpp"
#include "formats/random_run.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {
constexpr int n_grains = 12;
constexpr int n_frames = 6;

std::string write_run(const test::TempDir& dir, const std::string& name, int compression = 0) {
  const auto path = dir.file(name);
  formats::WriterOptions opt;
  opt.compression = compression;
  formats::TrajectoryWriter w(path, test::random_run(n_grains), opt);
  for (int t = 0; t < n_frames; ++t) w.append(test::random_frame(n_grains, t));
  w.close();
  return path;
}

struct Layout {
  std::string name;
  bool chunked = false;
  bool fletcher32 = false;
};

// Every dataset of a file with its storage layout and whether Fletcher32 is in its pipeline.
std::vector<Layout> layouts(const std::string& path) {
  std::vector<Layout> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  H5Ovisit2(
      f, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t loc, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        if (info->type != H5O_TYPE_DATASET) return 0;
        const hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
        const hid_t dcpl = H5Dget_create_plist(d);
        Layout l{name, H5Pget_layout(dcpl) == H5D_CHUNKED, false};
        for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
          unsigned flags = 0;
          size_t nelem = 0;
          if (H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &nelem, nullptr, 0, nullptr, nullptr) ==
              H5Z_FILTER_FLETCHER32)
            l.fletcher32 = true;
        }
        H5Pclose(dcpl);
        H5Dclose(d);
        static_cast<std::vector<Layout>*>(data)->push_back(l);
        return 0;
      },
      &out, H5O_INFO_BASIC);
  H5Fclose(f);
  return out;
}

// The file offset of the stored chunk holding row `row` of a chunked dataset (HDF5 >= 1.10.5).
std::pair<haddr_t, hsize_t> chunk_at(const std::string& path, const std::string& dataset, hsize_t row) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<hsize_t> coord(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)), 0);
  const hid_t dcpl = H5Dget_create_plist(d);
  std::vector<hsize_t> chunk(coord.size());
  H5Pget_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
  coord[0] = row - row % chunk[0];
  unsigned mask = 0;
  haddr_t addr = HADDR_UNDEF;
  hsize_t size = 0;
  const herr_t st = H5Dget_chunk_info_by_coord(d, coord.data(), &mask, &addr, &size);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  REQUIRE(st >= 0);
  REQUIRE(addr != HADDR_UNDEF);
  return {addr, size};
}

void flip_byte(const std::string& path, std::uint64_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  REQUIRE(f);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(&c, 1);
  REQUIRE(f.good());
}

// The message of the FormatError that fn throws ("" when it throws none).
template <class F>
std::string error_of(F&& fn) {
  try {
    fn();
  } catch (const formats::FormatError& e) {
    return e.what();
  }
  return "";
}

// A results file whose group /corr holds the dataset /corr/C; `more` writes further datasets.
template <class More>
void write_corr(const std::string& path, const std::vector<double>& C, const std::vector<std::uint64_t>& shape,
                More&& more) {
  formats::ResultsWriter w(path, formats::ResultsWriter::Mode::create);
  w.begin_group("corr", formats::Provenance{"corr", "", "", {}});
  w.write("/corr/C", C, shape);
  more(w);
  w.commit();
}
void write_corr(const std::string& path, const std::vector<double>& C) {
  write_corr(path, C, {C.size()}, [](formats::ResultsWriter&) {});
}

bool has_repack() { return std::system("command -v h5repack > /dev/null 2>&1") == 0; }
}  // namespace

TEST_CASE("checksums: every chunked dataset of a trajectory and of a results file has Fletcher32",
          "[formats][checksum]") {
  test::TempDir dir;
  for (int gzip : {0, 4}) {
    const auto run = write_run(dir, "run" + std::to_string(gzip) + ".h5", gzip);
    const auto all = layouts(run);
    REQUIRE(all.size() > 10);
    for (const auto& l : all) {
      INFO(run << ": " << l.name);
      CHECK(l.chunked);  // every numeric dataset is chunked, so that it can be checksummed
      CHECK(l.fletcher32);
    }
  }
  const auto res = dir.file("res.h5");
  write_corr(res, std::vector<double>(300, 0.5), {100, 3}, [](formats::ResultsWriter& w) {
    w.write("/corr/count", std::vector<std::int64_t>(100, 7), {100});
    w.write_strings("/corr/names", {"a", "b"});
  });
  // The empty provenance datasets (no inputs here) have no chunk; the rest, strings included, are checked.
  int checked = 0;
  for (const auto& l : layouts(res)) {
    if (l.name != "corr/C" && l.name != "corr/count" && l.name != "corr/names") continue;
    INFO(l.name);
    CHECK(l.fletcher32);
    ++checked;
  }
  CHECK(checked == 3);
}

TEST_CASE("checksums: a flipped byte in a chunk fails the read, naming file, dataset and frame",
          "[formats][checksum]") {
  test::TempDir dir;
  for (int gzip : {0, 4}) {
    const auto run = write_run(dir, "run" + std::to_string(gzip) + ".h5", gzip);
    const std::string position = "/particles/grains/position/value";
    const auto [addr, size] = chunk_at(run, position, 3);  // one frame per chunk
    flip_byte(run, addr + size / 2);
    formats::TrajectoryReader r(run);
    REQUIRE(r.frames() == n_frames);
    CHECK_NOTHROW(r.position(2));
    CHECK_NOTHROW(r.position(4));
    const auto e = error_of([&] { (void)r.position(3); });
    INFO("gzip " << gzip << ": " << e);
    CHECK(e.find(run + ": " + position + ": checksum mismatch") == 0);
    CHECK(e.find("(frame 3)") != std::string::npos);
    CHECK(e.find('\n') == std::string::npos);
    // A range read over the bad frame names it too.
    const auto e2 = error_of([&] { (void)r.positions(1, 4); });
    CHECK(e2.find("(frame 3)") != std::string::npos);
  }
  // A contacts table: its rows are contacts, the message names the frame they belong to.
  {
    const auto run = write_run(dir, "contacts.h5");
    const std::string fn = "/contacts/force_normal";
    const auto [addr, size] = chunk_at(run, fn, 0);
    flip_byte(run, addr + 2);
    formats::TrajectoryReader r(run);
    const auto e = error_of([&] { (void)r.contacts(0, false); });
    INFO(e);
    CHECK(e.find(run + ": " + fn + ": checksum mismatch") == 0);
    CHECK(e.find("(frame 0, rows ") != std::string::npos);
  }
  // The step series, read whole when the file is opened: the message names the frames of the chunk.
  {
    const auto run = write_run(dir, "step.h5");
    const std::string step = "/particles/grains/position/step";
    const auto [addr, size] = chunk_at(run, step, 0);
    flip_byte(run, addr + 8);
    const auto e = error_of([&] { formats::TrajectoryReader r(run); });
    INFO(e);
    CHECK(e.find(run + ": " + step + ": checksum mismatch") == 0);
    CHECK(e.find("(frames 0 to " + std::to_string(n_frames - 1) + ")") != std::string::npos);
  }
}

TEST_CASE("checksums: a bad chunk read from another thread prints nothing (HDF5's printing is per thread)",
          "[formats][checksum]") {
  test::TempDir dir;
  const auto run = write_run(dir, "run.h5");
  const std::string position = "/particles/grains/position/value";
  const auto [addr, size] = chunk_at(run, position, 2);
  flip_byte(run, addr + size / 2);
  formats::TrajectoryReader r(run);
  // The thread-safe HDF5 of Debian keeps automatic error printing per thread: a reader thread
  // that never switched it off printed HDF5's whole error stack to stderr before our one line.
  // stderr goes to a file while the worker reads.
  const auto captured = dir.file("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int sink = ::open(captured.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  REQUIRE(saved >= 0);
  REQUIRE(sink >= 0);
  ::dup2(sink, 2);
  std::string e;
  std::thread worker([&] { e = error_of([&] { (void)r.position(2); }); });
  worker.join();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  ::close(sink);
  CHECK(e.find("checksum mismatch") != std::string::npos);
  std::ifstream in(captured);
  const std::string printed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(printed.empty());
}

TEST_CASE("checksums: a flipped byte in a results dataset fails its read with one line", "[formats][checksum]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5");
  write_corr(res, std::vector<double>(64, 0.25));
  const auto [addr, size] = chunk_at(res, "/corr/C", 0);
  flip_byte(res, addr + 5);
  formats::ResultsReader r(res);
  const auto e = error_of([&] { (void)r.read("/corr/C"); });
  INFO(e);
  CHECK(e.find(res + ": /corr/C: ") == 0);
  CHECK(e.find("checksum mismatch: the stored data are corrupted") != std::string::npos);
  CHECK(e.find('\n') == std::string::npos);
}

// Strings were variable-length: they lived in HDF5's global heap, whose references 1.10 follows
// unchecked (a flipped heap ID crashed H5HG_read), and a flipped character was read silently. Now
// they are fixed-length, chunked and checksummed: a flip in one is one line.
TEST_CASE("checksums: a flipped byte in a string dataset fails its read with one line", "[formats][checksum]") {
  test::TempDir dir;
  const auto res = dir.file("res.h5");
  const std::vector<std::string> names{"integral_ratio", "a-much-longer-name-for-the-second-string"};
  write_corr(res, std::vector<double>(8, 0.25), {8},
             [&](formats::ResultsWriter& w) { w.write_strings("/corr/names", names); });
  {
    formats::ResultsReader r(res);
    REQUIRE(r.read_strings("/corr/names") == names);  // fixed-length strings read back whole
  }
  const auto [addr, size] = chunk_at(res, "/corr/names", 0);
  flip_byte(res, addr + 3);
  formats::ResultsReader r(res);
  const auto e = error_of([&] { (void)r.read_strings("/corr/names"); });
  INFO(e);
  CHECK(e.find(res + ": /corr/names: ") == 0);
  CHECK(e.find("checksum mismatch: the stored data are corrupted") != std::string::npos);
  CHECK(e.find('\n') == std::string::npos);
}

TEST_CASE("checksums: files without the filter (foreign writers) are read as before", "[formats][checksum]") {
  if (!has_repack()) {
    WARN("h5repack not installed (Debian package hdf5-tools): check skipped");
    return;
  }
  test::TempDir dir;
  const auto run = write_run(dir, "run.h5");
  const auto plain = dir.file("plain.h5");
  // h5repack -f NONE rewrites every dataset without filters, as a writer of its own would.
  REQUIRE(std::system(("h5repack -f NONE " + run + " " + plain + " > /dev/null 2>&1").c_str()) == 0);
  for (const auto& l : layouts(plain)) {
    INFO(l.name);
    CHECK_FALSE(l.fletcher32);
  }
  formats::TrajectoryReader a(run), b(plain);
  REQUIRE(b.frames() == a.frames());
  CHECK(b.diameter() == a.diameter());
  for (int t = 0; t < n_frames; ++t) {
    CHECK(b.position(t) == a.position(t));
    CHECK(b.contacts(t, true).force_normal == a.contacts(t, true).force_normal);
  }
  // A results file the same way.
  const auto res = dir.file("res.h5"), res_plain = dir.file("res_plain.h5");
  write_corr(res, {1.0, 2.0, 3.0});
  REQUIRE(std::system(("h5repack -f NONE " + res + " " + res_plain + " > /dev/null 2>&1").c_str()) == 0);
  formats::ResultsReader r(res_plain);
  CHECK(r.read("/corr/C").data == std::vector<double>{1.0, 2.0, 3.0});
}
