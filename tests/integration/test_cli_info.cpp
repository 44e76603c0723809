// grancorr-analyze info end to end: text and JSON summaries; bad input gives one line and exit 2.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "formats/random_run.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"

using namespace grancorr;

namespace {
std::string sample(const test::TempDir& dir) {
  const auto p = dir.file("s.h5");
  test::write_random_run(p, 30, 6);
  return p;
}
const std::string exe = GRANCORR_ANALYZE_EXE;
}  // namespace

TEST_CASE("info prints the summary of a trajectory", "[cli][info]") {
  test::TempDir dir;
  const auto p = sample(dir);
  const auto r = test::run_command(exe + " info " + p);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("grains       30") != std::string::npos);
  CHECK(r.output.find("frames       6") != std::string::npos);
  CHECK(r.output.find("/particles/grains/position/value") != std::string::npos);
  CHECK(r.output.find("friction") != std::string::npos);
}

TEST_CASE("info --json gives the same facts as JSON", "[cli][info]") {
  test::TempDir dir;
  const auto p = sample(dir);
  const auto r = test::run_command(exe + " info --json " + p + " " + p);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output);
  REQUIRE(j.size() == 2);
  CHECK(j[0]["grains"] == 30);
  CHECK(j[0]["frames"] == 6);
  CHECK(j[0]["step_range"][1] == 53);
  // strain = shear_rate × (t_last − t_first) = 1 × (0.053 − 0.003)
  CHECK(j[0]["strain_covered"].get<double>() == Approx(0.05));
  std::int64_t total = 0;
  for (int t = 0; t < 6; ++t) total += (t % 5) * 3 + 1;
  CHECK(j[0]["contacts"]["total"] == total);
}

TEST_CASE("info: bad input gives one line naming the file and exit code 2", "[cli][info][bad]") {
  test::TempDir dir;
  const auto good = sample(dir);
  const auto text = dir.file("t.h5");
  std::ofstream(text) << "not hdf5";
  for (const auto& [args, expect] :
       std::vector<std::pair<std::string, std::string>>{{dir.file("missing.h5"), "no such file"},
                                                        {text, "not an HDF5 file"},
                                                        {good + " " + text, "not an HDF5 file"},
                                                        {"--bogus " + good, "--bogus"}}) {
    const auto r = test::run_command(exe + " info " + args);
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(expect) != std::string::npos);
    // One line of error and no partial summary of the good file before it.
    CHECK(r.output.find("grains ") == std::string::npos);
  }
  const auto r = test::run_command(exe);  // no subcommand
  CHECK(r.exit_code == 2);
}
