#include "grancorr/sim/recorder.hpp"

namespace grancorr::sim {

using formats::Element;

formats::FrameData frame_of(const Simulation& sim, formats::ElementMask elements) {
  const Grains& g = sim.grains();
  const Contacts& c = sim.contacts();
  const double dt = sim.law().dt, gd = sim.scene().shear_rate;
  const std::size_t n = g.size();
  formats::FrameData f;
  f.step = sim.step_count();
  f.time = sim.time();
  f.offset = sim.box().offset;
  f.position.resize(2 * n);
  for (std::size_t a = 0; a < n; ++a) {
    f.position[2 * a] = g.x[a];
    f.position[2 * a + 1] = g.y[a];
  }
  if (formats::has(elements, Element::velocity)) {
    f.velocity.resize(2 * n);
    for (std::size_t a = 0; a < n; ++a) {
      f.velocity[2 * a] = g.cx[a] + gd * g.y[a];  // lab frame
      f.velocity[2 * a + 1] = g.cy[a];
    }
  }
  if (formats::has(elements, Element::force)) grain_forces(g, c, dt, f.force);
  const bool fric = sim.law().frictional();
  if (fric && formats::has(elements, Element::angular_velocity)) f.angular_velocity = g.omega;
  if (formats::has(elements, Element::contacts)) {
    const bool vel = formats::has(elements, Element::contact_velocities);
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (!(c.pn[k] > 0.0)) continue;
      f.pair.push_back(c.i[k]);
      f.pair.push_back(c.j[k]);
      f.normal.push_back(c.nx[k]);
      f.normal.push_back(c.ny[k]);
      f.force_normal.push_back(c.pn[k] / dt);
      if (fric) f.force_tangential.push_back(c.pt[k] / dt);
      if (vel) {
        f.velocity_normal_pre.push_back(c.un_pre[k]);
        f.velocity_tangential_pre.push_back(c.ut_pre[k]);
      }
    }
  }
  const Observables& o = sim.observables();
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) f.stress[p][q] = o.stress[p][q];
  f.scalars[0] = o.temperature;
  f.scalars[1] = o.kinetic_energy;
  f.scalars[2] = static_cast<double>(o.contact_count);
  f.scalars[3] = o.coordination;
  f.scalars[4] = static_cast<double>(o.solver_iterations);
  f.scalars[5] = o.solver_residual;
  f.scalars[6] = o.max_overlap;
  f.scalars[7] = static_cast<double>(sim.capped_steps_since_record());
  f.scalars[8] = static_cast<double>(o.candidates);
  f.scalars[9] = n ? static_cast<double>(o.contacting) / static_cast<double>(n) : 0.0;
  return f;
}

formats::RunDescription run_description(const Simulation& sim, formats::Parameters parameters) {
  formats::RunDescription r;
  r.Lx = sim.box().Lx;
  r.Ly = sim.box().Ly;
  const Grains& g = sim.grains();
  r.diameter.resize(g.size());
  for (std::size_t a = 0; a < g.size(); ++a) r.diameter[a] = 2.0 * g.radius[a];
  r.mass = g.mass;
  r.parameters = std::move(parameters);
  return r;
}

Recorder::Recorder(const std::string& path, const Simulation& sim, const formats::Parameters& parameters,
                   formats::WriterOptions options)
    : options_(std::move(options)) {
  options_.frictional = sim.law().frictional();
  if (!options_.frictional) options_.elements &= ~static_cast<unsigned>(Element::angular_velocity);
  writer_ = std::make_unique<formats::TrajectoryWriter>(path, run_description(sim, parameters), options_);
}

Recorder::Recorder(const std::string& path, formats::WriterOptions options, std::int64_t keep_frames)
    : options_(std::move(options)) {
  options_.resume = true;
  writer_ = std::make_unique<formats::TrajectoryWriter>(path, options_, keep_frames);
}

void Recorder::record(Simulation& sim) {
  writer_->append(frame_of(sim, options_.elements));
  sim.mark_recorded();  // solver_capped counts the steps since this frame
}

}  // namespace grancorr::sim
