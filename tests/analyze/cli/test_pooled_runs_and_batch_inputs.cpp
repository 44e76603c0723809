// Issue 19 D12, D13 and batch's forwarded options: what a command pools must be distinct runs of
// one state; batch tries its outputs and its forwarded options before any work and takes a
// directory of runs. Real simulated runs: the data samples (300 grains, data-samples/README.md).
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "refusal_check.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {

const std::string analyze = GRANCORR_ANALYZE_EXE;
const std::string samples = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/";
const std::string dilute = samples + "dilute_nu0.30_e0.9_mu0.h5", dense = samples + "dense_nu0.80_e0.5_mu0.h5";
// Cheap corr options (a few frames, direct sums on a short range): the tests are about the checks.
const std::string quick = " --method direct --frames 0:5 --lmax 3 --dl 0.1 --ntheta 2 -q";

}  // namespace

TEST_CASE("corr and forces refuse the same run twice and mixed states", "[cli][pool]") {
  test::TempDir dir;
  const auto link = dir.file("link.h5"), copy = dir.file("copy.h5"), res = dir.file("r.h5");
  fs::create_symlink(dilute, link);
  fs::copy_file(dilute, copy);
  // bc56c4a: every case exits 0 (the frames pooled twice, or two states pooled without a word).
  for (const test::Refusal& c :
       {test::Refusal{"corr " + dilute + " " + dilute + quick, "the same file"},
        test::Refusal{"corr " + dilute + " " + link + quick, "the same file"},
        test::Refusal{"corr " + dilute + " " + copy + quick, "the same run"},
        test::Refusal{"corr " + dilute + " " + dense + quick, "--allow-mixed-states"},
        test::Refusal{"forces " + dilute + " " + dilute, "the same file"},
        test::Refusal{"forces " + dilute + " " + dense + " --frames 0:5", "--allow-mixed-states"}}) {
    test::check_refused(analyze + " " + c.args + " -o " + res, c.says);
    CHECK(!fs::exists(res));
  }
  // The mixed-state message names what differs; --allow-mixed-states pools them.
  auto r = test::run_command(analyze + " corr " + dilute + " " + dense + quick);
  CHECK(r.output.find("packing_fraction 0.3 and 0.8") != std::string::npos);
  r = test::run_command(analyze + " corr " + dilute + " " + dense + quick + " --allow-mixed-states -o " + res);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(res));
}

TEST_CASE("batch: outputs and forwarded options checked before any work", "[cli][batch]") {
  test::TempDir dir;
  const auto res = dir.file("res"), table = dir.file("t.h5");
  // bc56c4a: -o /proc/t.h5 ran every analysis and then failed; --corr-args "--method foo" failed
  // every run (exit 1) after the pre-check passed.
  // The messages: "--method: foo not in {...}", "--dl: must be > 0", CLI11's own for a second --xi-el.
  const std::vector<test::Refusal> cases = {
      {"-o /proc/t.h5", "cannot write /proc/t.h5"},
      {"--corr-args '--method foo'", "foo not in"},
      {"--corr-args '--dl 0'", "must be > 0"},
      {"--xi-args '--estimators nope'", "nope"},
      {"--corr-args '" + dense + "'", "names a file"},
      {"--xi-args '-o " + dir.file("x.h5") + "'", "which the command running this step sets itself"},
      {"--xi-args '--xi-el 2'", "--xi-el: At Most 1"},
      {"--forces-args '--help'", "asks for help"}};
  for (const test::Refusal& c : cases) {
    const bool own_output = c.args.rfind("-o ", 0) == 0;
    test::check_refused(analyze + " batch " + dilute + " --results-dir " + res + " -q " +
                            (own_output ? "" : "-o " + table + " ") + c.args,
                        c.says);
    CHECK(!fs::exists(res));  // nothing created, not even the results directory
    CHECK(!fs::exists(table));
  }
}

TEST_CASE("xi on a trajectory: --corr-args may not add a run or an output", "[cli][xi]") {
  test::TempDir dir;
  const auto res = dir.file("r.h5");
  // bc56c4a: --corr-args naming a second run pooled it into the corr step (exit 0); a second -o
  // was already refused (CLI11: "At Most 1").
  for (const std::string& extra : {" " + dense, " -o " + dir.file("other.h5")}) {
    test::check_refused(analyze + " xi " + dilute + " -o " + res + " --corr-args '" + quick + extra + "'",
                        "--corr-args");
    CHECK(!fs::exists(res));
    CHECK(!fs::exists(dir.file("other.h5")));
  }
}

TEST_CASE("batch DIR: the directory's trajectories, its results files skipped; twice", "[cli][batch]") {
  test::TempDir dir;
  const auto runs = dir.file("runs"), empty = dir.file("empty"), res = dir.file("res");
  fs::create_directory(runs);
  fs::create_directory(empty);
  fs::copy_file(dilute, runs + "/a.h5");
  fs::copy_file(dense, runs + "/b.h5");
  // bc56c4a: "runs: no such file" and an empty --results-dir left behind.
  test::check_refused(analyze + " batch " + empty + " --results-dir " + res + " -o " + dir.file("t.h5"),
                      "without trajectories");
  CHECK(!fs::exists(res));
  const std::string cmd =
      analyze + " batch " + runs + " --analyses corr --corr-args '" + quick + "' -o " + dir.file("t.h5");
  auto r = test::run_command(cmd);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("2 runs: 2 computed") != std::string::npos);
  CHECK(fs::exists(runs + "/a.results.h5"));
  CHECK(fs::exists(runs + "/b.results.h5"));
  // Again: the results files now in the directory are skipped with a note, not failed runs.
  r = test::run_command(cmd);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("2 runs: 0 computed, 2 up to date") != std::string::npos);
  CHECK(r.output.find("a.results.h5: skipped (a results file, not a trajectory)") != std::string::npos);
}
