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
  // The early-impact error of the discrete law is of order dt·|u| per collision (docs/physics.md):
  // keep dt·√T ≲ 3·10⁻³ σ. √T/(γ̇σ) grows roughly like 1/ν and 1/√(1 − e²) in a dilute sheared
  // gas (docs/references.md#kinetic-theory-of-inelastic-hard-discs), hence the factors; without shear, the initial
  // temperature sets the scale.
  const double e2 = std::max(1.0 - s.restitution_normal * s.restitution_normal, 0.05);
  const double dilute = std::min(1.0, s.packing_fraction / 0.5) * std::sqrt(e2 / 0.75);
  if (s.shear_rate > 0.0) return 2e-3 * dilute / s.shear_rate;
  const double T0 = s.initial_temperature.value_or(0.1 * s.diameter_mean * s.diameter_mean);
  return 2e-3 * s.diameter_mean / std::sqrt(T0) * std::min(1.0, s.packing_fraction / 0.5);
}

Scene resolved(Scene s) {
  if (!s.initial_temperature) {
    const double scale = s.shear_rate > 0.0 ? s.shear_rate * s.diameter_mean : s.diameter_mean;
    s.initial_temperature = 0.1 * scale * scale;
  }
  if (!s.time_step) s.time_step = default_time_step(s);
  if (!s.skin) s.skin = 0.3 * s.diameter_mean;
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
          k.str() != "relaxation" && k.str() != "compliance")
        bad(fmt::format("scene TOML: unknown key 'solver.{}'", k.str()));
    }
    take(*sol, "tolerance", s.solver.tolerance);
    take(*sol, "max_iterations", s.solver.max_iterations);
    take(*sol, "overlap_tolerance", s.solver.overlap_tolerance);
    take(*sol, "relaxation", s.solver.relaxation);
    take(*sol, "compliance", s.solver.compliance);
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
      "compliance = {:.17g}\n",
      s.grains, s.packing_fraction, s.diameter_mean, s.diameter_halfwidth, s.restitution_normal,
      s.restitution_tangential, s.friction, s.shear_rate, *s.time_step, s.seed, *s.initial_temperature, *s.skin,
      s.threads, s.solver.tolerance, s.solver.max_iterations, s.solver.overlap_tolerance, s.solver.relaxation,
      s.solver.compliance);
}

}  // namespace grancorr::sim
