#include "grancorr/analyze/batch/manifest.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace grancorr::analyze {

namespace {

std::string resolve(const std::filesystem::path& dir, const std::string& p) {
  const std::filesystem::path q(p);
  return (q.is_absolute() ? q : dir / q).lexically_normal().string();
}

double optional_number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j[key].is_number()) throw std::runtime_error(where + ": \"" + key + "\" is not a number");
  return j[key].get<double>();
}

}  // namespace

std::vector<ManifestEntry> read_manifest(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("--manifest " + file + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto dir = std::filesystem::path(file).parent_path();
  std::vector<ManifestEntry> out;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("--manifest " + file + ": not valid JSON: " + e.what());
    }
    if (!j.contains("runs") || !j["runs"].is_array())
      throw std::runtime_error("--manifest " + file + ": no \"runs\" array (expected the sweep.json of grancorr-sim sweep)");
    for (std::size_t k = 0; k < j["runs"].size(); ++k) {
      const auto& r = j["runs"][k];
      const std::string where = "--manifest " + file + ": runs[" + std::to_string(k) + "]";
      if (!r.is_object() || !r.contains("path") || !r["path"].is_string())
        throw std::runtime_error(where + ": no \"path\" string");
      ManifestEntry m;
      m.path = resolve(dir, r["path"].get<std::string>());
      if (r.contains("status")) {
        if (!r["status"].is_string()) throw std::runtime_error(where + ": \"status\" is not a string");
        m.sweep_status = r["status"].get<std::string>();
      }
      m.nu = optional_number(r, "nu", where);
      m.e = optional_number(r, "e", where);
      m.mu = optional_number(r, "mu", where);
      out.push_back(m);
    }
    return out;
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
    if (a == std::string::npos) continue;
    ManifestEntry m;
    m.path = resolve(dir, line.substr(a, b - a + 1));
    out.push_back(m);
  }
  return out;
}

}  // namespace grancorr::analyze
