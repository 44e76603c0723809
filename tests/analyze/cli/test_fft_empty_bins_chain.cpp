// Issue 19, the fft chain: corr --method fft stores the bins that no grid lag reaches as empty
// (pair_count 0, C NaN: formats/FORMAT.md) and xi, aniso, plot and batch skip them. A real
// simulated run: the dense data sample (300 grains, ν = 0.8).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {
const std::string analyze = GRANCORR_ANALYZE_EXE;
const std::string dense = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dense_nu0.80_e0.5_mu0.h5";

double integral_ratio_xi(const std::string& json_text) {
  const auto j = nlohmann::json::parse(json_text.substr(json_text.find('{')));
  for (const auto& row : j["estimators"])
    if (row["estimator"] == "integral_ratio" && row["xi"].is_number()) return row["xi"].get<double>();
  return std::nan("");
}
}  // namespace

TEST_CASE("fft -> xi -> aniso -> plot, and batch --corr-args --method fft: empty bins skipped", "[cli][fft][chain]") {
  test::TempDir dir;
  const auto fft = dir.file("fft.h5"), direct = dir.file("direct.h5");
  // Grid 256 on the ~19-length box: spacing 0.075 > dl = 0.07 (σ/20), so bins without any lag
  // exist below and between the grid's lags.
  const std::string common = " --frames 0:40 --lmax 6 --ntheta 4 -q";
  auto r = test::run_command(analyze + " corr " + dense + common + " --method fft --grid 256 -o " + fft);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  {
    const formats::CorrResults c = formats::read_corr(formats::ResultsReader(fft));
    std::size_t empty = 0;
    for (std::size_t k = 0; k < c.C.value.size(); ++k) {
      CHECK(std::isfinite(c.pair_count.value[k]));  // bc56c4a: NaN
      if (c.pair_count.value[k] == 0.0 && std::isnan(c.C.value[k])) ++empty;
    }
    INFO(empty << " empty bins of " << c.C.value.size());
    CHECK(empty > 0);                          // the case under test occurs
    CHECK(empty < c.C.value.size() / 2);       // and most bins are measured
    CHECK(c.pair_count.value.front() == 0.0);  // ℓ < dl: below the grid spacing
    CHECK(std::isnan(c.C.value.front()));
  }
  // bc56c4a: exit 2 "/corr/C: bin 0 has a non-finite centre or value" (xi), the same for aniso.
  r = test::run_command(analyze + " xi " + fft + " --estimators ratio --bootstrap 50 --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const double xi_fft = integral_ratio_xi(r.output);
  r = test::run_command(analyze + " corr " + dense + common + " --method direct -o " + direct);
  REQUIRE(r.exit_code == 0);
  r = test::run_command(analyze + " xi " + direct + " --estimators ratio --bootstrap 50 --json");
  REQUIRE(r.exit_code == 0);
  const double xi_direct = integral_ratio_xi(r.output);
  INFO("xi fft " << xi_fft << ", direct " << xi_direct);
  // The same frames, so the same ξ up to the FFT's own error (its window smooths C within a few
  // grid spacings; the empty bins lie below σ where the direct C is 0 and adds nothing to either
  // integral). Measured: 2.032 against 2.022 (0.5 %), bootstrap error 0.077 (3.8 %); 4 % allowed.
  CHECK(std::abs(xi_fft - xi_direct) < 0.04 * xi_direct);
  r = test::run_command(analyze + " aniso " + fft + " --bootstrap 20");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const auto pictures = dir.file("pictures");
  r = test::run_command(analyze + " plot " + fft + " --out " + pictures);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(pictures + "/corr_C.png"));
  // batch runs the same chain in-process: an ok row with a finite ξ.
  fs::create_directory(dir.file("runs"));
  fs::copy_file(dense, dir.file("runs/dense.h5"));
  r = test::run_command(analyze + " batch " + dir.file("runs/dense.h5") + " --analyses corr,xi,aniso --corr-args '" +
                        common +
                        " --method fft --grid 256' --xi-args '--bootstrap 20' --aniso-args '--bootstrap 20' -o " +
                        dir.file("t.h5") + " --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  INFO(j.dump());
  REQUIRE(j["runs"].size() == 1);
  CHECK(j["runs"][0]["status"] == "ok");
  CHECK(j["runs"][0]["xi_integral_ratio"].get<double>() == Approx(xi_fft).epsilon(1e-9));
}
