#include "command_support.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

formats::Provenance make_provenance(const std::string& analysis, const std::string& command_line,
                                    const nlohmann::json& options, const std::vector<std::string>& inputs) {
  formats::Provenance p;
  p.analysis = analysis;
  p.command_line = command_line;
  p.options_json = options.dump();
  for (const auto& file : inputs) p.inputs.push_back(formats::InputIdentity::of(file));
  return p;
}

void check_pooled_runs(const FrameSource& src, bool allow_mixed_states) {
  struct Seen {
    dev_t dev = 0;
    ino_t ino = 0;
    std::vector<double> first_position;
  };
  std::vector<Seen> seen;
  const formats::TrajectoryReader& first = src.run(0);
  for (std::size_t r = 0; r < src.runs(); ++r) {
    const formats::TrajectoryReader& t = src.run(r);
    const std::string& path = t.path();
    Seen s;
    if (struct stat st{}; ::stat(path.c_str(), &st) == 0) {
      s.dev = st.st_dev;
      s.ino = st.st_ino;
    }
    if (t.frames() > 0) s.first_position = t.position(0);
    for (std::size_t q = 0; q < seen.size(); ++q) {
      const Seen& o = seen[q];
      const formats::TrajectoryReader& other = src.run(q);
      if (o.dev == s.dev && o.ino == s.ino)
        throw std::invalid_argument(
            fmt::format("{} and {} are the same file: pooling it twice counts its frames twice", other.path(), path));
      if (!t.steps().empty() && other.steps() == t.steps() && o.first_position == s.first_position)
        throw std::invalid_argument(fmt::format(
            "{} and {} hold the same run (the same steps and positions): pooling a copy counts its frames twice",
            other.path(), path));
    }
    seen.push_back(std::move(s));
    if (r == 0 || allow_mixed_states) continue;
    const auto state = [&](const formats::TrajectoryReader& run, const char* name) {
      return std::string(name) == "grain_count" ? std::optional<double>(static_cast<double>(run.grains()))
                                                : run.parameter(name);
    };
    for (const char* name :
         {"packing_fraction", "restitution_normal", "friction", "grain_count", "diameter_halfwidth"}) {
      // One configuration stores the same doubles; 1e-12 relative only forgives a last-bit rounding.
      const auto a = state(first, name), b = state(t, name);
      if (a && b && std::abs(*a - *b) > 1e-12 * std::max(std::abs(*a), std::abs(*b)))
        throw std::invalid_argument(
            fmt::format("{} and {} are runs of different states ({} {:g} and {:g}): pass --allow-mixed-states to pool "
                        "them anyway",
                        first.path(), path, name, *a, *b));
    }
  }
}

}  // namespace grancorr::analyze
