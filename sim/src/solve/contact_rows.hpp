#pragma once
// Moving the rows of the contacts table: the clusterings of the solver make each cluster a
// contiguous range of rows (solve/clusters.cpp, solve/active_set.cpp) by permuting every column.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grancorr/sim/contacts.hpp"

namespace grancorr::sim {

// Columns of a type that permute_rows gathers in one pass over the order.
inline constexpr std::size_t kGatherBlock = 4;

// Buffers of permute_rows and move_rows, kGatherBlock per column type (permute_rows gathers that
// many columns at once; move_rows uses the first); kept by the caller so that repeated calls
// allocate nothing.
struct RowScratch {
  std::array<std::vector<std::int32_t>, kGatherBlock> ints;
  std::array<std::vector<double>, kGatherBlock> reals;
};

// Reorders the first order.size() rows of every column by `order` (row r of the result is row
// order[r] of the input, order a permutation of 0..order.size()−1); later rows are untouched.
// One gather per column into the scratch, which then becomes the column (no copy of it first).
void permute_rows(Contacts& c, const std::vector<std::int32_t>& order, RowScratch& scratch);
inline void permute_rows(Contacts& c, const std::vector<std::int32_t>& order) {
  RowScratch scratch;
  permute_rows(c, order, scratch);
}

// Moves rows within a subset: row dst[q] of the result is row src[q] of the input, for q <
// dst.size(), where dst and src list the same rows (a permutation of that subset); every other
// row is untouched. Costs O(dst.size()) per column, whatever size() is.
void move_rows(Contacts& c, const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src,
               RowScratch& scratch);

}  // namespace grancorr::sim
