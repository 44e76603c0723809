#include <catch2/catch.hpp>
#include <string>

#include "grancorr/sim/scene.hpp"

using namespace grancorr::sim;

namespace {
std::string message_of(const Scene& s) {
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("the default scene is valid and resolves its derived values", "[sim][scene]") {
  const Scene s;
  REQUIRE_NOTHROW(validate(s));
  const Scene r = resolved(s);
  REQUIRE(r.time_step.has_value());
  CHECK(*r.time_step > 0.0);
  CHECK(*r.skin > 0.0);
  CHECK(*r.initial_temperature > 0.0);
}

TEST_CASE("out-of-range parameters are rejected with one line naming the parameter", "[sim][scene]") {
  auto with = [](auto f) {
    Scene s;
    f(s);
    return message_of(s);
  };
  CHECK(with([](Scene& s) { s.packing_fraction = 0.0; }).find("packing_fraction") == 0);
  CHECK(with([](Scene& s) { s.packing_fraction = -0.1; }).find("packing_fraction") == 0);
  CHECK(with([](Scene& s) { s.packing_fraction = 0.8400001; }).find("packing_fraction") == 0);
  CHECK(with([](Scene& s) { s.packing_fraction = 0.84; }).empty());
  CHECK(with([](Scene& s) { s.restitution_normal = 1.0001; }).find("restitution_normal") == 0);
  CHECK(with([](Scene& s) { s.restitution_normal = -0.01; }).find("restitution_normal") == 0);
  CHECK(with([](Scene& s) { s.restitution_tangential = -1.5; }).find("restitution_tangential") == 0);
  CHECK(with([](Scene& s) { s.restitution_tangential = -1.0; }).empty());
  CHECK(with([](Scene& s) { s.friction = -0.1; }).find("friction") == 0);
  CHECK(with([](Scene& s) { s.time_step = 0.0; }).find("time_step") == 0);
  CHECK(with([](Scene& s) { s.time_step = -1e-3; }).find("time_step") == 0);
  CHECK(with([](Scene& s) { s.grains = 1; }).find("grains") == 0);
  CHECK(with([](Scene& s) { s.solver.tolerance = 0.0; }).find("solver.tolerance") == 0);
  CHECK(with([](Scene& s) { s.solver.overlap_tolerance = 0.0; }).find("solver.overlap_tolerance") == 0);
  CHECK(with([](Scene& s) { s.solver.relaxation = 2.0; }).find("solver.relaxation") == 0);
  CHECK(with([](Scene& s) { s.solver.relaxation = 0.0; }).find("solver.relaxation") == 0);
  CHECK(with([](Scene& s) { s.solver.relaxation = 1.0; }).empty());
  CHECK(with([](Scene& s) { s.solver.compliance = -1e-3; }).find("solver.compliance") == 0);
  CHECK(with([](Scene& s) { s.solver.compliance = 1.5; }).find("solver.compliance") == 0);
  CHECK(with([](Scene& s) { s.solver.compliance = std::nan(""); }).find("solver.compliance") == 0);
  CHECK(with([](Scene& s) { s.solver.compliance = 0.01; }).empty());
  CHECK(with([](Scene& s) { s.packing_fraction = std::nan(""); }).find("packing_fraction") == 0);
  // One line: no newline in any message.
  CHECK(with([](Scene& s) { s.friction = -1; }).find('\n') == std::string::npos);
}

TEST_CASE("TOML scenes round-trip and unknown keys are errors", "[sim][scene]") {
  Scene s;
  s.grains = 123;
  s.packing_fraction = 0.71;
  s.friction = 0.3;
  s.time_step = 1.25e-3;
  s.solver.tolerance = 1e-5;
  s.solver.overlap_tolerance = 3e-5;
  s.solver.relaxation = 1.25;
  s.solver.compliance = 0.0125;
  const Scene r = scene_from_toml(scene_to_toml(s));
  CHECK(r.grains == 123);
  CHECK(r.packing_fraction == 0.71);
  CHECK(r.friction == 0.3);
  CHECK(*r.time_step == 1.25e-3);
  CHECK(r.solver.tolerance == 1e-5);
  CHECK(r.solver.overlap_tolerance == 3e-5);
  CHECK(r.solver.relaxation == 1.25);
  CHECK(r.solver.compliance == 0.0125);
  CHECK_THROWS_WITH(scene_from_toml("grians = 3\n"), Catch::Contains("unknown key 'grians'"));
  CHECK_THROWS_WITH(scene_from_toml("[solver]\ntol = 3\n"), Catch::Contains("solver.tol"));
  CHECK_THROWS_WITH(scene_from_toml("grains = 'many'\n"), Catch::Contains("wrong type"));
  CHECK_THROWS_AS(scene_from_toml("grains = \n"), std::invalid_argument);
}
