// corr --time-average on a real sheared run (data-samples: dilute, ν = 0.3, e = 0.9): the stored
// attribute and provenance, the identities that tie each definition to the stored per-frame
// sums, the block weights, what xi reports, and the option check.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;

namespace {
const std::string exe = GRANCORR_ANALYZE_EXE;
const std::string sample = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dilute_nu0.30_e0.9_mu0.h5";

formats::CorrResults corr_of(const test::TempDir& dir, const std::string& name, const std::string& options) {
  const auto out = dir.file(name);
  const auto r =
      test::run_command(exe + " corr " + sample + " --method direct --threads 1 -q " + options + " -o " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return formats::read_corr(formats::ResultsReader(out));
}

double annulus(const formats::CorrResults& c, std::size_t il) {
  return std::numbers::pi * (c.l_edges[il + 1] * c.l_edges[il + 1] - c.l_edges[il] * c.l_edges[il]);
}
}  // namespace

TEST_CASE("corr --time-average on a real dilute run: both definitions from the stored sums", "[corr][time-average]") {
  test::TempDir dir;
  const auto f = corr_of(dir, "frame.h5", "");
  const auto p = corr_of(dir, "pooled.h5", "--time-average pooled");
  CHECK(f.time_average == "per-frame");  // the default
  CHECK(p.time_average == "pooled");
  CHECK(formats::ResultsReader(dir.file("pooled.h5"))
            .provenance(formats::ResultsGroup::corr)
            .options_json.find("\"time_average\":\"pooled\"") != std::string::npos);
  REQUIRE(f.frames == p.frames);
  REQUIRE(f.frames > 50);  // 71 of the 200 frames hold a contact
  // Pooled C is the mean pair sum over the mean Σ F·F per frame and the annulus area: both are
  // stored per frame (pair_sum, mean_norm), so this is an identity (1e-12: rounding of the sums).
  // Per-frame C is the mean of the frames' C_t: Σ_ℓ C dℓ = mean over frames of frames/I0.
  double I0 = 0, I0_mean = 0, N = 0;
  for (double v : f.frame_I0) I0_mean += v / static_cast<double>(f.frame_I0.size());
  for (double v : f.frame_norm) N += v;
  for (std::size_t il = 0; il < p.C.value.size(); ++il) {
    INFO("bin " << il);
    CHECK(p.C.value[il] == Approx(p.pair_sum.value[il] / (annulus(p, il) * p.mean_norm)).epsilon(1e-12).margin(1e-300));
    I0 += f.C.value[il] * f.dl;
  }
  CHECK(I0 == Approx(I0_mean).epsilon(1e-10));
  // The pair counts and sums do not depend on the time average; C does: in this dilute run the
  // frames' Σ F·F spread over decades, so the two curves differ in the contact shell (ℓ < 2.3,
  // σ = 1.4) far beyond rounding (1e-12). With 71 frames the difference is ~2 block errors only;
  // its significance is measured on longer runs (docs/measurements/xi-elastic.md).
  CHECK(p.pair_sum.value == f.pair_sum.value);
  double worst = 0.0;
  for (std::size_t il = 0; il < p.C.value.size(); ++il) {
    if (p.l_centers[il] > 2.3) break;
    if (f.C.value[il] != 0.0) worst = std::max(worst, std::abs(p.C.value[il] / f.C.value[il] - 1.0));
  }
  CHECK(worst > 0.05);
  // Block weights: the frames for per-frame, Σ F·F of the block for pooled (summing to all frames').
  REQUIRE(f.blocks);
  REQUIRE(p.blocks);
  CHECK(f.blocks->weight == f.blocks->frames);
  double W = 0;
  for (double w : p.blocks->weight) W += w;
  CHECK(W == Approx(N).epsilon(1e-12));
  // xi names the time average of its input, and warns when ξ_el comes from the other one.
  const auto x = test::run_command(exe + " xi " + dir.file("pooled.h5") + " --xi-el " + dir.file("frame.h5"));
  INFO(x.output);
  CHECK(x.exit_code == 0);
  CHECK(x.output.find("time average pooled") != std::string::npos);
  CHECK(x.output.find("xi_el should come from the same time average") != std::string::npos);
  const auto a = test::run_command(exe + " aniso " + dir.file("pooled.h5") + " --json");
  CHECK(a.output.find("time average pooled") != std::string::npos);
}

TEST_CASE("corr --time-average: a bad value is one line and exit 2, nothing written", "[corr][time-average][bad]") {
  test::TempDir dir;
  const auto out = dir.file("bad.h5");
  const auto r = test::run_command(exe + " corr " + sample + " --time-average mean -o " + out);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--time-average") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
  // batch forwards it through --corr-args, checked before any work.
  const auto b =
      test::run_command(exe + " batch " + sample + " --corr-args \"--time-average mean\" -o " + dir.file("batch.h5"));
  CHECK(b.exit_code == 2);
  CHECK(b.output.find("--time-average") != std::string::npos);
}
