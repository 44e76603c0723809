#include "results_io.hpp"

#include <variant>

namespace grancorr::formats::results_io {

using h5::Handle;

std::string shape_text(const Shape& s) {
  std::string t = "[";
  for (std::size_t k = 0; k < s.size(); ++k) t += (k ? ", " : "") + std::to_string(s[k]);
  return t + "]";
}

std::string join(const std::string& group, const std::string& member) { return group + "/" + member; }

In::In(const ResultsReader& r) : ctx_(detail::ResultsAccess::ctx(r)), file_(detail::ResultsAccess::file(r)) {}

void In::fail(const std::string& object, const std::string& problem) const { ctx_.fail(object, problem); }

bool In::exists(const std::string& path) const { return h5::exists(file_, path); }

Shape In::shape(const std::string& dataset) const {
  Handle d = h5::open_dataset(ctx_, file_, dataset);
  return h5::shape(ctx_, d, dataset);
}

void In::require(const std::string& object) const {
  if (!exists(object)) fail(object, "missing");
}

Handle In::open_typed(const std::string& dataset, H5T_class_t cls, const char* expected) const {
  Handle d = h5::open_dataset(ctx_, file_, dataset);
  Handle t(H5Dget_type(d));
  if (!t.valid() || H5Tget_class(t) != cls)
    fail(dataset, std::string("expected ") + expected + ", found " + h5::type_name(d));
  return d;
}

Shape In::checked_shape(hid_t d, const std::string& dataset, const Shape* expect) const {
  Shape s = h5::shape(ctx_, d, dataset);
  if (expect ? s != *expect : s.size() != 1)
    fail(dataset, "expected shape " + (expect ? shape_text(*expect) : std::string("[n]")) + ", found " + shape_text(s));
  return s;
}

namespace {
std::uint64_t count(const Shape& s) {
  std::uint64_t n = 1;
  for (auto k : s) n *= k;
  return n;
}

template <class T>
std::vector<T> read_all(const h5::Ctx& c, hid_t d, const std::string& dataset, hid_t mem, std::uint64_t n) {
  std::vector<T> v(n);
  if (n > 0) c.check(H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), dataset, "cannot read");
  return v;
}
}  // namespace

std::vector<double> In::doubles(const std::string& dataset, const Shape& shape) const {
  Handle d = open_typed(dataset, H5T_FLOAT, "float64");
  return read_all<double>(ctx_, d, dataset, H5T_NATIVE_DOUBLE, count(checked_shape(d, dataset, &shape)));
}

std::vector<double> In::doubles(const std::string& dataset) const {
  Handle d = open_typed(dataset, H5T_FLOAT, "float64");
  return read_all<double>(ctx_, d, dataset, H5T_NATIVE_DOUBLE, count(checked_shape(d, dataset, nullptr)));
}

std::vector<std::int64_t> In::ints(const std::string& dataset, const Shape& shape) const {
  Handle d = open_typed(dataset, H5T_INTEGER, "int64");
  return read_all<std::int64_t>(ctx_, d, dataset, H5T_NATIVE_INT64, count(checked_shape(d, dataset, &shape)));
}

std::vector<std::int64_t> In::ints(const std::string& dataset) const {
  Handle d = open_typed(dataset, H5T_INTEGER, "int64");
  return read_all<std::int64_t>(ctx_, d, dataset, H5T_NATIVE_INT64, count(checked_shape(d, dataset, nullptr)));
}

std::vector<std::string> In::strings(const std::string& dataset, std::uint64_t n) const {
  {
    Handle d = open_typed(dataset, H5T_STRING, "strings");
    const Shape want{n};
    checked_shape(d, dataset, &want);
  }
  return h5::read_strings(ctx_, file_, dataset);
}

std::vector<std::string> In::strings(const std::string& dataset) const {
  {
    Handle d = open_typed(dataset, H5T_STRING, "strings");
    checked_shape(d, dataset, nullptr);
  }
  return h5::read_strings(ctx_, file_, dataset);
}

std::string In::string(const std::string& dataset) const { return strings(dataset, 1).front(); }

bool In::has_attribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  Handle o(H5Oopen(file_, object.c_str(), H5P_DEFAULT));
  return o.valid() && h5::has_attr(o, name);
}

ParameterValue In::attribute(const std::string& object, const std::string& name) const {
  require(object);
  Handle o(ctx_.check(H5Oopen(file_, object.c_str(), H5P_DEFAULT), object, "cannot open"));
  return h5::read_attr(ctx_, o, object, name);
}

namespace {
const char* kind(const ParameterValue& v) {
  return std::holds_alternative<std::string>(v) ? "a string"
         : std::holds_alternative<double>(v)    ? "a float"
                                                : "an integer";
}
}  // namespace

double In::number(const std::string& object, const std::string& name) const {
  const auto v = attribute(object, name);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  fail(object, "attribute '" + name + "': expected a number, found " + kind(v));
}

std::optional<double> In::optional_number(const std::string& object, const std::string& name) const {
  if (!has_attribute(object, name)) return std::nullopt;
  return number(object, name);
}

std::int64_t In::integer(const std::string& object, const std::string& name) const {
  const auto v = attribute(object, name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  fail(object, "attribute '" + name + "': expected an integer, found " + kind(v));
}

std::string In::text(const std::string& object, const std::string& name) const {
  const auto v = attribute(object, name);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  fail(object, "attribute '" + name + "': expected a string, found " + kind(v));
}

bool In::flag(const std::string& object, const std::string& name) const {
  const std::int64_t v = integer(object, name);
  if (v != 0 && v != 1) fail(object, "attribute '" + name + "': expected 0 or 1, found " + std::to_string(v));
  return v == 1;
}

std::vector<std::string> In::attribute_names(const std::string& object) const {
  require(object);
  Handle o(ctx_.check(H5Oopen(file_, object.c_str(), H5P_DEFAULT), object, "cannot open"));
  return h5::attr_names(o);
}

std::vector<std::string> In::members(const std::string& group) const {
  Handle g = h5::open_group(ctx_, file_, group);
  return h5::link_names(ctx_, g, group);
}

void write_one(ResultsWriter& w, const std::string& dataset, double v) {
  w.write(dataset, std::vector<double>{v}, {1});
}

void write_one(ResultsWriter& w, const std::string& dataset, const std::string& v) { w.write_strings(dataset, {v}); }

void write_flag(ResultsWriter& w, const std::string& object, const std::string& name, bool v) {
  w.attribute(object, name, static_cast<std::int64_t>(v ? 1 : 0));
}

}  // namespace grancorr::formats::results_io
