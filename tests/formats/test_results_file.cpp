// Results files: provenance recorded, atomic commit, other analyses' groups kept on update.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "common/temp_dir.hpp"
#include "grancorr/formats/error.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/version.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {
formats::Provenance prov(const std::string& analysis, const std::string& input) {
  formats::Provenance p;
  p.analysis = analysis;
  p.command_line = "grancorr-analyze " + analysis + " in.h5";
  p.options_json = R"({"dl":0.05})";
  p.inputs.push_back(formats::InputIdentity::of(input));
  return p;
}

// A stand-in input file (its identity is all the provenance needs).
std::string stand_in_input(const test::TempDir& dir) {
  const auto input = dir.file("in.h5");
  std::ofstream(input) << "x";
  return input;
}

// Writes the group `group` with the one 1-D dataset `dataset` into `out` and commits.
void write_group(const std::string& out, formats::ResultsWriter::Mode mode, const std::string& group,
                 const std::string& input, const std::string& dataset, const std::vector<double>& values) {
  formats::ResultsWriter w(out, mode);
  w.begin_group(group, prov(group, input));
  w.write(dataset, values, {values.size()});
  w.commit();
}
}  // namespace

TEST_CASE("results: datasets, attributes and provenance round trip", "[formats][results]") {
  test::TempDir dir;
  const auto input = dir.file("in.h5");
  std::ofstream(input) << "stand-in input";
  const auto out = dir.file("res.h5");
  {
    formats::ResultsWriter w(out, formats::ResultsWriter::Mode::create);
    w.begin_group("corr", prov("corr", input));
    w.write("/corr/C", std::vector<double>{1, 2, 3, 4, 5, 6}, {2, 3});
    w.write("/corr/counts", std::vector<std::int64_t>{7, 8}, {2});
    w.write_strings("/corr/names", {"a", "bb"});
    w.attribute("/corr", "dl", 0.05);
    w.attribute("/corr", "method", std::string("direct"));
    CHECK_FALSE(fs::exists(out));  // nothing at the target before commit
    w.commit();
  }
  formats::ResultsReader r(out);
  const auto c = r.read("/corr/C");
  CHECK(c.shape == std::vector<std::uint64_t>{2, 3});
  CHECK(c.data == std::vector<double>{1, 2, 3, 4, 5, 6});
  CHECK(r.read("/corr/counts").data == std::vector<double>{7, 8});
  CHECK(r.read_strings("/corr/names") == std::vector<std::string>{"a", "bb"});
  CHECK(std::get<double>(r.attribute("/corr", "dl")) == 0.05);
  CHECK(std::get<std::string>(r.attribute("/corr", "method")) == "direct");
  const auto p = r.provenance("corr");
  CHECK(p.analysis == "corr");
  CHECK(p.options_json == R"({"dl":0.05})");
  REQUIRE(p.inputs.size() == 1);
  CHECK(p.inputs[0] == formats::InputIdentity::of(input));
  CHECK(std::get<std::string>(r.attribute("/corr/provenance", "grancorr_version")) == formats::version());
}

TEST_CASE("results: without commit the target is untouched and no temporary file remains", "[formats][results]") {
  test::TempDir dir;
  const auto input = stand_in_input(dir);
  const auto out = dir.file("res.h5");
  write_group(out, formats::ResultsWriter::Mode::create, "corr", input, "/corr/C", {1});
  const auto before = fs::file_size(out);
  {
    formats::ResultsWriter w(out, formats::ResultsWriter::Mode::update);
    w.begin_group("corr", prov("corr", input));
    w.write("/corr/C", std::vector<double>{9, 9, 9}, {3});
    // destroyed without commit: an error in the analysis
  }
  CHECK(fs::file_size(out) == before);
  CHECK(formats::ResultsReader(out).read("/corr/C").data == std::vector<double>{1});
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  CHECK(files == 2);  // in.h5 and res.h5 only
  CHECK_THROWS_AS(formats::ResultsWriter(dir.file("no/such/dir/r.h5"), formats::ResultsWriter::Mode::create),
                  formats::FormatError);
}

TEST_CASE("results: temporary files of dead processes are removed on the next write, others kept",
          "[formats][results]") {
  test::TempDir dir;
  const auto input = stand_in_input(dir);
  const auto out = dir.file("res.h5");
  write_group(out, formats::ResultsWriter::Mode::create, "corr", input, "/corr/C", {1});
  // A pid that is certainly dead: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  REQUIRE(::waitpid(child, nullptr, 0) == child);
  const auto stale = out + ".tmp." + std::to_string(child);
  const auto live = out + ".tmp." + std::to_string(::getppid());         // a live process's work in progress
  const auto other = dir.file("other.h5.tmp." + std::to_string(child));  // another target's
  const auto odd = out + ".tmp.notapid";
  for (const auto& p : {stale, live, other, odd}) std::ofstream(p) << std::string(1000, 'x');
  write_group(out, formats::ResultsWriter::Mode::update, "xi", input, "/xi/x", {2});
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(live));
  CHECK(fs::exists(other));
  CHECK(fs::exists(odd));
  const formats::ResultsReader r(out);
  CHECK(r.read("/corr/C").data == std::vector<double>{1});
  CHECK(r.read("/xi/x").data == std::vector<double>{2});
}

TEST_CASE("results: update replaces its own group and keeps the others", "[formats][results]") {
  test::TempDir dir;
  const auto input = stand_in_input(dir);
  const auto out = dir.file("res.h5");
  for (const std::string g : {"corr", "forces"})
    write_group(out, formats::ResultsWriter::Mode::update, g, input, "/" + g + "/v", {1});
  write_group(out, formats::ResultsWriter::Mode::update, "corr", input, "/corr/v", {2});
  formats::ResultsReader r(out);
  CHECK(r.read("/corr/v").data == std::vector<double>{2});
  CHECK(r.read("/forces/v").data == std::vector<double>{1});
  CHECK(r.provenance("forces").analysis == "forces");
}

TEST_CASE("results: update keeps a group with many string attributes (dense attribute storage)", "[formats][results]") {
  // More than 8 attributes switch HDF5 to dense attribute storage; copying such a group with
  // variable-length string attributes crashed HDF5 1.10.8 in the update's H5Ocopy.
  test::TempDir dir;
  const auto input = stand_in_input(dir);
  const auto out = dir.file("res.h5");
  {
    formats::ResultsWriter w(out, formats::ResultsWriter::Mode::create);
    w.begin_group("corr", prov("corr", input));
    for (int k = 0; k < 25; ++k) w.attribute("/corr", "text_" + std::to_string(k), std::string(k + 1, 'a'));
    w.attribute("/corr", "empty", std::string());
    w.commit();
  }
  write_group(out, formats::ResultsWriter::Mode::update, "xi", input, "/xi/values", {1.0});
  formats::ResultsReader r(out);
  for (int k = 0; k < 25; ++k) {
    CHECK(std::get<std::string>(r.attribute("/corr", "text_" + std::to_string(k))) == std::string(k + 1, 'a'));
  }
  CHECK(std::get<std::string>(r.attribute("/corr", "empty")).empty());
  CHECK(r.provenance("corr").command_line == "grancorr-analyze corr in.h5");
  CHECK(r.read("/xi/values").data == std::vector<double>{1.0});
}
