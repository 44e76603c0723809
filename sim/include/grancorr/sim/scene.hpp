#pragma once
// Scene parameters of a simulation: everything that defines the physics and the numerics of a run,
// with its validation and the embedded default scene. Units: lengths in the unit of σ's number
// (σ = 1.4 by default), time in 1/γ̇ (γ̇ = 1 by default), mass from an area density of 1
// (m = π d²/4), so stresses are force per length.
#include <cstdint>
#include <optional>
#include <string>

namespace grancorr::sim {

// The iteration of a cluster's solve (docs/physics.md, "Acceleration"): pgs, the over-relaxed
// projected Gauss–Seidel sweeps alone; nncg, the same sweeps with a nonsmooth nonlinear
// conjugate-gradient momentum between them (Silcowitz, Niebe & Erleben 2010), restarted when the
// sweep's change grows. Both stop by the same rule at the same fixed points. automatic (the
// default, "auto") is resolved with the scene (resolved()): nncg with friction, where it measured
// 3.2× fewer sweeps and 2× less CPU; pgs without, where the over-relaxed sweeps need fewer sweeps
// than nncg (which diverges with ω > 1) and cost less (docs/measurements/solver.md).
enum class SolverMethod { automatic, pgs, nncg };
[[nodiscard]] const char* solver_method_name(SolverMethod m) noexcept;
// Throws std::invalid_argument naming the text when it is not "auto", "pgs" or "nncg".
[[nodiscard]] SolverMethod solver_method_from_name(const std::string& name);

struct SolverSettings {
  // Relative tolerance of the Gauss–Seidel stopping rule: the quadratic mean of the per-sweep
  // impulse change must be ≤ tolerance × mean impulse and its maximum ≤ 16 × tolerance × mean
  // impulse (LMGC90's 'QM/16'), confirmed by a final full residual of the same size.
  double tolerance = 1e-6;
  std::int64_t max_iterations = 2000;  // sweeps per cluster per step; a capped solve is counted
  // Largest overlap a converged solve may leave at the end of the step, predicted from the
  // linearised gap g + dt u_n, as a fraction of σ. The impulse criterion alone is relative to
  // the mean impulse, which near jamming is dominated by self-stress (forces ≫ momentum change):
  // its allowed velocity error then grows with the pressure and lets overlaps grow step after step
  // (docs/physics.md, "dense flows"). This geometric bound caps that error independently.
  double overlap_tolerance = 1e-4;
  // Over-relaxation ω ∈ (0, 2) of the frictionless sweeps (projected SOR):
  // P_n ← max(0, P_n + ω (τ_n − u_n)/W_nn). Its fixed points are those of ω = 1 (P_n > 0 ⇒
  // u_n = τ_n; P_n = 0 ⇒ u_n ≥ τ_n), so the converged impulses are the same; the stopping rule's
  // final residual is that of the exact local solves. ω = 1.6 cut the sweeps per step 3.2× at
  // ν = 0.8 and 3.7× at ν = 0.83 (docs/physics.md, "Over-relaxation"); ω = 1 is plain
  // Gauss–Seidel, bit for bit. Frictional clusters keep the exact 2D local solve (ω unused).
  double relaxation = 1.6;
  // Contact compliance η ≥ 0 (dimensionless; 0 = perfectly rigid, the default). With η > 0 the
  // non-penetration (gap) part of the normal law becomes u⁺_n + η W_nn P_n ≥ −g/dt: a contact may
  // end the step overlapping by η W_nn dt P_n, i.e. a stiffness k = 1/(η W_nn dt²) that grows as
  // dt shrinks (the rigid model is the limit dt → 0 at fixed η, and every trajectory keeps the
  // Bagnold scaling bit for bit). The impact part (−e u⁻_n) stays rigid, so an isolated collision
  // still obeys Eq. 1 exactly. Why: above the rigid model's shear-jamming point (ν ≈ 0.837 for
  // μ = 0, ≈ 0.80 for μ = 0.5 with these grains) a constant-volume rigid step has no solution and
  // the impulses grow without bound; η makes every step's problem strictly monotone and solvable
  // (docs/physics.md, "Compliance").
  double compliance = 0.0;
  SolverMethod method = SolverMethod::automatic;
};

struct Scene {
  std::int64_t grains = 2500;              // N
  double packing_fraction = 0.8;           // ν = Σ π d²/4 / (Lx Ly)
  double diameter_mean = 1.4;              // σ
  double diameter_halfwidth = 0.26 * 1.4;  // Δ: diameters uniform in [σ − Δ, σ + Δ]
  double restitution_normal = 0.5;         // e ∈ [0, 1]
  double restitution_tangential = 0.0;     // e_t ∈ [−1, 1]
  double friction = 0.0;                   // μ ≥ 0
  double shear_rate = 1.0;                 // γ̇ ≥ 0 (flow along x, gradient along y)
  std::optional<double> time_step;         // dt > 0; unset: default_time_step()
  std::uint64_t seed = 1;
  std::optional<double> initial_temperature;  // T0 ≥ 0 of the initial Maxwellian; unset: (γ̇σ)²/10
  std::optional<double> skin;                 // Verlet-list skin > 0; unset: 0.3 σ
  int threads = 1;                            // worker threads (results depend only on the count)
  SolverSettings solver;
};

// Throws std::invalid_argument with one line naming the parameter, its value and the allowed range.
void validate(const Scene& s);

// dt used when time_step is unset: a strain γ̇·dt of 10⁻³ per step at 0.5 ≤ ν ≤ 0.8 and e ≤ 0.5,
// times min(1, ν/0.5)·√min(q, 1)·min(1, q/0.5), q = max(1 − e², 0.05)/0.75 (smaller in dilute or
// nearly elastic flows, which are hotter and more sensitive), times a near-jamming factor (1 up to
// ν = 0.80 − 0.04·min(1, μ/0.5), then falling by 1 per 0.04 of ν to 0.25). Without shear,
// 2·10⁻³ σ/√T0 · min(1, ν/0.5). Chosen so that T, p, τ are within 2 % of their dt → 0 limit where
// that was measured (docs/physics.md#defaults-and-why); not a stability limit.
double default_time_step(const Scene& s);

// Fills the unset derived values (time_step, initial_temperature, skin) of a validated scene.
Scene resolved(Scene s);

// Reads a scene from TOML (keys as in Scene, solver settings in a [solver] table); unknown keys
// are an error (a typo must not silently run the default). Throws std::invalid_argument.
Scene scene_from_toml(const std::string& text, Scene base = {});
Scene scene_from_toml_file(const std::string& path, Scene base = {});
std::string scene_to_toml(const Scene& s);

}  // namespace grancorr::sim
