#include "command_support.hpp"

#include <cmath>
#include <stdexcept>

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

}  // namespace grancorr::analyze
