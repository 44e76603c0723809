#include "grancorr/analyze/import/lammps_log.hpp"

#include <string_view>

#include "grancorr/analyze/import/dump_reader.hpp"

namespace grancorr::analyze::import {

namespace {
std::vector<std::string> split(std::string_view s) {
  std::vector<std::string> w;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) w.emplace_back(s.substr(b, i - b));
  }
  return w;
}
}  // namespace

LammpsLog read_lammps_log(const std::string& path) {
  LammpsLog log;
  TextFile f(path);
  std::string_view line;
  bool banner = false;
  while (f.next_line(line)) {
    if (!banner && (line.rfind("LAMMPS (", 0) == 0 || line.rfind("LIGGGHTS", 0) == 0)) {
      log.version = std::string(line.substr(0, line.find_last_not_of(" \r") + 1));
      banner = true;
      continue;
    }
    // A line with ${...} is followed by its substituted copy: skip the raw one. Comments go.
    if (line.find("${") != std::string_view::npos) continue;
    const std::string_view code = line.substr(0, line.find('#'));
    const auto w = split(code);
    if (w.empty()) continue;
    auto number = [&](const std::string& t, double& out) { return parse_number(t, out); };
    if (w[0] == "timestep" && w.size() >= 2) {
      number(w[1], log.time_step);
    } else if (w[0] == "units" && w.size() >= 2) {
      log.units = w[1];
    } else if (w[0] == "dimension" && w.size() >= 2) {
      log.dimension = w[1] == "2" ? 2 : 3;
    } else if (w[0] == "run" && w.size() >= 2) {
      double n = 0;
      if (number(w[1], n)) log.run_steps.push_back(static_cast<std::int64_t>(n));
    } else if (w[0] == "pair_style" && w.size() >= 2) {
      log.pair_style = std::string(code.substr(code.find_first_not_of(" \t")));
      // LAMMPS gran/hooke, gran/hooke/history, gran/hertz/history: Kn Kt gamma_n gamma_t xmu dampflag
      if (w[1].rfind("gran/", 0) == 0 && w.size() >= 7) number(w[6], log.friction);
      if (w[1].rfind("gran/hooke", 0) == 0 && w.size() >= 7) {
        number(w[2], log.stiffness);
        number(w[4], log.damping);
      }
    } else if (w[0] == "fix" && w.size() >= 4 && w[3] == "deform") {
      for (std::size_t k = 4; k + 2 < w.size(); ++k) {
        if (w[k] == "xy" && w[k + 1] == "erate") {
          number(w[k + 2], log.shear_rate);
          log.deform_line = std::string(code.substr(code.find_first_not_of(" \t")));
        }
      }
      for (std::size_t k = 4; k + 1 < w.size(); ++k)
        if (w[k] == "remap" && w[k + 1] == "v") log.remap_v = true;
    }
  }
  if (!banner) throw ImportError(path + ": not a LAMMPS or LIGGGHTS log (no 'LAMMPS (' or 'LIGGGHTS' banner)");
  return log;
}

}  // namespace grancorr::analyze::import
