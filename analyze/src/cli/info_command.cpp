// grancorr-analyze info FILE...: what each trajectory holds, without reading its frames.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::analyze {

namespace {

struct InfoOptions {
  std::vector<std::string> files;
  bool json = false;
};

nlohmann::json to_json(const formats::ParameterValue& v) {
  return std::visit([](const auto& x) { return nlohmann::json(x); }, v);
}

std::string human_bytes(std::uint64_t b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(b);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  return u == 0 ? fmt::format("{} B", b) : fmt::format("{:.1f} {}", v, units[u]);
}

nlohmann::json describe(const formats::TrajectoryReader& r) {
  nlohmann::json j;
  j["file"] = r.path();
  j["creator"] = r.creator();
  j["author"] = r.author();
  j["grains"] = r.grains();
  j["frames"] = r.frames();
  j["box"] = {{"Lx", r.Lx()}, {"Ly", r.Ly()}};
  j["frictional"] = r.frictional();
  if (r.frames() > 0) {
    j["step_range"] = {r.steps().front(), r.steps().back()};
    j["time_range"] = {r.times().front(), r.times().back()};
    if (auto rate = r.parameter("shear_rate")) {
      j["strain_covered"] = *rate * (r.times().back() - r.times().front());
    }
  }
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : r.parameters()) params[k] = to_json(v);
  j["parameters"] = params;
  nlohmann::json els = nlohmann::json::array();
  for (const auto& e : r.elements()) {
    els.push_back({{"path", e.path}, {"shape", e.shape}, {"type", e.type}, {"storage_bytes", e.storage_bytes}});
  }
  j["datasets"] = els;
  if (r.has(formats::Element::contacts) && r.frames() > 0) {
    std::int64_t lo = r.contact_count(0), hi = lo;
    for (std::int64_t t = 1; t < r.frames(); ++t) {
      const auto c = r.contact_count(t);
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    j["contacts"] = {{"total", r.total_contacts()},
                     {"mean_per_frame", static_cast<double>(r.total_contacts()) / static_cast<double>(r.frames())},
                     {"min_per_frame", lo},
                     {"max_per_frame", hi},
                     {"pre_solve_velocities", r.has(formats::Element::contact_velocities)}};
  }
  return j;
}

void print_text(const nlohmann::json& j) {
  std::printf("%s\n", j["file"].get<std::string>().c_str());
  std::printf("  creator      %s\n", j["creator"].get<std::string>().c_str());
  std::printf("  grains       %lld   box %.6g x %.6g   %s\n", static_cast<long long>(j["grains"].get<std::int64_t>()),
              j["box"]["Lx"].get<double>(), j["box"]["Ly"].get<double>(),
              j["frictional"].get<bool>() ? "frictional" : "frictionless");
  std::printf("  frames       %lld\n", static_cast<long long>(j["frames"].get<std::int64_t>()));
  if (j.contains("step_range")) {
    std::printf("  steps        %lld .. %lld\n", static_cast<long long>(j["step_range"][0].get<std::int64_t>()),
                static_cast<long long>(j["step_range"][1].get<std::int64_t>()));
    std::printf("  time         %.6g .. %.6g\n", j["time_range"][0].get<double>(), j["time_range"][1].get<double>());
  }
  if (j.contains("strain_covered")) std::printf("  strain       %.6g\n", j["strain_covered"].get<double>());
  if (j.contains("contacts")) {
    const auto& c = j["contacts"];
    std::printf("  contacts     %lld in all, %.1f per frame (min %lld, max %lld)%s\n",
                static_cast<long long>(c["total"].get<std::int64_t>()), c["mean_per_frame"].get<double>(),
                static_cast<long long>(c["min_per_frame"].get<std::int64_t>()),
                static_cast<long long>(c["max_per_frame"].get<std::int64_t>()),
                c["pre_solve_velocities"].get<bool>() ? ", with pre-solve velocities" : "");
  }
  std::printf("  parameters\n");
  for (const auto& [k, v] : j["parameters"].items()) {
    std::printf("    %-26s %s\n", k.c_str(), v.is_string() ? v.get<std::string>().c_str() : v.dump().c_str());
  }
  std::printf("  datasets\n");
  for (const auto& e : j["datasets"]) {
    std::string shape;
    for (const auto& s : e["shape"]) shape += (shape.empty() ? "" : " x ") + std::to_string(s.get<std::uint64_t>());
    std::printf("    %-52s %-8s [%s]  %s\n", e["path"].get<std::string>().c_str(), e["type"].get<std::string>().c_str(),
                shape.c_str(), human_bytes(e["storage_bytes"].get<std::uint64_t>()).c_str());
  }
}

}  // namespace

void add_info_command(CLI::App& app, CommandContext& /*ctx*/) {
  auto opt = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info",
                                 "Summarise trajectory files: grains, frames, steps, time and strain covered,\n"
                                 "run parameters, datasets with shapes, types and sizes, contact counts.");
  sub->add_option("files", opt->files, "Trajectory files (H5MD, grancorr layout)")->required();
  sub->add_flag("--json", opt->json, "Print the same summary as JSON (an array, one object per file)");
  sub->callback([opt] {
    // Validate every file before printing anything: bad input gives one line and no partial output.
    std::vector<nlohmann::json> out;
    for (const auto& f : opt->files) out.push_back(describe(formats::TrajectoryReader(f)));
    if (opt->json) {
      std::printf("%s\n", nlohmann::json(out).dump(2).c_str());
    } else {
      for (const auto& j : out) print_text(j);
    }
  });
}

}  // namespace grancorr::analyze
