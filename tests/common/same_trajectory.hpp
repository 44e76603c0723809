#pragma once
// Two trajectories hold the same run, bit for bit, dataset by dataset (through the project's
// reader, shapes and types included: h5diff alone says "equal" for datasets of different
// shapes); /parameters may differ in command_line only (a resumed session's has --resume).
#include <catch2/catch.hpp>
#include <string>

#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::test {

inline void check_same_trajectory(const std::string& a_path, const std::string& b_path) {
  INFO(a_path << " vs " << b_path);
  const formats::TrajectoryReader a(a_path), b(b_path);
  const auto ea = a.elements(), eb = b.elements();
  REQUIRE(ea.size() == eb.size());
  for (std::size_t k = 0; k < ea.size(); ++k) {
    INFO(ea[k].path);
    CHECK(ea[k].path == eb[k].path);
    CHECK(ea[k].shape == eb[k].shape);
    CHECK(ea[k].type == eb[k].type);
  }
  auto pa = a.parameters(), pb = b.parameters();
  pa.erase("command_line");
  pb.erase("command_line");
  CHECK(pa == pb);
  REQUIRE(a.frames() == b.frames());
  CHECK(a.steps() == b.steps());
  CHECK(a.times() == b.times());
  CHECK(a.diameter() == b.diameter());
  CHECK(a.mass() == b.mass());
  CHECK(a.Lx() == b.Lx());
  CHECK(a.Ly() == b.Ly());
  for (std::int64_t f = 0; f < a.frames(); ++f) {
    INFO("frame " << f);
    CHECK(a.offset(f) == b.offset(f));
    CHECK(a.position(f) == b.position(f));
    if (a.has(formats::Element::velocity)) CHECK(a.velocity(f) == b.velocity(f));
    if (a.has(formats::Element::force)) CHECK(a.force(f) == b.force(f));
    if (a.has(formats::Element::angular_velocity)) CHECK(a.angular_velocity(f) == b.angular_velocity(f));
    if (a.has(formats::Element::contacts)) {
      const bool vel = a.has(formats::Element::contact_velocities);
      const auto ca = a.contacts(f, vel), cb = b.contacts(f, vel);
      CHECK(ca.pair == cb.pair);
      CHECK(ca.normal == cb.normal);
      CHECK(ca.force_normal == cb.force_normal);
      CHECK(ca.force_tangential == cb.force_tangential);
      CHECK(ca.velocity_normal_pre == cb.velocity_normal_pre);
      CHECK(ca.velocity_tangential_pre == cb.velocity_tangential_pre);
    }
  }
  if (a.has(formats::Element::observables)) {
    CHECK(a.stress(0, a.frames()) == b.stress(0, b.frames()));
    for (const char* name : formats::scalar_observables) {
      INFO(name);
      CHECK(a.observable(name, 0, a.frames()) == b.observable(name, 0, b.frames()));
    }
  }
}

}  // namespace grancorr::test
