#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/sim/checkpoint.hpp"
#include "grancorr/sim/observables.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;

TEST_CASE("a restarted run is bit-identical to the uninterrupted one", "[sim][checkpoint]") {
  const std::string path = std::string(GRANCORR_BINARY_DIR) + "/test_sim_checkpoint.ckpt";
  for (const double mu : {0.0, 0.4}) {
    const Scene s = test::flow(300, 0.78, mu, 8);
    Simulation a(s);
    a.run(137);  // mid-way between Verlet rebuilds, warm starts in flight
    RunProgress p;
    p.frames_recorded = 3;
    p.temperature = {1.0, 2.0};
    write_checkpoint(path, a, p);
    RunProgress q;
    Simulation b = read_checkpoint(path, q);
    CHECK(q.frames_recorded == 3);
    CHECK(q.temperature == p.temperature);
    a.run(200);
    b.run(200);
    INFO("mu = " << mu);
    test::check_same_state(a, b);
  }
  std::filesystem::remove(path);
  CHECK_THROWS_AS(
      [&] {
        RunProgress q;
        return read_checkpoint(path, q);
      }(),
      std::runtime_error);
}

TEST_CASE("an older build's checkpoint is refused naming its format, not as 'not a checkpoint'", "[sim][checkpoint]") {
  const std::string path = std::string(GRANCORR_BINARY_DIR) + "/test_sim_checkpoint_old.ckpt";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    std::fputs("GRCKPT02 and then whatever an older build wrote", f);
    std::fclose(f);
  }
  RunProgress q;
  CHECK_THROWS_WITH(read_checkpoint(path, q), Catch::Contains("checkpoint format GRCKPT02 of an older grancorr"));
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    std::fputs("PNG\x89 not ours at all", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(read_checkpoint(path, q), Catch::Contains("not a grancorr checkpoint"));
  std::filesystem::remove(path);
}

namespace {
const std::string exe = std::string(GRANCORR_BINARY_DIR) + "/sim/grancorr-sim";
int run(const std::string& args) {
  const int rc = std::system((exe + " run -q " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST_CASE("grancorr-sim: bad parameters give exit code 2 and no file", "[sim][cli]") {
  const std::string dir = std::string(GRANCORR_BINARY_DIR) + "/test_sim_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = " -o " + dir + "/bad.h5";
  for (const std::string bad :
       {"--packing-fraction 0", "--packing-fraction 0.85", "-e 1.2", "-e -0.1", "--restitution-tangential 1.5",
        "--friction -1", "--dt 0", "--dt -1", "-N 1", "--elements velocity,bogus", "--compression 12", "--frames -3",
        "--config /nonexistent.toml"}) {
    INFO(bad);
    CHECK(run(bad + out) == 2);
    CHECK(std::filesystem::is_empty(dir));
  }
  CHECK(run("-o /nonexistent/dir/x.h5") == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("grancorr-sim: an interrupted run resumed with --resume gives the same file", "[sim][cli][checkpoint]") {
  const std::string dir = std::string(GRANCORR_BINARY_DIR) + "/test_sim_resume";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string common =
      " -N 200 --packing-fraction 0.72 --friction 0.2 --warmup-strain 0.2 --frames 30"
      " --record-every 4 --seed 5 --checkpoint-every 50";
  REQUIRE(run(common + " -o " + dir + "/full.h5") == 0);
  // Interrupted after step 157 (inside the recorded window, between periodic checkpoints).
  CHECK(run(common + " -o " + dir + "/cut.h5 --stop-after 157") == 128 + 2);
  CHECK(!std::filesystem::exists(dir + "/cut.h5"));
  // Another scene is refused (exit 2, checkpoint and partial file kept); another thread count is
  // not, and gives the same file (the trajectory is the same for any count).
  CHECK(run(common + " -o " + dir + "/cut.h5 --seed 6 --resume") == 2);
  CHECK(std::filesystem::exists(dir + "/cut.h5.ckpt"));
  CHECK(!std::filesystem::exists(dir + "/cut.h5"));
  const std::string threads = GENERATE(std::string(""), std::string(" --threads 2"));
  INFO("resumed with '" << threads << "'");
  REQUIRE(run(common + threads + " -o " + dir + "/cut.h5 --resume") == 0);
  grancorr::formats::TrajectoryReader a(dir + "/full.h5"), b(dir + "/cut.h5");
  REQUIRE(a.frames() == 30);
  REQUIRE(b.frames() == 30);
  CHECK(a.steps() == b.steps());
  for (std::int64_t f = 0; f < 30; ++f) {
    CHECK(a.position(f) == b.position(f));
    CHECK(a.velocity(f) == b.velocity(f));
    CHECK(a.angular_velocity(f) == b.angular_velocity(f));
    CHECK(a.contacts(f).force_normal == b.contacts(f).force_normal);
  }
  CHECK(a.observable("temperature", 0, 30) == b.observable("temperature", 0, 30));
  CHECK(a.observable("contacting_fraction", 0, 30) == b.observable("contacting_fraction", 0, 30));
  std::filesystem::remove_all(dir);
}

TEST_CASE("grancorr-sim: z of a dilute run is the paper's (about 1, binary contacts), the fraction beside it",
          "[sim][cli][coordination]") {
  // ν = 0.1, e = 0.9: most frames hold no contact or one binary collision. Averaging z_t over all
  // frames (0 in frames without contacts) gave ~0.1–0.4 here; the paper's z counts only grains
  // with a contact. z = 1 exactly when every contact is binary; a grain touching two others in the
  // same step raises it, which at ν = 0.1 concerns a few per cent of contacts at most: 1 ≤ z < 1.1.
  // Started near the steady temperature of this state (T ≈ 80, docs/measurements/xi-elastic.md),
  // so that the short window holds ~40 collisions. dt is given: the window's collision count is
  // what matters here, not the accuracy rule that sets the default (4× smaller at this state).
  const std::string dir = std::string(GRANCORR_BINARY_DIR) + "/test_sim_dilute_z";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/dilute.h5";
  std::string summary;
  {
    FILE* p =
        popen((exe +
               " run -q -N 400 --packing-fraction 0.1 -e 0.9 --initial-temperature 80 --warmup-strain 0.2 --frames 300"
               " --dt 2e-4 --record-every 1 --seed 3 --elements contacts,observables -o " +
               out + " 2>&1")
                  .c_str(),
              "r");
    REQUIRE(p);
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) summary += buf;
    REQUIRE(pclose(p) == 0);
  }
  INFO(summary);
  grancorr::formats::TrajectoryReader r(out);
  const std::int64_t T = r.frames();
  REQUIRE(T == 300);
  const auto z = r.observable("coordination", 0, T), f = r.observable("contacting_fraction", 0, T),
             K = r.observable("contact_count", 0, T);
  double zf = 0, fsum = 0, twoK = 0, contacting = 0;
  for (std::int64_t t = 0; t < T; ++t) {
    const auto k = static_cast<std::size_t>(t);
    // Per frame: z_t · (contacting grains) = 2K_t, the contacting grains counted from /contacts.
    const auto c = r.contacts(t);
    std::vector<char> in(400, 0);
    for (auto i : c.pair) in[static_cast<std::size_t>(i)] = 1;
    const auto n = static_cast<double>(std::count(in.begin(), in.end(), 1));
    CHECK(f[k] * 400 == Approx(n).margin(1e-9));
    CHECK(z[k] * n == Approx(2 * K[k]).margin(1e-9));
    zf += z[k] * f[k];
    fsum += f[k];
    twoK += 2 * K[k];
    contacting += n;
  }
  REQUIRE(contacting > 20);  // enough collisions for the bound to mean something
  const Coordination pooled = pooled_coordination(z, f);
  CHECK(pooled.z == Approx(twoK / contacting).epsilon(1e-12));
  CHECK(pooled.z >= 1.0);
  CHECK(pooled.z < 1.1);
  CHECK(pooled.contacting_fraction == Approx(contacting / (400.0 * static_cast<double>(T))).epsilon(1e-12));
  CHECK(pooled.contacting_fraction < 0.1);
  char line[64];
  std::snprintf(line, sizeof line, "z = %.4f", pooled.z);
  CHECK(summary.find(line) != std::string::npos);
  std::filesystem::remove_all(dir);
}
