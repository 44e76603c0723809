#include "grancorr/sim/sweep.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "grancorr/formats/trajectory_reader.hpp"

namespace grancorr::sim {

namespace {

void check_list(const std::vector<double>& v, const char* option) {
  if (v.empty()) throw std::invalid_argument(fmt::format("{}: empty list (give at least one value)", option));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw std::invalid_argument(fmt::format("{} = {}: not a finite number", option, v[i]));
    for (std::size_t j = 0; j < i; ++j)
      if (v[j] == v[i]) throw std::invalid_argument(fmt::format("{}: {} is listed twice", option, v[i]));
  }
}

// Fixed-point with at least `min_decimals`, more until the text reads back as the same double
// (17 significant digits always do).
std::string exact_fixed(double v, int min_decimals) {
  for (int d = min_decimals;; ++d) {
    std::string s = fmt::format("{:.{}f}", v, d);
    double back = 0.0;
    std::from_chars(s.data(), s.data() + s.size(), back);
    if (back == v || d >= 340) return s;
  }
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string value_text(const formats::ParameterValue& v) {
  return std::visit([](const auto& x) { return fmt::format("{}", x); }, v);
}

// Numbers compare by value whatever their stored type (the writer may store an integer-valued
// option either way); strings compare as text.
bool same_value(const formats::ParameterValue& a, const formats::ParameterValue& b) {
  auto num = [](const formats::ParameterValue& v) -> std::optional<double> {
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
    if (const auto* d = std::get_if<double>(&v)) return *d;
    return std::nullopt;
  };
  const auto x = num(a), y = num(b);
  if (x && y) return *x == *y;
  if (x || y) return false;
  return std::get<std::string>(a) == std::get<std::string>(b);
}

}  // namespace

std::vector<SweepPoint> expand_grid(const std::vector<double>& nu, const std::vector<double>& e,
                                    const std::vector<double>& mu) {
  check_list(nu, "--nu");
  check_list(e, "--e");
  check_list(mu, "--mu");
  std::vector<SweepPoint> grid;
  grid.reserve(nu.size() * e.size() * mu.size());
  for (const double a : nu)
    for (const double b : e)
      for (const double c : mu) grid.push_back({a, b, c});
  return grid;
}

std::string run_file_name(const SweepPoint& p) {
  return fmt::format("nu{}_e{}_mu{}.h5", exact_fixed(p.nu, 3), exact_fixed(p.e, 2), exact_fixed(p.mu, 2));
}

std::optional<SweepPoint> parse_run_file_name(const std::string& name) {
  // The three numbers between the fixed parts "nu", "_e", "_mu", ".h5"; the canonical-spelling
  // check at the end rejects every other text (exponents, signs, "nan", extra digits).
  const std::string_view s(name);
  if (!s.starts_with("nu") || !s.ends_with(".h5")) return std::nullopt;
  const auto e_at = s.find("_e", 2);
  const auto mu_at = e_at == std::string_view::npos ? e_at : s.find("_mu", e_at + 2);
  if (mu_at == std::string_view::npos || mu_at + 3 > s.size() - 3) return std::nullopt;
  const auto nu = parse_number(std::string(s.substr(2, e_at - 2)));
  const auto e = parse_number(std::string(s.substr(e_at + 2, mu_at - e_at - 2)));
  const auto mu = parse_number(std::string(s.substr(mu_at + 3, s.size() - 3 - (mu_at + 3))));
  if (!nu || !e || !mu || !std::isfinite(*nu) || !std::isfinite(*e) || !std::isfinite(*mu)) return std::nullopt;
  const SweepPoint p{*nu, *e, *mu};
  // Only the canonical spelling names a run ("nu0.8000_..." would be a second name for nu0.800).
  if (run_file_name(p) != name) return std::nullopt;
  return p;
}

std::vector<std::size_t> runs_of_rank(std::size_t n_runs, int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size)
    throw std::invalid_argument(fmt::format("rank {} of {}: not a valid MPI rank", rank, size));
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(rank); i < n_runs; i += static_cast<std::size_t>(size))
    mine.push_back(i);
  return mine;
}

std::optional<std::string> check_run_file(const std::string& path, const formats::Parameters& expected,
                                          std::int64_t frames) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    const formats::TrajectoryReader r(path);
    if (r.frames() != frames)
      return fmt::format("{}: holds {} frames, this sweep asks for {}", path, r.frames(), frames);
    const auto& have = r.parameters();
    for (const auto& [key, value] : expected) {
      const auto it = have.find(key);
      if (it == have.end()) return fmt::format("{}: has no parameter {}", path, key);
      if (!same_value(it->second, value))
        return fmt::format("{}: {} = {}, this sweep asks for {}", path, key, value_text(it->second), value_text(value));
    }
  } catch (const std::exception& e) {
    return fmt::format("{}: not a readable run ({})", path, e.what());
  }
  return std::string();
}

}  // namespace grancorr::sim
