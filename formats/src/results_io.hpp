#pragma once
// Checked reading of results groups, private to formats/: every read names the dataset or
// attribute it wants with the dtype class and shape it must have, and every failure is one
// FormatError line "FILE: /object: problem" (missing, wrong shape, wrong type).
#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "grancorr/formats/results_file.hpp"
#include "h5.hpp"

namespace grancorr::formats {

namespace detail {
// The open file of a ResultsReader (defined in results_file.cpp, where its Impl is complete).
class ResultsAccess {
 public:
  static const h5::Ctx& ctx(const ResultsReader& r);
  static hid_t file(const ResultsReader& r);
};
}  // namespace detail

namespace results_io {

using Shape = std::vector<std::uint64_t>;
std::string shape_text(const Shape& s);                                 // "[40, 16]"
std::string join(const std::string& group, const std::string& member);  // "/a" + "b" -> "/a/b"

class In {
 public:
  explicit In(const ResultsReader& r);
  [[noreturn]] void fail(const std::string& object, const std::string& problem) const;
  [[nodiscard]] bool exists(const std::string& path) const;
  // The shape of a dataset (which must exist).
  [[nodiscard]] Shape shape(const std::string& dataset) const;

  // Float datasets (float32 or float64, read as double) of exactly `shape`, or 1-D of any length.
  [[nodiscard]] std::vector<double> doubles(const std::string& dataset, const Shape& shape) const;
  [[nodiscard]] std::vector<double> doubles(const std::string& dataset) const;
  // Integer datasets, read as int64.
  [[nodiscard]] std::vector<std::int64_t> ints(const std::string& dataset, const Shape& shape) const;
  [[nodiscard]] std::vector<std::int64_t> ints(const std::string& dataset) const;
  // String datasets of `n` entries, of any length, of one entry.
  [[nodiscard]] std::vector<std::string> strings(const std::string& dataset, std::uint64_t n) const;
  [[nodiscard]] std::vector<std::string> strings(const std::string& dataset) const;
  [[nodiscard]] std::string string(const std::string& dataset) const;

  // Scalar attributes of `object`: a number (float or integer), an integer, a string, 0/1.
  [[nodiscard]] bool has_attribute(const std::string& object, const std::string& name) const;
  [[nodiscard]] double number(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::optional<double> optional_number(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::int64_t integer(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::string text(const std::string& object, const std::string& name) const;
  [[nodiscard]] bool flag(const std::string& object, const std::string& name) const;
  [[nodiscard]] std::vector<std::string> attribute_names(const std::string& object) const;
  // The names of the members of a group, in name order.
  [[nodiscard]] std::vector<std::string> members(const std::string& group) const;
  // `object` must exist (a group or dataset).
  void require(const std::string& object) const;

 private:
  h5::Handle open_typed(const std::string& dataset, H5T_class_t cls, const char* expected) const;
  Shape checked_shape(hid_t d, const std::string& dataset, const Shape* expect) const;
  ParameterValue attribute(const std::string& object, const std::string& name) const;
  const h5::Ctx& ctx_;
  hid_t file_;
};

// Writing: one-value datasets and 0/1 flags.
void write_one(ResultsWriter& w, const std::string& dataset, double v);
void write_one(ResultsWriter& w, const std::string& dataset, const std::string& v);
void write_flag(ResultsWriter& w, const std::string& object, const std::string& name, bool v);

// A stored name (of an attribute, or of a dataset in a group) and the member of T it holds:
// tables of these name each field once for the writer and the reader.
template <class T, class V>
struct Field {
  const char* name;
  V T::*member;
};

template <class T, class V, std::size_t N>
bool names_one(const Field<T, V> (&fields)[N], const std::string& name) {
  for (const auto& f : fields)
    if (name == f.name) return true;
  return false;
}

// The fields of `x` as scalar attributes of `object`: numbers, integers, text, 0/1 flags.
template <class T, class V, std::size_t N>
void write_attributes(ResultsWriter& w, const std::string& object, const T& x, const Field<T, V> (&fields)[N]) {
  for (const auto& f : fields) {
    if constexpr (std::is_same_v<V, bool>) {
      write_flag(w, object, f.name, x.*f.member);
    } else {
      w.attribute(object, f.name, x.*f.member);
    }
  }
}

template <class T, class V, std::size_t N>
void read_attributes(const In& in, const std::string& object, T& x, const Field<T, V> (&fields)[N]) {
  for (const auto& f : fields) {
    if constexpr (std::is_same_v<V, bool>) {
      x.*f.member = in.flag(object, f.name);
    } else if constexpr (std::is_same_v<V, std::int64_t>) {
      x.*f.member = in.integer(object, f.name);
    } else if constexpr (std::is_same_v<V, std::string>) {
      x.*f.member = in.text(object, f.name);
    } else {
      x.*f.member = in.number(object, f.name);
    }
  }
}

// Text fields as one-string datasets GROUP/NAME, not attributes: HDF5 1.10.8 crashes when it
// copies a group holding more than 8 attributes (dense storage) of which some are
// variable-length strings.
template <class T, std::size_t N>
void write_texts(ResultsWriter& w, const std::string& group, const T& x, const Field<T, std::string> (&fields)[N]) {
  for (const auto& f : fields) write_one(w, join(group, f.name), x.*f.member);
}

template <class T, std::size_t N>
void read_texts(const In& in, const std::string& group, T& x, const Field<T, std::string> (&fields)[N]) {
  for (const auto& f : fields) x.*f.member = in.string(join(group, f.name));
}

// A table of items as columns: one 1-D dataset GROUP/NAME per field (strings or float64).
template <class T, class V, std::size_t N>
void write_columns(ResultsWriter& w, const std::string& group, const std::vector<T>& items,
                   const Field<T, V> (&fields)[N]) {
  for (const auto& f : fields) {
    std::vector<V> v;
    for (const auto& it : items) v.push_back(it.*f.member);
    if constexpr (std::is_same_v<V, std::string>) {
      w.write_strings(join(group, f.name), v);
    } else {
      w.write(join(group, f.name), v, {v.size()});
    }
  }
}

// Reads the columns into `items`, which holds one item per row already.
template <class T, class V, std::size_t N>
void read_columns(const In& in, const std::string& group, std::vector<T>& items, const Field<T, V> (&fields)[N]) {
  const std::uint64_t n = items.size();
  for (const auto& f : fields) {
    std::vector<V> v;
    if constexpr (std::is_same_v<V, std::string>) {
      v = in.strings(join(group, f.name), n);
    } else {
      v = in.doubles(join(group, f.name), {n});
    }
    for (std::size_t k = 0; k < n; ++k) items[k].*f.member = v[k];
  }
}

}  // namespace results_io
}  // namespace grancorr::formats
