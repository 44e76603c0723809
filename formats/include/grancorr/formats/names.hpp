#pragma once
// The words of an enum, spelled once in a table of {name, value} that serves both directions:
// the name of a value (for files, messages, JSON) and the value of a name (for options and
// files read back).
#include <cstddef>
#include <optional>
#include <string_view>

namespace grancorr::formats {

template <class E>
struct Named {
  std::string_view name;
  E value;
};

// The first name of `v` in `table` (the table lists every value, so "?" is for a value cast
// from a number outside the enum). Names are literals, so name_of(...).data() is a C string.
template <class E, std::size_t N>
constexpr std::string_view name_of(const Named<E> (&table)[N], E v) noexcept {
  for (const auto& n : table)
    if (n.value == v) return n.name;
  return "?";
}

// The value named `name` in `table`, if any.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const Named<E> (&table)[N], std::string_view name) noexcept {
  for (const auto& n : table)
    if (n.name == name) return n.value;
  return std::nullopt;
}

}  // namespace grancorr::formats
