#include "grancorr/formats/trajectory.hpp"

#include <array>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace grancorr::formats {

namespace {
constexpr std::array<std::pair<std::string_view, Element>, 6> element_table{{
    {"velocity", Element::velocity},
    {"force", Element::force},
    {"angular_velocity", Element::angular_velocity},
    {"contacts", Element::contacts},
    {"contact_velocities", Element::contact_velocities},
    {"observables", Element::observables},
}};
}  // namespace

ElementMask parse_elements(const std::string& list) {
  if (list == "all") return all_elements;
  ElementMask m = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string_view word =
        std::string_view(list).substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!word.empty() && word != "position") {  // position is always written
      bool found = false;
      for (const auto& [name, e] : element_table) {
        if (word == name) {
          m |= static_cast<unsigned>(e);
          found = true;
        }
      }
      if (!found) {
        throw std::invalid_argument("unknown element '" + std::string(word) +
                                    "' (known: position, velocity, force, angular_velocity, contacts, "
                                    "contact_velocities, observables, all)");
      }
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return m;
}

std::string element_names(ElementMask m) {
  std::string s = "position";
  for (const auto& [name, e] : element_table) {
    if (has(m, e)) {
      s += ',';
      s += name;
    }
  }
  return s;
}

}  // namespace grancorr::formats
