#include "grancorr/sim/stepper.hpp"

#include <algorithm>
#include <cmath>

#include "simulation_state.hpp"

namespace grancorr::sim {

Simulation::Simulation(const Scene& scene) : scene_(scene), state_(std::make_unique<SimulationState>()) {
  validate(scene_);
  scene_ = resolved(scene_);
  state_->packing = make_initial_state(scene_, g_, box_);
  init();
}

Simulation::Simulation(const Scene& scene, Grains grains, formats::LeesEdwardsBox box)
    : scene_(scene), box_(box), g_(std::move(grains)), state_(std::make_unique<SimulationState>()) {
  validate(scene_);
  scene_ = resolved(scene_);
  init();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

const Clusters& Simulation::clusters() const noexcept { return state_->clusters; }
const NeighbourList& Simulation::neighbours() const noexcept { return state_->nl; }
NeighbourList& Simulation::neighbours() noexcept { return state_->nl; }
const PackingStats& Simulation::packing() const noexcept { return state_->packing; }

void Simulation::init() {
  law_.restitution_normal = scene_.restitution_normal;
  law_.restitution_tangential = scene_.restitution_tangential;
  law_.friction = scene_.friction;
  law_.shear_rate = scene_.shear_rate;
  law_.dt = *scene_.time_step;
  law_.overlap_tolerance = scene_.solver.overlap_tolerance * scene_.diameter_mean;
  law_.compliance = scene_.solver.compliance;
  state_->nl.skin = *scene_.skin;
  team_ = std::make_unique<support::WorkerTeam>(scene_.threads);
  d_max_ = 2.0 * (g_.size() ? *std::max_element(g_.radius.begin(), g_.radius.end()) : 0.0);
}

void Simulation::set_threads(int threads) {
  Scene s = scene_;
  s.threads = threads;
  validate(s);
  scene_.threads = threads;
  team_ = std::make_unique<support::WorkerTeam>(threads);
}

void Simulation::step() {
  free_flight();
  detect();
  solve();
  update();
  wrap();
}

void Simulation::free_flight() {
  // SLLOD: ċ = F/m − γ̇ c_y x̂; the contact part enters through the impulses of the solve.
  const double k = scene_.shear_rate * law_.dt;
  for (std::size_t a = 0; a < g_.size(); ++a) g_.cx[a] -= k * g_.cy[a];
}

void Simulation::detect() {
  NeighbourList& nl = state_->nl;
  // Alert distance: 1.5 × the largest possible approach in one step with the free velocities,
  // dt (2 max|c| + γ̇ (d_max + skin)); the margin covers velocity gains within a solve.
  alert_ = 1.5 * law_.dt * (2.0 * std::sqrt(max_norm2(g_.cx, g_.cy)) + scene_.shear_rate * (d_max_ + nl.skin));
  if (alert_ > 0.5 * nl.skin) nl.skin = 2.0 * alert_;  // keep the Verlet list meaningful
  if (nl.needs_rebuild(g_, d_max_, alert_)) nl.rebuild(g_, box_, scene_.threads);
  overlap_start_ = build_contacts(g_, box_, law_, alert_, nl, c_, state_->contact_scratch);
}

void Simulation::solve() {
  SimulationState& s = *state_;
  // Near contacts join a network's first round from half the alert distance (solve/
  // solve_step.hpp; measured: 0.25 left ~1 round per step at 10⁴ grains, ν = 0.8, 0.5 none).
  s.stats = solve_step(g_, c_, s.clusters, s.solve, law_, scene_.solver, *team_, 0.5 * alert_);
  capped_total_ += s.stats.capped_clusters;
  capped_since_record_ += s.stats.capped_clusters > 0;
  // Warm start of the next step: this step's impulses, per listed pair (0 for pairs not in contact).
  NeighbourList& nl = s.nl;
  std::fill(nl.warm_n.begin(), nl.warm_n.end(), 0.0);
  std::fill(nl.warm_t.begin(), nl.warm_t.end(), 0.0);
  for (std::size_t k = 0; k < c_.size(); ++k) {
    nl.warm_n[static_cast<std::size_t>(c_.slot[k])] = c_.pn[k];
    nl.warm_t[static_cast<std::size_t>(c_.slot[k])] = c_.pt[k];
  }
}

void Simulation::update() {
  const double dt = law_.dt, gd = scene_.shear_rate;
  for (std::size_t a = 0; a < g_.size(); ++a) {
    g_.x[a] += dt * (g_.cx[a] + gd * g_.y[a]);
    g_.y[a] += dt * g_.cy[a];
    g_.px[a] += dt * g_.cx[a];
    g_.py[a] += dt * g_.cy[a];
  }
  state_->nl.strain_since_build += gd * dt;
}

void Simulation::wrap() {
  box_.advance(scene_.shear_rate, law_.dt);
  for (std::size_t a = 0; a < g_.size(); ++a) box_.wrap(g_.x[a], g_.y[a]);
  ++step_;
}

void Simulation::observe() { observe_now(); }

void Simulation::observe_now() const {
  obs_ = sim::observe(g_, box_, c_, law_.dt, overlap_start_, touched_);
  const SolveStats& st = state_->stats;
  obs_.solver_iterations = st.iterations;
  obs_.solver_residual = st.residual;
  obs_.capped_clusters = st.capped_clusters;
  obs_.contact_updates = st.contact_updates;
  obs_.rounds = st.rounds;
  obs_.largest_cluster = st.largest_cluster;
  obs_step_ = step_;
}

}  // namespace grancorr::sim
