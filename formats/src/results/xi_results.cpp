#include "grancorr/formats/results/xi_results.hpp"

#include <algorithm>

#include "../results_io.hpp"
#include "../results_layout.hpp"

namespace grancorr::formats {

namespace L = results_layout::xi;
using results_io::In;
using results_io::join;

namespace {

constexpr const char* source = "source";
constexpr const char* xi_el_source = "xi_el_source";
constexpr const char* regime_threshold = "regime_threshold";
constexpr const char* applicable = "applicable";

// The fixed attributes of /xi/NAME, named once for the writer and the reader; every other
// attribute is a detail.
using results_io::Field;
constexpr Field<XiEstimatorResult, double> double_attrs[] = {
    {"value", &XiEstimatorResult::value},
    {"standard_error", &XiEstimatorResult::standard_error},
    {"fit_standard_error", &XiEstimatorResult::fit_standard_error},
    {"chi2", &XiEstimatorResult::chi2},
    {"dof", &XiEstimatorResult::dof},
    {"p_value", &XiEstimatorResult::p_value},
    {"range_min", &XiEstimatorResult::range_min},
    {"range_max", &XiEstimatorResult::range_max}};
constexpr Field<XiEstimatorResult, std::int64_t> int_attrs[] = {
    {"replicates", &XiEstimatorResult::replicates},
    {"replicates_applicable", &XiEstimatorResult::replicates_applicable},
    {"points", &XiEstimatorResult::points}};
constexpr Field<XiEstimatorResult, bool> flag_attrs[] = {{applicable, &XiEstimatorResult::applicable}};
constexpr Field<XiEstimatorResult, std::string> text_sets[] = {{L::not_applicable, &XiEstimatorResult::not_applicable},
                                                               {L::rule, &XiEstimatorResult::rule},
                                                               {L::error_method, &XiEstimatorResult::error_method}};
constexpr Field<XiRatioResult, double> ratio_attrs[] = {{"xi_el", &XiRatioResult::xi_el},
                                                        {"xi_el_standard_error", &XiRatioResult::xi_el_standard_error},
                                                        {"ratio_to_xi_el", &XiRatioResult::ratio_to_xi_el},
                                                        {"ratio_standard_error", &XiRatioResult::ratio_standard_error}};

bool fixed_attribute(const std::string& n) {
  return results_io::names_one(flag_attrs, n) || results_io::names_one(double_attrs, n) ||
         results_io::names_one(int_attrs, n) || results_io::names_one(ratio_attrs, n);
}

}  // namespace

const XiEstimatorResult* XiResults::find(std::string_view name) const noexcept {
  const auto it = std::find_if(estimators.begin(), estimators.end(), [&](const auto& e) { return e.name == name; });
  return it == estimators.end() ? nullptr : &*it;
}

void write(ResultsWriter& w, const Provenance& provenance, const XiResults& r) {
  w.begin_group(std::string(group_name(ResultsGroup::xi)), provenance);
  const std::string g = L::group;
  w.attribute(g, source, r.source);
  w.attribute(g, xi_el_source, r.xi_el_source);
  w.attribute(g, regime_threshold, r.regime_threshold);
  std::vector<std::string> names;
  std::vector<double> values, errors;
  for (const auto& e : r.estimators) {
    if (e.name.empty() || e.name.find('/') != std::string::npos)
      throw FormatError(w.path(), g, "estimator name '" + e.name + "' cannot name a group");
    names.push_back(e.name);
    values.push_back(e.value);
    errors.push_back(e.standard_error);
    const std::string s = join(g, e.name);
    results_io::write_one(w, join(s, L::value), e.value);
    results_io::write_texts(w, s, e, text_sets);
    results_io::write_attributes(w, s, e, flag_attrs);
    results_io::write_attributes(w, s, e, double_attrs);
    results_io::write_attributes(w, s, e, int_attrs);
    for (const auto& [k, v] : e.details) w.attribute(s, k, v);
    if (e.ratio) {
      results_io::write_attributes(w, s, *e.ratio, ratio_attrs);
      results_io::write_one(w, join(s, L::regime), e.ratio->regime);
    }
  }
  w.write_strings(L::estimators, names);
  w.write(L::values, values, {values.size()});
  w.write(L::standard_errors, errors, {errors.size()});
  if (!r.cutoff_scan_lmax.empty()) {
    w.write(L::cutoff_scan_lmax, r.cutoff_scan_lmax, {r.cutoff_scan_lmax.size()});
    w.write(L::cutoff_scan_xi, r.cutoff_scan_xi, {r.cutoff_scan_lmax.size()});
  }
}

XiResults read_xi(const ResultsReader& reader) {
  reader.require(ResultsGroup::xi);
  const In in(reader);
  const std::string g = L::group;
  XiResults r;
  r.source = in.text(g, source);
  r.xi_el_source = in.text(g, xi_el_source);
  r.regime_threshold = in.number(g, regime_threshold);
  const auto names = in.strings(L::estimators);
  (void)in.doubles(L::values, {names.size()});
  (void)in.doubles(L::standard_errors, {names.size()});
  for (const auto& name : names) {
    XiEstimatorResult e;
    e.name = name;
    const std::string s = join(g, name);
    in.require(s);
    (void)in.doubles(join(s, L::value), {1});
    results_io::read_texts(in, s, e, text_sets);
    results_io::read_attributes(in, s, e, flag_attrs);
    results_io::read_attributes(in, s, e, double_attrs);
    results_io::read_attributes(in, s, e, int_attrs);
    for (const auto& n : in.attribute_names(s))
      if (!fixed_attribute(n)) e.details.emplace_back(n, in.number(s, n));
    if (in.exists(join(s, L::regime))) {
      XiRatioResult q;
      results_io::read_attributes(in, s, q, ratio_attrs);
      q.regime = in.string(join(s, L::regime));
      e.ratio = std::move(q);
    }
    r.estimators.push_back(std::move(e));
  }
  if (in.exists(L::cutoff_scan_lmax)) {
    r.cutoff_scan_lmax = in.doubles(L::cutoff_scan_lmax);
    r.cutoff_scan_xi = in.doubles(L::cutoff_scan_xi, {r.cutoff_scan_lmax.size()});
  }
  return r;
}

}  // namespace grancorr::formats
