#include "grancorr/formats/sweep_manifest.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "grancorr/formats/error.hpp"
#include "grancorr/formats/names.hpp"

namespace grancorr::formats {

namespace {

// The keys of sweep.json, named once for the writer and the reader.
constexpr const char* key_runs = "runs";
constexpr const char* key_provenance = "provenance";
constexpr const char* key_path = "path";
constexpr const char* key_nu = "nu";
constexpr const char* key_e = "e";
constexpr const char* key_mu = "mu";
constexpr const char* key_status = "status";
constexpr const char* key_message = "message";

nlohmann::json to_json(const Parameters& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : p) std::visit([&j, &k = k](const auto& x) { j[k] = x; }, v);
  return j;
}

}  // namespace

namespace {
constexpr Named<SweepRunStatus> status_names[] = {
    {"pending", SweepRunStatus::pending}, {"done", SweepRunStatus::done}, {"failed", SweepRunStatus::failed}};
}  // namespace

const char* status_name(SweepRunStatus s) { return name_of(status_names, s).data(); }

SweepRunStatus parse_sweep_status(const std::string& word) {
  if (const auto s = value_of(status_names, word)) return *s;
  throw std::invalid_argument("status '" + word + "': not one of pending, done, failed");
}

std::string sweep_manifest_to_json(const SweepManifest& m) {
  nlohmann::json runs = nlohmann::json::array();
  for (const SweepManifestRun& r : m.runs) {
    nlohmann::json j{{key_path, r.path},
                     {key_nu, r.point.nu},
                     {key_e, r.point.e},
                     {key_mu, r.point.mu},
                     {key_status, status_name(r.status)}};
    if (!r.message.empty()) j[key_message] = r.message;
    runs.push_back(std::move(j));
  }
  return nlohmann::json{{key_runs, runs}, {key_provenance, to_json(m.provenance)}}.dump(2) + "\n";
}

SweepManifest sweep_manifest_from_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(source, "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains(key_runs) || !j.at(key_runs).is_array())
    throw FormatError(source, "", "no \"runs\" array (not the sweep.json of grancorr-sim sweep)");
  SweepManifest m;
  const auto& runs = j.at(key_runs);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    const std::string where = "runs[" + std::to_string(k) + "]";
    if (!r.is_object()) throw FormatError(source, where, "not an object");
    auto text_of = [&](const char* key) {
      if (!r.contains(key) || !r.at(key).is_string())
        throw FormatError(source, where, std::string("no \"") + key + "\" string");
      return r.at(key).get<std::string>();
    };
    auto number_of = [&](const char* key) {
      if (!r.contains(key) || !r.at(key).is_number())
        throw FormatError(source, where, std::string("no \"") + key + "\" number");
      return r.at(key).get<double>();
    };
    SweepManifestRun run;
    run.path = text_of(key_path);
    run.point = {number_of(key_nu), number_of(key_e), number_of(key_mu)};
    try {
      run.status = parse_sweep_status(text_of(key_status));
    } catch (const std::invalid_argument& e) {
      throw FormatError(source, where, e.what());
    }
    if (r.contains(key_message)) run.message = text_of(key_message);
    m.runs.push_back(std::move(run));
  }
  if (j.contains(key_provenance)) {
    if (!j.at(key_provenance).is_object()) throw FormatError(source, key_provenance, "not an object");
    for (const auto& [k, v] : j.at(key_provenance).items()) {
      if (v.is_number_integer())
        m.provenance[k] = v.get<std::int64_t>();
      else if (v.is_number())
        m.provenance[k] = v.get<double>();
      else if (v.is_string())
        m.provenance[k] = v.get<std::string>();
    }
  }
  return m;
}

void write_sweep_manifest(const std::string& path, const SweepManifest& m) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << sweep_manifest_to_json(m);
    out.flush();
    if (!out) throw FormatError(tmp, "", "cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw FormatError(path, "", "cannot rename " + tmp + " into place: " + ec.message());
}

SweepManifest read_sweep_manifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(path, "", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return sweep_manifest_from_json(text.str(), path);
}

}  // namespace grancorr::formats
