#include "grancorr/analyze/batch/batch_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unistd.h>

#include "grancorr/formats/results/batch_results.hpp"

namespace grancorr::analyze {

BatchDerived derive_across_runs(const std::vector<BatchRow>& rows) {
  std::vector<StatePoint> points;
  for (const auto& r : rows) {
    if (r.status != "ok") continue;
    StatePoint p;
    p.e = r.get("e");
    p.mu = r.get("mu");
    p.nu = r.get("nu");
    p.xi_ratio = r.get("xi_ratio");
    p.xi_ratio_err = r.get("xi_ratio_err");
    p.xi = r.get("xi_integral_ratio");
    p.xi_err = r.get("xi_integral_ratio_err");
    if (!std::isfinite(p.e) || !std::isfinite(p.nu)) continue;
    if (!std::isfinite(p.mu)) p.mu = 0;  // frictionless runs may not record μ
    points.push_back(p);
  }
  BatchDerived d;
  for (const auto& g : group_by_e_mu(points)) {
    d.nu_bc.push_back(transition_crossing(g, 1.25));
    d.nu_c.push_back(divergence_fit(g));
  }
  return d;
}

TablePaths table_paths(const std::string& output) {
  std::string stem = output;
  for (const char* ext : {".h5", ".csv", ".json"})
    if (stem.size() > std::string(ext).size() && stem.ends_with(ext)) {
      stem.resize(stem.size() - std::string(ext).size());
      break;
    }
  return {stem + ".h5", stem + ".csv", stem + ".json"};
}

namespace {

// NaN and infinities are not JSON numbers: null.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Shortest text that reads back as the same double (0.2, not 0.20000000000000001).
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "NaN"; }

// Writes `text` to a temporary file beside `path`, then renames it into place.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temp, ec);
      throw std::runtime_error(path + ": cannot write the table");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw std::runtime_error(path + ": cannot rename the temporary file into place");
  }
}

std::string csv_text(const std::vector<BatchRow>& rows) {
  std::string out;
  bool first = true;
  for (const auto& c : formats::batch_string_columns()) out += (first ? "" : ",") + c, first = false;
  for (const auto& c : formats::batch_float_columns()) out += "," + c;
  out += '\n';
  for (const auto& r : rows) {
    out += csv_field(r.path) + "," + csv_field(r.status) + "," + csv_field(r.error) + "," + csv_field(r.regime);
    for (double v : r.values) out += "," + csv_number(v);
    out += '\n';
  }
  return out;
}

nlohmann::json derived_json(const BatchDerived& d) {
  nlohmann::json bc = nlohmann::json::array(), c = nlohmann::json::array();
  for (const auto& t : d.nu_bc)
    bc.push_back({{"e", t.e},
                  {"mu", t.mu},
                  {"nu_bc", num(t.nu_bc)},
                  {"nu_bc_err", num(t.nu_bc_err)},
                  {"points", t.points},
                  {"crossings", t.crossings}});
  for (const auto& f : d.nu_c)
    c.push_back({{"e", f.e},
                 {"mu", f.mu},
                 {"nu_c", num(f.nu_c)},
                 {"nu_c_err", num(f.nu_c_err)},
                 {"alpha", num(f.alpha)},
                 {"alpha_err", num(f.alpha_err)},
                 {"chi2", num(f.chi2)},
                 {"chi2_dof", num(f.chi2_dof)},
                 {"points", f.points},
                 {"note", f.note}});
  return {{"nu_bc", bc}, {"nu_c", c}};
}

std::string json_text(const std::vector<BatchRow>& rows, const BatchDerived& d,
                      const std::vector<std::pair<std::string, std::string>>& notes) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json j = {{"path", r.path}, {"status", r.status}, {"error", r.error}, {"regime", r.regime}};
    for (std::size_t k = 0; k < r.values.size(); ++k) j[formats::batch_float_columns()[k]] = num(r.values[k]);
    runs.push_back(j);
  }
  nlohmann::json top = {{"runs", runs}, {"derived", derived_json(d)}};
  for (const auto& [k, v] : notes) top[k] = v;
  return top.dump(2) + "\n";
}

}  // namespace

void write_batch_table(const TablePaths& paths, const std::vector<BatchRow>& rows, const BatchDerived& derived,
                       const formats::Provenance& provenance,
                       const std::vector<std::pair<std::string, std::string>>& notes) {
  const std::string csv = csv_text(rows), json = json_text(rows, derived, notes);
  {
    formats::BatchResults t;
    for (const auto& r : rows) t.runs.push_back({r.path, r.status, r.error, r.regime, r.values});
    for (const auto& x : derived.nu_bc) t.nu_bc.push_back({x.e, x.mu, x.nu_bc, x.nu_bc_err});
    for (const auto& x : derived.nu_c)
      t.nu_c.push_back({x.e, x.mu, x.nu_c, x.nu_c_err, x.alpha, x.alpha_err, x.chi2_dof, x.note});
    t.info = notes;
    formats::ResultsWriter w(paths.h5, formats::ResultsWriter::Mode::create);
    formats::write(w, provenance, t);
    w.commit();
  }
  write_atomically(paths.csv, csv);
  write_atomically(paths.json, json);
}

}  // namespace grancorr::analyze
