#pragma once
// Checks of the index structures the simulator builds (offsets, permutations), as plain functions
// returning whether the structure is valid: GRANCORR_ASSERT calls them in debug and sanitize
// builds (grancorr/support/assert.hpp), and the tests call them directly, also on broken input.
// Each costs one pass over the structure (and a scratch of its size): never called in release.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

namespace grancorr::sim {

// Offsets of a compressed (CSR) layout of n rows: off[0] = 0, non-decreasing, off.back() = n.
template <class Offsets>
[[nodiscard]] bool valid_offsets(const Offsets& off, std::size_t n) {
  const auto first = std::begin(off), last = std::end(off);
  if (first == last || *first != 0) return false;
  for (auto p = first, q = std::next(first); q != last; ++p, ++q)
    if (*q < *p) return false;
  return static_cast<std::size_t>(*std::prev(last)) == n;
}

// Whether p holds each of 0 … p.size() − 1 exactly once.
[[nodiscard]] inline bool valid_permutation(const std::vector<std::int32_t>& p) {
  std::vector<unsigned char> seen(p.size(), 0);
  for (const std::int32_t v : p) {
    if (v < 0 || static_cast<std::size_t>(v) >= p.size() || seen[static_cast<std::size_t>(v)]) return false;
    seen[static_cast<std::size_t>(v)] = 1;
  }
  return true;
}

// Whether inverse is the inverse permutation of p (inverse[p[r]] = r for every r).
[[nodiscard]] inline bool valid_inverse(const std::vector<std::int32_t>& p, const std::vector<std::int32_t>& inverse) {
  if (p.size() != inverse.size() || !valid_permutation(p)) return false;
  for (std::size_t r = 0; r < p.size(); ++r)
    if (inverse[static_cast<std::size_t>(p[r])] != static_cast<std::int32_t>(r)) return false;
  return true;
}

// Whether a and b list the same distinct values in [0, n) (a permutation of one subset).
[[nodiscard]] inline bool valid_same_rows(const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b,
                                          std::size_t n) {
  if (a.size() != b.size()) return false;
  std::vector<unsigned char> mark(n, 0);
  for (const std::int32_t v : a) {
    if (v < 0 || static_cast<std::size_t>(v) >= n || mark[static_cast<std::size_t>(v)]) return false;
    mark[static_cast<std::size_t>(v)] = 1;
  }
  for (const std::int32_t v : b) {
    if (v < 0 || static_cast<std::size_t>(v) >= n || mark[static_cast<std::size_t>(v)] != 1) return false;
    mark[static_cast<std::size_t>(v)] = 2;
  }
  return true;
}

}  // namespace grancorr::sim
