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
#include "grancorr/sim/cell_list.hpp"
#include "grancorr/sim/clusters.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"
#include "grancorr/sim/observables.hpp"
#include "grancorr/sim/packing.hpp"
#include "grancorr/sim/scene.hpp"
#include "grancorr/support/worker_team.hpp"

namespace grancorr::sim {

class Simulation {
 public:
  // Validates and resolves the scene, then builds the initial state (packing.hpp).
  explicit Simulation(const Scene& scene);
  // Starts from a given state (tests, checkpoints): grains and box as given.
  Simulation(const Scene& scene, Grains grains, formats::LeesEdwardsBox box);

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
  [[nodiscard]] const Contacts& contacts() const noexcept { return c_; }
  [[nodiscard]] const Clusters& clusters() const noexcept { return cl_; }
  // The observables at the end of the last step (computed on the first call after a step).
  [[nodiscard]] const Observables& observables() const {
    if (obs_step_ != step_) observe_now();
    return obs_;
  }
  [[nodiscard]] const NeighbourList& neighbours() const noexcept { return nl_; }
  [[nodiscard]] NeighbourList& neighbours() noexcept { return nl_; }
  [[nodiscard]] std::int64_t step_count() const noexcept { return step_; }
  [[nodiscard]] double time() const noexcept { return static_cast<double>(step_) * law_.dt; }
  [[nodiscard]] double strain() const noexcept { return scene_.shear_rate * time(); }
  [[nodiscard]] std::int64_t capped_total() const noexcept { return capped_total_; }
  // Steps whose solve hit the iteration cap since the last recorded frame (mark_recorded()).
  [[nodiscard]] std::int64_t capped_steps_since_record() const noexcept { return capped_since_record_; }
  void mark_recorded() noexcept { capped_since_record_ = 0; }
  [[nodiscard]] const PackingStats& packing() const noexcept { return packing_; }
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
  NeighbourList nl_;
  Contacts c_;
  ContactScratch contact_scratch_;  // build_contacts' working memory
  Clusters cl_;
  SolveStats stats_;
  mutable Observables obs_;
  mutable std::int64_t obs_step_ = -1;        // the step obs_ belongs to
  mutable std::vector<unsigned char> touched_;  // observe's scratch
  PackingStats packing_;
  double d_max_ = 0.0;
  double alert_ = 0.0;
  double overlap_start_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t capped_total_ = 0;
  std::int64_t capped_since_record_ = 0;
  std::unique_ptr<support::WorkerTeam> team_;  // scene.threads workers, kept for the whole run
};

}  // namespace grancorr::sim
