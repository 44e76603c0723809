// corr --forces contacts-persistent / contacts-new and --force-window on a real sheared run
// recorded every step: each equals `--forces contacts` on a copy of the run made here by hand (only
// the persistent or new contacts: a contact is persistent when its pair carried a force in the
// frame of the step before; or the contacts of the window's steps, forces divided by their count);
// and the refusals (frames without the frames before them, frames not at consecutive steps).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "refusal_check.hpp"

using namespace grancorr;

namespace {

const std::string analyze = GRANCORR_ANALYZE_EXE;
const std::string sim = GRANCORR_SIM_EXE;
const std::string quick = " --method direct --lmax 6 --dl 0.1 --ntheta 1 --threads 1 --json";

// A copy of `src` whose frames keep only the persistent (or only the new) contacts; frame 0 keeps all.
std::pair<std::int64_t, std::int64_t> write_part(const formats::TrajectoryReader& src, const std::string& path,
                                                 bool persistent) {
  formats::RunDescription run;
  run.Lx = src.Lx();
  run.Ly = src.Ly();
  run.diameter = src.diameter();
  run.mass = src.mass();
  run.parameters["grain_count"] = src.grains();
  formats::WriterOptions opt;
  opt.elements = static_cast<unsigned>(formats::Element::contacts);
  formats::TrajectoryWriter w(path, run, opt);
  std::set<std::pair<int, int>> before;
  std::int64_t kept = 0, all = 0;
  for (std::int64_t t = 0; t < src.frames(); ++t) {
    const auto c = src.contacts(t);
    formats::FrameData f;
    f.step = src.steps()[static_cast<std::size_t>(t)];
    f.time = src.times()[static_cast<std::size_t>(t)];
    f.offset = src.offset(t);
    f.position = src.position(t);
    std::set<std::pair<int, int>> now;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const int i = c.pair[2 * k], j = c.pair[2 * k + 1];
      const auto key = std::minmax(i, j);
      now.insert(key);
      if (t > 0) ++all;
      if (t > 0 && before.contains(key) != persistent) continue;
      if (t > 0) ++kept;
      f.pair.insert(f.pair.end(), {i, j});
      f.normal.insert(f.normal.end(), {c.normal[2 * k], c.normal[2 * k + 1]});
      f.force_normal.push_back(c.force_normal[k]);
    }
    w.append(f);
    before = std::move(now);
  }
  w.close();
  return {kept, all};
}

// A copy of `src` whose frame t holds the contacts of frames t-K+1 .. t, each force divided by K.
void write_window(const formats::TrajectoryReader& src, const std::string& path, int K) {
  formats::RunDescription run;
  run.Lx = src.Lx();
  run.Ly = src.Ly();
  run.diameter = src.diameter();
  run.mass = src.mass();
  run.parameters = src.parameters();
  formats::WriterOptions opt;
  opt.elements = static_cast<unsigned>(formats::Element::contacts);
  formats::TrajectoryWriter w(path, run, opt);
  for (std::int64_t t = 0; t < src.frames(); ++t) {
    formats::FrameData f;
    f.step = src.steps()[static_cast<std::size_t>(t)];
    f.time = src.times()[static_cast<std::size_t>(t)];
    f.offset = src.offset(t);
    f.position = src.position(t);
    for (std::int64_t u = std::max<std::int64_t>(0, t - K + 1); u <= t; ++u) {
      const auto c = src.contacts(u);
      f.pair.insert(f.pair.end(), c.pair.begin(), c.pair.end());
      f.normal.insert(f.normal.end(), c.normal.begin(), c.normal.end());
      for (double fn : c.force_normal) f.force_normal.push_back(fn / K);
    }
    w.append(f);
  }
  w.close();
}

void check_same(const nlohmann::json& a, const nlohmann::json& b) {
  CHECK(a["frames"] == b["frames"]);
  CHECK(a["skipped_frames"] == b["skipped_frames"]);
  // The same contacts and positions: equal to rounding (an Eq. 3 that is undefined, null, must be
  // so in both).
  for (const char* k : {"mean_grains", "mean_norm", "xi_eq3_C_full_range", "xi_eq3_C_pair_full_range"}) {
    INFO(k << ": " << a[k] << " against " << b[k]);
    if (a[k].is_null() || b[k].is_null())
      CHECK(a[k] == b[k]);
    else
      CHECK(a[k].get<double>() == Approx(b[k].get<double>()).epsilon(1e-12));
  }
}

nlohmann::json corr_json(const std::string& args) {
  const auto r = test::run_command(analyze + " corr " + args + quick);
  INFO(args << ": " << r.output);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.output);
}

}  // namespace

TEST_CASE("corr --forces contacts-persistent / contacts-new: the split of a real run", "[cli][corr]") {
  test::TempDir dir;
  const auto run = dir.file("every.h5");
  // Dense and inelastic (the default scene's state): enduring contacts and collisions both.
  const auto r =
      test::run_command(sim + " run -N 300 --packing-fraction 0.8 -e 0.5 --warmup-strain 1 --record-every 1 " +
                        "--frames 12 --elements force,contacts --threads 1 -q -o " + run);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const formats::TrajectoryReader src(run);
  std::int64_t counted = 0, all = 0;
  for (const bool persistent : {true, false}) {
    const auto part = dir.file(persistent ? "persistent.h5" : "new.h5");
    const auto [kept, total] = write_part(src, part, persistent);
    INFO((persistent ? "persistent" : "new") << ": " << kept << " of " << total << " contacts");
    // Both parts hold a real share: the comparison below is not between empty sets.
    CHECK(kept > total / 10);
    counted += kept;
    all = total;
    const auto a = corr_json(run + " --frames 1: --forces " + (persistent ? "contacts-persistent" : "contacts-new"));
    const auto b = corr_json(part + " --frames 1: --forces contacts");
    check_same(a, b);
    // The whole run is a larger set: more grains in contact (a test that sees the filter).
    const auto whole = corr_json(run + " --frames 1: --forces contacts");
    CHECK(whole["mean_grains"].get<double>() > 1.05 * a["mean_grains"].get<double>());
  }
  CHECK(counted == all);  // every contact is persistent or new
}

TEST_CASE("corr --force-window: the impulse over a fixed time of a real run", "[cli][corr]") {
  test::TempDir dir;
  const auto run = dir.file("every.h5"), windowed = dir.file("window.h5");
  // dt = 10⁻³ given, so that the window 3·10⁻³ is exactly 3 steps.
  REQUIRE(test::run_command(sim + " run -N 300 --packing-fraction 0.8 -e 0.5 --dt 0.001 --warmup-strain 1 " +
                            "--record-every 1 --frames 10 --elements force,contacts --threads 1 -q -o " + run)
              .exit_code == 0);
  const formats::TrajectoryReader src(run);
  write_window(src, windowed, 3);
  check_same(corr_json(run + " --frames 2: --force-window 0.003"),
             corr_json(windowed + " --frames 2: --forces contacts"));
  // One step: the force of the step, as --forces contacts (and grain) give it.
  check_same(corr_json(run + " --force-window 0.001"), corr_json(run + " --forces contacts"));
  // Three steps differ from one (the check above is not of a filter that does nothing).
  CHECK(corr_json(run + " --frames 2: --force-window 0.003")["mean_grains"].get<double>() >
        1.05 * corr_json(run + " --frames 2: --forces contacts")["mean_grains"].get<double>());
}

TEST_CASE("corr --forces contacts-new and --force-window: refusals", "[cli][corr]") {
  test::TempDir dir;
  const auto every = dir.file("every.h5"), second = dir.file("second.h5"), res = dir.file("r.h5");
  const std::string base =
      sim + " run -N 100 --packing-fraction 0.8 --dt 0.001 --warmup-strain 0.2 --frames 3 --threads 1 -q ";
  REQUIRE(test::run_command(base + "--record-every 1 -o " + every).exit_code == 0);
  REQUIRE(test::run_command(base + "--record-every 2 -o " + second).exit_code == 0);
  const std::string q = " --method direct --lmax 3 --dl 0.1 -q -o " + res;
  test::check_refused(analyze + " corr " + every + " --forces contacts-new" + q, "frame 0 has no frame before it");
  test::check_refused(analyze + " corr " + second + " --frames 1: --forces contacts-persistent" + q,
                      "not consecutive steps");
  test::check_refused(analyze + " corr " + every + " --frames 1: --forces contacts-new --check-forces" + q,
                      "--check-forces");
  test::check_refused(analyze + " corr " + every + " --frames 1: --force-window 0.003" + q, "select frames from 2");
  test::check_refused(analyze + " corr " + every + " --force-window 0.0015" + q, "not a whole number of steps");
  test::check_refused(analyze + " corr " + second + " --frames 2: --force-window 0.003" + q, "not consecutive steps");
  test::check_refused(analyze + " corr " + every + " --frames 1: --forces contacts-new --force-window 0.002" + q,
                      "--force-window");
  CHECK_FALSE(std::filesystem::exists(res));
}
