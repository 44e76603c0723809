// Contact-force statistics on simulator output ("tests that must hold"): an isolated
// binary collision carries exactly its binary-collision force, a dilute sheared run has
// P(f) ≈ P(f_bc) and a dense one does not.
//
// The simulator is driven through its library (grancorr_sim); its contacts are turned into the
// FrameContacts a trajectory reader returns by sim/src/recorder.cpp's frame_of() itself
// (contacts with P_n > 0; F_n = P_n/dt; u_n = u⁻_n, the free relative normal velocity). Test-only
// dependency: the analyze library itself does not know the simulator.
#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "grancorr/analyze/forces/binary_collision.hpp"
#include "grancorr/analyze/forces/force_clusters.hpp"
#include "grancorr/analyze/forces/force_statistics.hpp"
#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/sim/recorder.hpp"
#include "grancorr/sim/stepper.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include <nlohmann/json.hpp>

using namespace grancorr;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool sanitized = true;
#else
constexpr bool sanitized = false;
#endif

// The contacts of the last step as the recorder writes them (u⁻_t left out: not needed here).
formats::FrameContacts contacts_of(const sim::Simulation& s) {
  using formats::Element;
  auto f =
      sim::frame_of(s, static_cast<unsigned>(Element::contacts) | static_cast<unsigned>(Element::contact_velocities));
  return {std::move(f.pair),
          std::move(f.normal),
          std::move(f.force_normal),
          std::move(f.force_tangential),
          std::move(f.velocity_normal_pre),
          {}};
}

// Two grains in a 40 x 40 box, moving towards each other: one isolated collision, the only contact of the run.
sim::Simulation binary_collision(double e, double shear) {
  sim::Scene sc;
  sc.grains = 2;
  sc.packing_fraction = 0.01;
  sc.restitution_normal = e;
  sc.shear_rate = shear;
  sc.time_step = 1e-3;
  sim::Grains g;
  g.resize_from_diameters({1.4, 1.1});
  g.x = {-1.5, 0.0};
  g.y = {0.0, 0.3};
  g.cx = {2.0, -1.0};
  g.cy = {0.0, -0.2};
  return sim::Simulation(sc, g, formats::LeesEdwardsBox{40.0, 40.0, 0.0});
}

struct Pooled {
  analyze::ForceStatisticsResult forces;
  analyze::NetworkResult network;
};

Pooled sheared_run(double nu, double e, std::int64_t grains, std::int64_t warmup, std::int64_t frames,
                   std::optional<double> T0 = {}, std::optional<double> dt = {}) {
  sim::Scene sc;
  sc.grains = grains;
  sc.packing_fraction = nu;
  sc.restitution_normal = e;
  sc.seed = 5;
  sc.solver.tolerance = 1e-6;
  sc.initial_temperature = T0;
  sc.time_step = dt;
  sim::Simulation s(sc);
  s.run(warmup);
  analyze::ForceOptions o;
  o.kde.bootstrap = 50;
  analyze::ForceStatistics st(o);
  analyze::ForceNetworkStatistics net;
  const analyze::RunForceParameters p{{e, s.law().dt}, 0.0};
  std::vector<double> pos(2 * static_cast<std::size_t>(grains));
  for (std::int64_t t = 0; t < frames; ++t) {
    s.step();
    const auto c = contacts_of(s);
    st.add(c, s.grains().mass, p);
    for (std::size_t a = 0; a < s.grains().size(); ++a) {
      pos[2 * a] = s.grains().x[a];
      pos[2 * a + 1] = s.grains().y[a];
    }
    net.add(c.pair, s.grains().size(), pos, s.box());
  }
  return {st.finish(), net.finish()};
}

}  // namespace

TEST_CASE("an isolated binary collision made by the simulator carries exactly F_bc", "[force][sim]") {
  // Two discs approaching head-on and obliquely, with and without shear (the shear adds γ̇ d_y
  // to the relative velocity, which u⁻_n includes). The impact law u⁺_n = −e u⁻_n of an isolated
  // pair gives P_n = (1+e) μ_ij (−u⁻_n) (binary_collision.hpp), so F_n = P_n/dt must equal Eq. 4
  // to rounding: relative 1e-12.
  for (const double shear : {0.0, 1.0}) {
    for (const double e : {0.0, 0.75, 1.0}) {
      sim::Simulation s = binary_collision(e, shear);
      int collisions = 0;
      for (int k = 0; k < 3000 && collisions == 0; ++k) {
        s.step();
        const auto c = contacts_of(s);
        if (c.size() == 0) continue;
        REQUIRE(c.size() == 1);
        const auto fbc = analyze::binary_collision_forces(c, s.grains().mass, {e, s.law().dt});
        INFO("shear " << shear << " e " << e << " F_n " << c.force_normal[0] << " F_bc " << fbc[0]);
        CHECK(analyze::approaching(c.velocity_normal_pre[0]));
        CHECK(c.force_normal[0] == Approx(fbc[0]).epsilon(1e-12));
        CHECK(analyze::equals_binary_force(c.force_normal[0], fbc[0], 1e-10));
        ++collisions;
      }
      CHECK(collisions == 1);
    }
  }
}

TEST_CASE("dilute simulated flow: P(f) = P(f_bc); dense flow: they differ", "[force][sim]") {
  // e = 0.75. Dilute ν = 0.1: almost every contact is an isolated collision, F_n = F_bc for all
  // but the rare simultaneous ones. Dense ν = 0.82: most contacts are persistent (u⁻_n ≈ 0,
  // no binary force at all) or in clusters, so P(f) and P(f_bc) differ widely.
  // Thresholds, from the measured values with these seeds and sizes (the WARN line prints them):
  // dilute KS < 0.03 and ≥ 90 % of contacts equal to their F_bc (measured: KS 0.002–0.008, 99 %
  // match, z 1.003, f_max 0.66–0.69: a peak), and z within 5 % of 1; dense KS > 0.08 (measured
  // 0.12–0.15: the trajectory is chaotic, so optimised and sanitizer builds give different
  // realisations), < 10 % matching (measured 0.8–3 %), z > 1.5 (measured 2.1–2.5), and P(f) with
  // its maximum at f = 0 (the paper's dense regime).
  // The dilute gas starts near its sheared steady temperature, T/(γ̇σ)² ≈ 26 at ν = 0.1, e = 0.75
  // (docs/references.md#kinetic-theory-of-inelastic-hard-discs, leading order), so that collisions are frequent from
  // the first step; dt = 1e-3 is ≪ the mean free time (≈ 0.4).
  const auto dilute =
      sheared_run(0.1, 0.75, sanitized ? 400 : 1000, sanitized ? 200 : 500, sanitized ? 1000 : 3000, 50.0, 1e-3);
  // The dense run keeps its size and length under the sanitizers: the force network is still
  // developing over the first strain units (measured KS 0.055 after a warm-up of strain 0.2 and
  // 50 frames, 0.10 with 100 frames, 0.15 with 200).
  const auto dense = sheared_run(0.82, 0.75, 200, 500, 200);
  INFO("dilute: contacts " << dilute.forces.contacts << " KS " << dilute.forces.ks << " match "
                           << dilute.forces.match_fraction << " z " << dilute.network.z << " f_max "
                           << dilute.forces.fmax.mode);
  INFO("dense: contacts " << dense.forces.contacts << " KS " << dense.forces.ks << " match "
                          << dense.forces.match_fraction << " z " << dense.network.z << " f_max "
                          << dense.forces.fmax.mode << " approaching " << dense.forces.approaching_fraction);
  CHECK(dilute.forces.contacts > (sanitized ? 300 : 2000));  // measured 3610
  CHECK(dilute.forces.ks < 0.03);
  CHECK(dilute.forces.match_fraction > 0.9);
  CHECK(std::abs(dilute.network.z - 1.0) < 0.05);
  CHECK(dense.forces.ks > 0.08);
  CHECK(dense.forces.match_fraction < 0.1);
  CHECK(dense.network.z > 1.5);
  CHECK(dense.forces.fmax.at_zero);
  WARN("dilute KS " << dilute.forces.ks << " match " << dilute.forces.match_fraction << " z " << dilute.network.z
                    << " contacts " << dilute.forces.contacts << " f_max " << dilute.forces.fmax.mode << "; dense KS "
                    << dense.forces.ks << " match " << dense.forces.match_fraction << " z " << dense.network.z
                    << " f_max " << dense.forces.fmax.mode << " approaching " << dense.forces.approaching_fraction);
}

TEST_CASE("a recorded binary collision: the stored F_n equals F_bc from the stored run", "[force][sim][file]") {
  // The same isolated collision, through sim::Recorder → TrajectoryWriter → TrajectoryReader:
  // masses, e and dt come from the file (require_parameter), F_n and u_n from /contacts. Stored
  // as float64, so the agreement is to rounding (1e-12 relative).
  test::TempDir dir;
  const auto path = dir.file("pair.h5");
  sim::Simulation s = binary_collision(0.75, 1.0);
  {
    formats::Parameters params{{"restitution_normal", 0.75}, {"time_step", 1e-3}, {"friction", 0.0}};
    sim::Recorder rec(path, s, params, formats::WriterOptions{});
    for (int k = 0; k < 3000; ++k) {
      s.step();
      rec.record(s);
    }
    rec.close();
  }
  const formats::TrajectoryReader r(path);
  int collisions = 0;
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto c = r.contacts(t, true);
    if (c.size() == 0) continue;
    const auto fbc = analyze::binary_collision_forces(
        c, r.mass(), {r.require_parameter("restitution_normal"), r.require_parameter("time_step")});
    CHECK(c.force_normal[0] == Approx(fbc[0]).epsilon(1e-12));
    ++collisions;
  }
  CHECK(collisions == 1);
}

TEST_CASE("grancorr-sim runs analysed by grancorr-analyze forces: dilute vs dense", "[force][sim][cli]") {
  // End to end through both executables and the trajectory files. Same regimes and thresholds
  // as the library test above (measured with these runs: dilute 2212 contacts, KS 0.002, 99.6 %
  // matching, z 1.001, f_max 0.79; dense KS 0.14, 2.9 % matching, z 2.1, f_max at 0).
  test::TempDir dir;
  const std::string sim_exe = GRANCORR_SIM_EXE, an = GRANCORR_ANALYZE_EXE;
  const auto dilute = dir.file("dilute.h5"), dense = dir.file("dense.h5");
  const std::string common = " -q -e 0.75 --elements contacts,contact_velocities";
  auto r = test::run_command(sim_exe + " run" + common + " -N " + (sanitized ? "300" : "600") +
                             " --packing-fraction 0.1 --dt 1e-3 --initial-temperature 50 --warmup-strain 0.5"
                             " --record-every 1 --frames " +
                             (sanitized ? "1000" : "3000") + " -o " + dilute);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // 200 grains under the sanitizers too: a 100-grain box (~12 σ) at 0.82 gave KS 0.04–0.05 with
  // the initial states of 19 Dec's packing (P(f) close to P(f_bc) in that small box), 200 grains
  // 0.13–0.14 in the sanitizer build, as in the release build (< 1 s there).
  r = test::run_command(sim_exe + " run" + common + " -N 200" +
                        " --packing-fraction 0.82 --warmup-strain 1 --record-every 5 --frames " +
                        (sanitized ? "20" : "60") + " -o " + dense);
  REQUIRE(r.exit_code == 0);
  const auto jd = test::run_command(an + " forces --json --bootstrap 20 " + dilute);
  REQUIRE(jd.exit_code == 0);
  const auto jn = test::run_command(an + " forces --json --bootstrap 20 " + dense);
  REQUIRE(jn.exit_code == 0);
  const auto d = nlohmann::json::parse(jd.output), n = nlohmann::json::parse(jn.output);
  INFO("dilute " << d.dump() << "\ndense " << n.dump());
  CHECK(d["contacts"].get<double>() > (sanitized ? 100 : 500));
  CHECK(d["ks"].get<double>() < 0.03);
  CHECK(d["match_fraction"][0].get<double>() > 0.9);
  CHECK(d["fmax"]["at_zero"] == false);
  CHECK(n["ks"].get<double>() > 0.08);
  CHECK(n["match_fraction"][0].get<double>() < 0.1);
  CHECK(n["coordination"]["z"].get<double>() > 1.5);
  CHECK(n["fmax"]["at_zero"] == true);
}
