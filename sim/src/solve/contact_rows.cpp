#include "solve/contact_rows.hpp"

#include <algorithm>
#include <type_traits>

#include "grancorr/support/assert.hpp"
#include "invariants.hpp"

namespace grancorr::sim {

namespace {
template <class T>
std::array<std::vector<T>, kGatherBlock>& buffers_of(RowScratch& s) {
  if constexpr (std::is_same_v<T, double>)
    return s.reals;
  else
    return s.ints;
}

// Gathers rows [0, m) of the nb ≤ kGatherBlock columns by idx into the buffers (later rows
// copied), then swaps each column with its buffer: the old column becomes a buffer for the next
// block.
template <class T>
void gather_block(std::vector<T>* const* columns, std::size_t nb, std::array<std::vector<T>, kGatherBlock>& buffers,
                  const std::int32_t* __restrict idx, std::size_t m) {
  constexpr std::size_t kBlock = kGatherBlock;
  static_assert(kBlock == 4, "the full-block loop below gathers four columns");
  const T* in[kBlock] = {};
  T* out[kBlock] = {};
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<T>& v = *columns[b];
    std::vector<T>& buf = buffers[b];
    buf.resize(v.size());
    std::copy(v.begin() + static_cast<std::ptrdiff_t>(m), v.end(), buf.begin() + static_cast<std::ptrdiff_t>(m));
    in[b] = v.data();
    out[b] = buf.data();
  }
  if (nb == kBlock) {
    for (std::size_t r = 0; r < m; ++r) {
      const auto k = static_cast<std::size_t>(idx[r]);
      out[0][r] = in[0][k];
      out[1][r] = in[1][k];
      out[2][r] = in[2][k];
      out[3][r] = in[3][k];
    }
  } else {
    for (std::size_t b = 0; b < nb; ++b)
      for (std::size_t r = 0; r < m; ++r) out[b][r] = in[b][static_cast<std::size_t>(idx[r])];
  }
  for (std::size_t b = 0; b < nb; ++b) columns[b]->swap(buffers[b]);
}
}  // namespace

void permute_rows(Contacts& c, const std::vector<std::int32_t>& order, RowScratch& scratch) {
  GRANCORR_ASSERT(order.size() <= c.size() && valid_permutation(order),
                  "a row order is a permutation of the first rows");
  // Four columns of a type per pass over `order`: each index is read once for the four, and their
  // loads are independent (one column per pass was bound by one gather at a time; measured ~1.5–2×
  // faster for the 19 columns). Each column is gathered into one of the scratch's buffers of its
  // type, which then becomes the column. The columns are collected per type in for_each_column's
  // order into fixed arrays, a block gathered as soon as it is full and the rest at the end (the
  // same blocks as collecting all columns first, without building lists per call).
  const std::size_t m = order.size();
  const std::int32_t* idx = order.data();
  std::array<std::vector<std::int32_t>*, kGatherBlock> ints{};
  std::array<std::vector<double>*, kGatherBlock> reals{};
  std::size_t n_ints = 0, n_reals = 0;
  auto add = [&](auto& pending, std::size_t& n, auto& v) {
    pending[n++] = &v;
    if (n == kGatherBlock) {
      gather_block(pending.data(), n, buffers_of<typename std::decay_t<decltype(v)>::value_type>(scratch), idx, m);
      n = 0;
    }
  };
  c.for_each_column([&](auto& v) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, double>)
      add(reals, n_reals, v);
    else
      add(ints, n_ints, v);
  });
  if (n_ints > 0) gather_block(ints.data(), n_ints, scratch.ints, idx, m);
  if (n_reals > 0) gather_block(reals.data(), n_reals, scratch.reals, idx, m);
}

void move_rows(Contacts& c, const std::vector<std::int32_t>& dst, const std::vector<std::int32_t>& src,
               RowScratch& scratch) {
  GRANCORR_ASSERT(valid_same_rows(dst, src, c.size()), "rows moved within a subset: dst and src list the same rows");
  const std::size_t m = dst.size();
  c.for_each_column([&](auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<T>& tmp = buffers_of<T>(scratch)[0];
    tmp.resize(m);
    for (std::size_t q = 0; q < m; ++q) tmp[q] = v[static_cast<std::size_t>(src[q])];
    for (std::size_t q = 0; q < m; ++q) v[static_cast<std::size_t>(dst[q])] = tmp[q];
  });
}

}  // namespace grancorr::sim
