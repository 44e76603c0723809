// The sweep manifest sweep.json: round trip with exact values and atomic write, bad input named,
// and a manifest as grancorr-sim sweep wrote it before formats/ owned the format, read and written
// back byte for byte.
#include "grancorr/formats/sweep_manifest.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "common/temp_dir.hpp"
#include "grancorr/formats/error.hpp"

using namespace grancorr;
using formats::SweepRunStatus;

namespace {

// DIR/sweep.json of `grancorr-sim sweep --nu 0.3,0.5 --e 0.5 --mu 0 --out oldsweep -N 60 --frames 2
// --record-every 2 --warmup-strain 0.01 -j 1 -q`, by grancorr 0.1.0 at revision bc56c4a.
const char* const written_by_sim = R"({
  "provenance": {
    "command_line": "/work/base/build/release/sim/grancorr-sim sweep --nu 0.3,0.5 --e 0.5 --mu 0 --out oldsweep -N 60 --frames 2 --record-every 2 --warmup-strain 0.01 -j 1 -q",
    "grancorr_revision": "bc56c4ab418c",
    "grancorr_version": "0.1.0",
    "run_options": "--grains 60 --warmup-strain 0.01 --record-every 2 --frames 2 --compression 0 --elements all --author grancorr user --checkpoint-every 0",
    "written": "2026-12-21T13:17:28Z"
  },
  "runs": [
    {
      "e": 0.5,
      "mu": 0.0,
      "nu": 0.3,
      "path": "nu0.300_e0.50_mu0.00.h5",
      "status": "done"
    },
    {
      "e": 0.5,
      "mu": 0.0,
      "nu": 0.5,
      "path": "nu0.500_e0.50_mu0.00.h5",
      "status": "done"
    }
  ]
}
)";

}  // namespace

TEST_CASE("sweep manifest: JSON round trip with exact values, atomic write", "[formats][sweep]") {
  test::TempDir dir;
  formats::SweepManifest m;
  m.runs.push_back({"nu0.800_e0.50_mu0.00.h5", {0.8, 0.5, 0.0}, SweepRunStatus::done, ""});
  m.runs.push_back({"nu0.8000000000000002_e0.10_mu0.30.h5",
                    {0.8000000000000002, 0.1, 0.3},
                    SweepRunStatus::failed,
                    "exit code 1: something"});
  m.runs.push_back({"nu0.700_e0.90_mu0.00.h5", {0.7, 0.9, 0.0}, SweepRunStatus::pending, ""});
  m.provenance = {{"command_line", std::string("grancorr-sim sweep ...")}, {"n", std::int64_t{3}}, {"x", 0.25}};
  const std::string path = dir.file("sweep.json");
  formats::write_sweep_manifest(path, m);
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  const formats::SweepManifest b = formats::read_sweep_manifest(path);
  CHECK(b == m);
  // The keys that grancorr-analyze batch reads; no "message" for a run without one.
  const std::string text = formats::sweep_manifest_to_json(m);
  CHECK_THAT(text, Catch::Contains("\"status\": \"failed\"") && Catch::Contains("\"nu\": 0.8,") &&
                       Catch::Contains("\"message\": \"exit code 1: something\""));
  CHECK(text.find("\"message\"") == text.rfind("\"message\""));
  for (const SweepRunStatus s : {SweepRunStatus::pending, SweepRunStatus::done, SweepRunStatus::failed})
    CHECK(formats::parse_sweep_status(formats::status_name(s)) == s);
}

TEST_CASE("sweep manifest: a manifest written by grancorr-sim before reads and writes back byte for byte",
          "[formats][sweep]") {
  const auto m = formats::sweep_manifest_from_json(written_by_sim, "sweep.json");
  REQUIRE(m.runs.size() == 2);
  CHECK(m.runs[0].path == "nu0.300_e0.50_mu0.00.h5");
  CHECK(m.runs[1].point == formats::SweepPoint{0.5, 0.5, 0.0});
  CHECK(m.runs[1].status == SweepRunStatus::done);
  CHECK(m.runs[1].message.empty());
  CHECK(std::get<std::string>(m.provenance.at("grancorr_revision")) == "bc56c4ab418c");
  CHECK(formats::sweep_manifest_to_json(m) == written_by_sim);
}

TEST_CASE("sweep manifest: bad input is one line naming the file and the entry", "[formats][sweep][bad]") {
  test::TempDir dir;
  auto error = [](const std::string& text) {
    try {
      (void)formats::sweep_manifest_from_json(text, "x.json");
    } catch (const formats::FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error("{\"runs\": 3}") == "x.json: no \"runs\" array (not the sweep.json of grancorr-sim sweep)");
  CHECK_THAT(error("{"), Catch::StartsWith("x.json: not valid JSON"));
  CHECK(error(R"({"runs": [{"path": "a.h5", "nu": 0.8, "e": 0.5, "mu": 0, "status": "finished"}]})") ==
        "x.json: runs[0]: status 'finished': not one of pending, done, failed");
  CHECK(error(R"({"runs": [{"path": "a.h5", "nu": 0.8, "e": 0.5, "mu": 0, "status": "done"}, {"path": "b.h5"}]})") ==
        "x.json: runs[1]: no \"nu\" number");
  CHECK(error(R"({"runs": [{"nu": 0.8}]})") == "x.json: runs[0]: no \"path\" string");
  CHECK(error(R"({"runs": [7]})") == "x.json: runs[0]: not an object");
  CHECK_THROWS_WITH(formats::read_sweep_manifest(dir.file("absent.json")), Catch::Contains("absent.json"));
}
