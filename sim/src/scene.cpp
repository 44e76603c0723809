#include "grancorr/sim/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

namespace grancorr::sim {

namespace {
[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

// default_time_step: (1 − e²)/0.75 below which dt falls as (1 − e²)^{3/2} instead of √(1 − e²)
// (e ≈ 0.79), and the near-jamming factor. The rigid model shear-jams at ν ≈ 0.835 for μ = 0 and
// ≈ 0.80 for μ = 0.5 with these grains (docs/physics.md#limits-of-the-model); dt falls linearly
// from ν = 0.80 (μ = 0; 0.76 at μ ≥ 0.5, linear in μ between) by 1 per kJamWidth of ν, down to
// kJamFloor.
constexpr double kElasticKnee = 0.5;
// γ̇·dt at 0.5 ≤ ν ≤ 0.80 and e ≤ 0.5: 10⁻³, half the former 2·10⁻³, whose T, p or τ were 2.7–6 %
// off their dt → 0 limit in dense flows at e = 0 (ν = 0.8) and e = 0.75 (ν = 0.77).
constexpr double kStrainPerStep = 1e-3;
constexpr double kJamWidth = 0.04, kJamFloor = 0.25;
// Dense and nearly elastic (ν ≥ 0.7, e > 0.79): the factor min(1, q/0.5) is raised to the power
// 1 + 2·clamp((ν − 0.7)/0.1, 0, 1), floored at kDenseElasticFloor of the dilute rule's dt: at ν = 0.8,
// e = 0.9 a quarter of it. Measured there (2026-12-21): T −5 to −9 % at the former 2.55·10⁻⁴, within
// 2 % at 6.4·10⁻⁵; at ν = 0.7 the former dt was within 1 %.
constexpr double kDenseElasticFloor = 0.25;
double dense_elastic_factor(const Scene& s, double q) {
  const double w = std::clamp((s.packing_fraction - 0.7) / 0.1, 0.0, 1.0);
  return std::max(kDenseElasticFloor, std::pow(std::min(1.0, q / kElasticKnee), 2.0 * w));
}
double jamming_factor(const Scene& s) {
  const double start = 0.80 - 0.04 * std::min(1.0, s.friction / 0.5);  // exactly 0.8 at μ = 0
  if (s.packing_fraction <= start) return 1.0;
  return std::max(kJamFloor, 1.0 - (s.packing_fraction - start) / kJamWidth);
}
}  // namespace

void validate(const Scene& s) {
  if (s.grains < 2) bad(fmt::format("grains = {}: need at least 2", s.grains));
  // Contact pairs are 32-bit grain indices in the file (formats/FORMAT.md).
  if (s.grains > std::numeric_limits<std::int32_t>::max())
    bad(fmt::format("grains = {}: at most {} (32-bit grain indices)", s.grains,
                    std::numeric_limits<std::int32_t>::max()));
  if (!(s.packing_fraction > 0.0) || !(s.packing_fraction <= 0.84))
    bad(fmt::format("packing_fraction = {}: must be in (0, 0.84]", s.packing_fraction));
  if (!(s.diameter_mean > 0.0) || !std::isfinite(s.diameter_mean))
    bad(fmt::format("diameter_mean = {}: must be > 0", s.diameter_mean));
  if (!(s.diameter_halfwidth >= 0.0) || !(s.diameter_halfwidth < s.diameter_mean))
    bad(fmt::format("diameter_halfwidth = {}: must be in [0, diameter_mean)", s.diameter_halfwidth));
  if (!(s.restitution_normal >= 0.0) || !(s.restitution_normal <= 1.0))
    bad(fmt::format("restitution_normal = {}: must be in [0, 1]", s.restitution_normal));
  if (!(s.restitution_tangential >= -1.0) || !(s.restitution_tangential <= 1.0))
    bad(fmt::format("restitution_tangential = {}: must be in [-1, 1]", s.restitution_tangential));
  if (!(s.friction >= 0.0) || !std::isfinite(s.friction)) bad(fmt::format("friction = {}: must be >= 0", s.friction));
  if (!(s.shear_rate >= 0.0) || !std::isfinite(s.shear_rate))
    bad(fmt::format("shear_rate = {}: must be >= 0", s.shear_rate));
  if (s.time_step && (!(*s.time_step > 0.0) || !std::isfinite(*s.time_step)))
    bad(fmt::format("time_step = {}: must be > 0", *s.time_step));
  if (s.initial_temperature && (!(*s.initial_temperature >= 0.0) || !std::isfinite(*s.initial_temperature)))
    bad(fmt::format("initial_temperature = {}: must be >= 0", *s.initial_temperature));
  if (!s.time_step && s.shear_rate == 0.0 && !(s.initial_temperature.value_or(1.0) > 0.0))
    bad("time_step: must be given when shear_rate = 0 and initial_temperature = 0");
  if (s.skin && (!(*s.skin > 0.0) || !std::isfinite(*s.skin))) bad(fmt::format("skin = {}: must be > 0", *s.skin));
  if (s.threads < 1 || s.threads > 64) bad(fmt::format("threads = {}: must be in [1, 64]", s.threads));
  if (!(s.solver.tolerance > 0.0) || !(s.solver.tolerance < 1.0))
    bad(fmt::format("solver.tolerance = {}: must be in (0, 1)", s.solver.tolerance));
  if (!(s.solver.overlap_tolerance > 0.0) || !(s.solver.overlap_tolerance < 1.0))
    bad(fmt::format("solver.overlap_tolerance = {}: must be in (0, 1) (a fraction of sigma)",
                    s.solver.overlap_tolerance));
  if (!(s.solver.relaxation > 0.0) || !(s.solver.relaxation < 2.0))
    bad(fmt::format("solver.relaxation = {}: must be in (0, 2)", s.solver.relaxation));
  if (!(s.solver.compliance >= 0.0) || !(s.solver.compliance <= 1.0))
    bad(fmt::format("solver.compliance = {}: must be in [0, 1]", s.solver.compliance));
  if (s.solver.max_iterations < 1)
    bad(fmt::format("solver.max_iterations = {}: must be >= 1", s.solver.max_iterations));
}

double default_time_step(const Scene& s) {
  // Chosen by measurement so that T, p and τ are within 2 % of their dt → 0 limit across the
  // paper's state diagram (docs/physics.md#defaults-and-why, docs/measurements/sim-accuracy.md).
  // The early-impact error of the law is O(dt·|u|) per collision; in a dilute gas it moves T and p
  // by ∝ dt√T/(σ(1 − e²)) (the steady T of a nearly elastic gas is as sensitive as 1/(1 − e²) to
  // the dissipation), and √T/(γ̇σ) grows like 1/ν and 1/√(1 − e²)
  // (docs/references.md#kinetic-theory-of-inelastic-hard-discs): hence dt ∝ ν below ν = 0.5 and
  // ∝ √(1 − e²) for 0.5 ≤ e ≤ 0.79, ∝ (1 − e²)^{3/2} above. Near shear jamming the impulses of the
  // force network grow and the error with them: jamming_factor() above.
  const double e = s.restitution_normal;
  const double q = std::max(1.0 - e * e, 0.05) / 0.75;
  const double dilute = std::min(1.0, s.packing_fraction / 0.5);
  // √q is capped at 1 (e < 0.5 no longer gets a larger dt): in dense flows T hardly falls with
  // e (ν = 0.8: T = 1.97 at e = 0, 2.07 at e = 0.5) and the T error at e = 0 was the largest.
  const double extra = std::min(1.0, q / kElasticKnee) * dense_elastic_factor(s, q) * jamming_factor(s);
  if (s.shear_rate > 0.0) return kStrainPerStep * (dilute * std::sqrt(std::min(q, 1.0))) * extra / s.shear_rate;
  const double T0 = s.initial_temperature.value_or(0.1 * s.diameter_mean * s.diameter_mean);
  return 2e-3 * s.diameter_mean / std::sqrt(T0) * dilute;  // not measured here: the former rule
}

Scene resolved(Scene s) {
  if (!s.initial_temperature) {
    const double scale = s.shear_rate > 0.0 ? s.shear_rate * s.diameter_mean : s.diameter_mean;
    s.initial_temperature = 0.1 * scale * scale;
  }
  if (!s.time_step) s.time_step = default_time_step(s);
  if (!s.skin) s.skin = 0.3 * s.diameter_mean;
  if (s.solver.method == SolverMethod::automatic)  // the measured winner per law (scene.hpp)
    s.solver.method = s.friction > 0.0 ? SolverMethod::nncg : SolverMethod::pgs;
  return s;
}

namespace {
template <class T>
void take(const toml::table& t, const char* key, T& out);
template <class T>
void take(const toml::table& t, const char* key, std::optional<T>& out) {
  T v{};
  if (t.get(key)) {
    take(t, key, v);
    out = v;
  }
}
template <class T>
void take(const toml::table& t, const char* key, T& out) {
  const toml::node* n = t.get(key);
  if (!n) return;
  if constexpr (std::is_same_v<T, double>) {
    if (auto v = n->value<double>()) {
      out = *v;
      return;
    }
  } else {
    if (auto v = n->value<std::int64_t>()) {
      if constexpr (std::is_same_v<T, std::uint64_t>) {
        if (*v < 0) bad(fmt::format("{} = {}: must be >= 0", key, *v));
      }
      out = static_cast<T>(*v);
      return;
    }
  }
  bad(fmt::format("scene key '{}' has the wrong type", key));
}
}  // namespace

const char* solver_method_name(SolverMethod m) noexcept {
  return m == SolverMethod::nncg ? "nncg" : m == SolverMethod::pgs ? "pgs" : "auto";
}

SolverMethod solver_method_from_name(const std::string& name) {
  if (name == "auto") return SolverMethod::automatic;
  if (name == "pgs") return SolverMethod::pgs;
  if (name == "nncg") return SolverMethod::nncg;
  bad(fmt::format("solver.method = '{}': must be auto, pgs or nncg", name));
}

Scene scene_from_toml(const std::string& text, Scene s) {
  toml::table t;
  try {
    t = toml::parse(text);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "scene TOML: " << e.description() << " (line " << e.source().begin.line << ")";
    bad(os.str());
  }
  static const char* known[] = {"grains",
                                "packing_fraction",
                                "diameter_mean",
                                "diameter_halfwidth",
                                "restitution_normal",
                                "restitution_tangential",
                                "friction",
                                "shear_rate",
                                "time_step",
                                "seed",
                                "initial_temperature",
                                "skin",
                                "threads",
                                "solver"};
  for (const auto& [k, v] : t) {
    if (std::find_if(std::begin(known), std::end(known), [&](const char* n) { return k.str() == n; }) ==
        std::end(known))
      bad(fmt::format("scene TOML: unknown key '{}'", k.str()));
  }
  take(t, "grains", s.grains);
  take(t, "packing_fraction", s.packing_fraction);
  take(t, "diameter_mean", s.diameter_mean);
  take(t, "diameter_halfwidth", s.diameter_halfwidth);
  take(t, "restitution_normal", s.restitution_normal);
  take(t, "restitution_tangential", s.restitution_tangential);
  take(t, "friction", s.friction);
  take(t, "shear_rate", s.shear_rate);
  take(t, "time_step", s.time_step);
  take(t, "seed", s.seed);
  take(t, "initial_temperature", s.initial_temperature);
  take(t, "skin", s.skin);
  take(t, "threads", s.threads);
  if (const toml::table* sol = t["solver"].as_table()) {
    for (const auto& [k, v] : *sol) {
      if (k.str() != "tolerance" && k.str() != "max_iterations" && k.str() != "overlap_tolerance" &&
          k.str() != "relaxation" && k.str() != "compliance" && k.str() != "method")
        bad(fmt::format("scene TOML: unknown key 'solver.{}'", k.str()));
    }
    take(*sol, "tolerance", s.solver.tolerance);
    take(*sol, "max_iterations", s.solver.max_iterations);
    take(*sol, "overlap_tolerance", s.solver.overlap_tolerance);
    take(*sol, "relaxation", s.solver.relaxation);
    take(*sol, "compliance", s.solver.compliance);
    if (const toml::node* m = sol->get("method")) {  // absent (older scenes and checkpoints): pgs
      const auto name = m->value<std::string>();
      if (!name) bad("scene key 'solver.method' has the wrong type (a string: auto, pgs or nncg)");
      s.solver.method = solver_method_from_name(*name);
    }
  } else if (t.contains("solver")) {
    bad("scene TOML: 'solver' must be a table");
  }
  return s;
}

Scene scene_from_toml_file(const std::string& path, Scene base) {
  // A directory opens as a stream that reads nothing, which would be the default scene.
  if (std::filesystem::is_directory(path)) bad(fmt::format("{}: is a directory, not a scene file", path));
  std::ifstream in(path);
  if (!in) bad(fmt::format("{}: cannot read the scene file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return scene_from_toml(ss.str(), base);
  } catch (const std::invalid_argument& e) {
    bad(fmt::format("{}: {}", path, e.what()));
  }
}

std::string scene_to_toml(const Scene& in) {
  const Scene s = resolved(in);
  return fmt::format(
      "grains = {}\npacking_fraction = {:.17g}\ndiameter_mean = {:.17g}\ndiameter_halfwidth = {:.17g}\n"
      "restitution_normal = {:.17g}\nrestitution_tangential = {:.17g}\nfriction = {:.17g}\n"
      "shear_rate = {:.17g}\ntime_step = {:.17g}\nseed = {}\ninitial_temperature = {:.17g}\nskin = {:.17g}\n"
      "threads = {}\n[solver]\ntolerance = {:.17g}\nmax_iterations = {}\noverlap_tolerance = {:.17g}\nrelaxation = "
      "{:.17g}\n"
      "compliance = {:.17g}\nmethod = \"{}\"\n",
      s.grains, s.packing_fraction, s.diameter_mean, s.diameter_halfwidth, s.restitution_normal,
      s.restitution_tangential, s.friction, s.shear_rate, *s.time_step, s.seed, *s.initial_temperature, *s.skin,
      s.threads, s.solver.tolerance, s.solver.max_iterations, s.solver.overlap_tolerance, s.solver.relaxation,
      s.solver.compliance, solver_method_name(s.solver.method));
}

}  // namespace grancorr::sim
