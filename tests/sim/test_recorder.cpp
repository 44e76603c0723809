#include <catch2/catch.hpp>
#include <filesystem>

#include "grancorr/formats/trajectory_reader.hpp"
#include "grancorr/sim/recorder.hpp"
#include "sim_test_util.hpp"

using namespace grancorr::sim;
namespace fmt_ = grancorr::formats;

namespace {
// A 200-grain scene (the recorder's parameter grain_count below says 200 too).
Scene scene_of_200(double packing_fraction, std::uint64_t seed) {
  Scene s;
  s.grains = 200;
  s.packing_fraction = packing_fraction;
  s.seed = seed;
  return s;
}

// An output path in the build tree, with no file left from an earlier run.
std::string fresh_path(const std::string& name) {
  const std::string path = std::string(GRANCORR_BINARY_DIR) + "/" + name;
  std::filesystem::remove(path);
  return path;
}
}  // namespace

TEST_CASE("recorded frames read back with the formats reader: positions, contacts, forces, parameters",
          "[sim][recorder]") {
  const std::string path = fresh_path("test_sim_recorder.h5");
  Scene s = scene_of_200(0.75, 2);
  s.friction = 0.3;
  Simulation sim(s);
  sim.run(50);
  std::vector<fmt_::FrameData> kept;
  {
    fmt_::WriterOptions wo;
    Recorder rec(path, sim, {{"grain_count", std::int64_t{200}}, {"friction", 0.3}}, wo);
    for (int f = 0; f < 5; ++f) {
      sim.run(3);
      rec.record(sim);
      kept.push_back(frame_of(sim, fmt_::all_elements));
    }
    rec.close();
  }
  fmt_::TrajectoryReader r(path);
  REQUIRE(r.frames() == 5);
  CHECK(r.grains() == 200);
  CHECK(r.frictional());
  CHECK(r.require_parameter("friction") == 0.3);
  CHECK(r.Lx() == sim.box().Lx);
  for (int f = 0; f < 5; ++f) {
    CHECK(r.position(f) == kept[static_cast<std::size_t>(f)].position);
    CHECK(r.velocity(f) == kept[static_cast<std::size_t>(f)].velocity);
    CHECK(r.force(f) == kept[static_cast<std::size_t>(f)].force);
    CHECK(r.offset(f) == kept[static_cast<std::size_t>(f)].offset);
    const auto c = r.contacts(f, true);
    CHECK(c.force_normal == kept[static_cast<std::size_t>(f)].force_normal);
    CHECK(c.velocity_normal_pre == kept[static_cast<std::size_t>(f)].velocity_normal_pre);
    CHECK(c.size() > 0);
  }
  // Per-grain force = sum of the contact forces acting on it (Newton's third law per contact).
  const auto& fr = kept.back();
  std::vector<double> sum(fr.force.size(), 0.0);
  for (std::size_t k = 0; k < fr.force_normal.size(); ++k) {
    const auto a = static_cast<std::size_t>(fr.pair[2 * k]), b = static_cast<std::size_t>(fr.pair[2 * k + 1]);
    const double nx = fr.normal[2 * k], ny = fr.normal[2 * k + 1];
    const double fx = fr.force_normal[k] * nx - fr.force_tangential[k] * ny;
    const double fy = fr.force_normal[k] * ny + fr.force_tangential[k] * nx;
    sum[2 * b] += fx;
    sum[2 * b + 1] += fy;
    sum[2 * a] -= fx;
    sum[2 * a + 1] -= fy;
  }
  for (std::size_t q = 0; q < sum.size(); ++q)
    CHECK(sum[q] == Approx(fr.force[q]).margin(1e-9 * (1 + std::abs(sum[q]))));
  std::filesystem::remove(path);
}

TEST_CASE("solver_capped counts the capped steps since the last frame; candidate_contacts the pairs within alert",
          "[sim][recorder]") {
  const std::string path = fresh_path("test_sim_recorder_counts.h5");
  Scene s = scene_of_200(0.8, 5);
  s.restitution_normal = 0.2;
  // A cap of 100 sweeps: some dense steps are capped, others converge, so the per-frame counts
  // differ from both 0 and the record interval.
  s.solver.max_iterations = 100;
  Simulation sim(s);
  std::int64_t capped = 0;  // the first frame also counts the steps before recording (warm-up)
  for (int k = 0; k < 20; ++k) {
    sim.step();
    capped += sim.observables().capped_clusters > 0;
  }
  std::vector<std::int64_t> capped_expected, candidates_expected;
  {
    Recorder rec(path, sim, {{"grain_count", std::int64_t{200}}}, fmt_::WriterOptions{});
    for (int k = 1; k <= 40; ++k) {
      const Grains before = sim.grains();  // positions at the step start (free flight moves none)
      const auto box = sim.box();          // and the offset: the step advances it
      sim.step();
      capped += sim.observables().capped_clusters > 0;
      if (k % 4 != 0) continue;
      // Independent count: all pairs by brute force, minimum image, gap below the step's alert.
      std::int64_t within = 0;
      for (std::size_t a = 0; a < before.size(); ++a)
        for (std::size_t b = a + 1; b < before.size(); ++b) {
          const auto d = box.minimum_image(before.x[b] - before.x[a], before.y[b] - before.y[a]);
          within += std::sqrt(d.x * d.x + d.y * d.y) - before.radius[a] - before.radius[b] < sim.alert();
        }
      rec.record(sim);
      capped_expected.push_back(capped);
      candidates_expected.push_back(within);
      capped = 0;
    }
    rec.close();
  }
  fmt_::TrajectoryReader r(path);
  REQUIRE(r.frames() == 10);
  const auto capped_read = r.observable("solver_capped", 0, 10), cand = r.observable("candidate_contacts", 0, 10);
  std::int64_t total = 0;
  for (std::size_t f = 0; f < 10; ++f) {
    CHECK(capped_read[f] == static_cast<double>(capped_expected[f]));
    CHECK(cand[f] == static_cast<double>(candidates_expected[f]));
    total += capped_expected[f];
  }
  // The test must be able to fail: some frames count capped steps, not every step was capped.
  CHECK(total > 0);
  CHECK(total < 60);
  std::filesystem::remove(path);
}
