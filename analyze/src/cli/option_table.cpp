#include "option_table.hpp"

#include <fmt/format.h>

#include <exception>

namespace grancorr::analyze {

std::string provenance_key(const std::string& names, bool switch_off) {
  std::vector<std::string> list;
  for (std::size_t pos = 0; pos <= names.size();) {
    const std::size_t comma = std::min(names.find(',', pos), names.size());
    list.push_back(names.substr(pos, comma - pos));
    pos = comma + 1;
  }
  std::string name = list.front();
  for (const auto& n : list)
    if (n.rfind("--", 0) == 0) {
      name = n;
      break;
    }
  name.erase(0, name.find_first_not_of('-'));
  std::vector<std::string> words;  // the name's words, split at '-'
  for (std::size_t pos = 0; pos <= name.size();) {
    const std::size_t dash = std::min(name.find('-', pos), name.size());
    if (const auto w = name.substr(pos, dash - pos); !(switch_off && w == "no")) words.push_back(w);
    pos = dash + 1;
  }
  std::string key;
  for (const auto& w : words) key += (key.empty() ? "" : "_") + w;
  return key;
}

namespace {

// The text as a finite double, or the reason why not.
std::string read_finite(const std::string& text, double& v) {
  if (!CLI::detail::lexical_cast(text, v)) return "expected a number, not '" + text + "'";
  if (!std::isfinite(v)) return "expected a finite number, not '" + text + "'";
  return "";
}

}  // namespace

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0;
        return read_finite(text, v);
      },
      "");
}

CLI::Validator at_least(double min) {
  return CLI::Validator(
      [min](std::string& text) {
        double v = 0;
        if (auto e = read_finite(text, v); !e.empty()) return e;
        return v >= min ? std::string() : fmt::format("must be >= {:g}, not {}", min, text);
      },
      min == 0.0 ? std::string("NONNEGATIVE") : fmt::format("AT LEAST {:g}", min));
}

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0;
        if (auto e = read_finite(text, v); !e.empty()) return e;
        return v > 0 ? std::string() : fmt::format("must be > 0, not {}", text);
      },
      "POSITIVE");
}

CLI::Validator in_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) {
        double v = 0;
        if (auto e = read_finite(text, v); !e.empty()) return e;
        return v >= lo && v <= hi ? std::string() : fmt::format("must be in [{:g}, {:g}], not {}", lo, hi, text);
      },
      fmt::format("IN [{:g}, {:g}]", lo, hi));
}

CLI::Validator positive_or_path() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return std::string();  // a path
        return v > 0 && std::isfinite(v) ? std::string() : "must be a positive length (or a file), not " + text;
      },
      "");
}

CLI::Validator one_of(const std::vector<std::string>& words) { return CLI::IsMember(words); }

CLI::Validator parsed_by(std::function<void(const std::string&)> parse, std::string description) {
  return CLI::Validator(
      [parse = std::move(parse)](std::string& text) {
        try {
          parse(text);
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      std::move(description));
}

}  // namespace grancorr::analyze
