#pragma once
// One Contact Dynamics step, its stages named and in order:
//   free_flight  c ← c − γ̇ dt c_y x̂                      (SLLOD; no external force)
//   detect       alert distance, Verlet list if needed, contacts with targets and warm start
//   solve        clusters, closed-form pairs, Gauss–Seidel for the rest
//   update       r ← r + dt (c⁺ + γ̇ y x̂), ω kept
//   wrap         Lees–Edwards offset advanced (kept in [0, Lx)), positions wrapped; c unchanged
//   observe      stress, temperature, contacts, solver figures, overlap
// Every stage is homogeneous in (γ̇, velocities, 1/dt), so a run at 2γ̇ with dt/2 is the same
// trajectory in strain, bit for bit (tests/sim/test_stepper.cpp).
#include <cstdint>
#include <memory>
#include <vector>

#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/observables.hpp"
#include "grancorr/sim/scene.hpp"
#include "grancorr/support/worker_team.hpp"

namespace grancorr::sim {

// The library's own state of a run (Verlet list, working memory, clusters, solver figures):
// sim/src/simulation_state.hpp. Its types are named here only, so the accessors below that
// return them serve the library and its tests, which include the private headers.
struct SimulationState;
struct NeighbourList;
struct Clusters;
struct PackingStats;

class Simulation {
 public:
  // Validates and resolves the scene, then builds the initial state (docs/physics.md,
  // "Initial state").
  explicit Simulation(const Scene& scene);
  // Starts from a given state (tests, checkpoints): grains and box as given.
  Simulation(const Scene& scene, Grains grains, formats::LeesEdwardsBox box);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  // The stages, in order (step() calls exactly the first five). The observables of a step are
  // computed when first asked for (observables()), so steps that are neither recorded nor shown
  // (warm-up, record_every > 1) do not pay for them; observe() computes them at once.
  void free_flight();
  void detect();
  void solve();
  void update();
  void wrap();
  void observe();

  [[nodiscard]] const Scene& scene() const noexcept { return scene_; }
  [[nodiscard]] const ContactLaw& law() const noexcept { return law_; }
  [[nodiscard]] const Grains& grains() const noexcept { return g_; }
  [[nodiscard]] Grains& grains() noexcept { return g_; }
  [[nodiscard]] const formats::LeesEdwardsBox& box() const noexcept { return box_; }
  // The last step's candidate contacts (their impulses: the step's solution).
  [[nodiscard]] const Contacts& contacts() const noexcept { return c_; }
  // The last step's clusters (library and tests: solve/clusters.hpp).
  [[nodiscard]] const Clusters& clusters() const noexcept;
  // The observables at the end of the last step (computed on the first call after a step).
  [[nodiscard]] const Observables& observables() const {
    if (obs_step_ != step_) observe_now();
    return obs_;
  }
  // The Verlet list with its warm-start impulses (library and tests: detect/cell_list.hpp).
  [[nodiscard]] const NeighbourList& neighbours() const noexcept;
  [[nodiscard]] NeighbourList& neighbours() noexcept;
  [[nodiscard]] std::int64_t step_count() const noexcept { return step_; }
  [[nodiscard]] double time() const noexcept { return static_cast<double>(step_) * law_.dt; }
  [[nodiscard]] double strain() const noexcept { return scene_.shear_rate * time(); }
  [[nodiscard]] std::int64_t capped_total() const noexcept { return capped_total_; }
  // Steps whose solve hit the iteration cap since the last recorded frame (mark_recorded()).
  [[nodiscard]] std::int64_t capped_steps_since_record() const noexcept { return capped_since_record_; }
  void mark_recorded() noexcept { capped_since_record_ = 0; }
  // What the initial packing achieved (library and tests: packing.hpp).
  [[nodiscard]] const PackingStats& packing() const noexcept;
  [[nodiscard]] double alert() const noexcept { return alert_; }
  // The run's worker threads (scene.threads) and their measured split choice.
  [[nodiscard]] support::WorkerTeam& team() noexcept { return *team_; }
  // Another worker count from here on (a resumed run on another machine): the trajectory is the
  // same for any count (tested), so only the speed changes.
  void set_threads(int threads);

  // For checkpoints: restores the counters that are not part of the grains or the box.
  void restore_counters(std::int64_t step, std::int64_t capped_total, std::int64_t capped_since_record) noexcept {
    step_ = step;
    capped_total_ = capped_total;
    capped_since_record_ = capped_since_record;
  }
  formats::LeesEdwardsBox& box_mutable() noexcept { return box_; }

 private:
  void init();
  void observe_now() const;
  Scene scene_;
  ContactLaw law_;
  formats::LeesEdwardsBox box_;
  Grains g_;
  Contacts c_;
  std::unique_ptr<SimulationState> state_;
  mutable Observables obs_;
  mutable std::int64_t obs_step_ = -1;          // the step obs_ belongs to
  mutable std::vector<unsigned char> touched_;  // observe's scratch
  double d_max_ = 0.0;
  double alert_ = 0.0;
  double overlap_start_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t capped_total_ = 0;
  std::int64_t capped_since_record_ = 0;
  std::unique_ptr<support::WorkerTeam> team_;  // scene.threads workers, kept for the whole run
};

}  // namespace grancorr::sim
