#include "command_support.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <variant>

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

void bad(const std::string& file, const std::string& object, const std::string& what) {
  throw std::runtime_error(file + ": " + object + ": " + what);
}

formats::DatasetValues need_corr_dataset(const formats::ResultsReader& r, const std::string& file,
                                         const std::string& ds) {
  if (!r.exists(ds)) bad(file, ds, "missing (run `grancorr-analyze corr` first)");
  return r.read(ds);
}

std::vector<double> read_vector(const formats::ResultsReader& r, const std::string& file, const std::string& ds,
                                std::size_t expect) {
  auto v = need_corr_dataset(r, file, ds);
  if (v.shape.size() != 1 || (expect && v.shape[0] != expect))
    bad(file, ds, fmt::format("expected shape [{}], found rank {} with {} values", expect, v.shape.size(), v.data.size()));
  return std::move(v.data);
}

std::optional<double> number_attribute(const formats::ResultsReader& r, const std::string& object,
                                       const std::string& name) {
  const auto v = r.attribute(object, name);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nullopt;
}

}  // namespace grancorr::analyze
