#include "grancorr/formats/results/aniso_results.hpp"

#include "../results_io.hpp"
#include "../results_layout.hpp"

namespace grancorr::formats {

namespace L = results_layout::aniso;
using results_io::In;

namespace {

constexpr const char* applicable = "applicable";

using AnisoField = results_io::Field<AnisoResults, std::string>;
constexpr AnisoField info_texts[] = {{"estimator", &AnisoResults::estimator},
                                     {"source", &AnisoResults::source},
                                     {"not_applicable", &AnisoResults::not_applicable},
                                     {"error_method", &AnisoResults::error_method},
                                     {"blocks", &AnisoResults::blocks},
                                     {"model", &AnisoResults::model}};
constexpr results_io::Field<AnisoFit, double> fit_attrs[] = {{"mean_xi", &AnisoFit::mean_xi},
                                                             {"mean_xi_se", &AnisoFit::mean_xi_se},
                                                             {"a0", &AnisoFit::a0},
                                                             {"a0_se", &AnisoFit::a0_se},
                                                             {"a0_fit_se", &AnisoFit::a0_fit_se},
                                                             {"theta0", &AnisoFit::theta0},
                                                             {"theta0_se", &AnisoFit::theta0_se},
                                                             {"theta0_fit_se", &AnisoFit::theta0_fit_se},
                                                             {"chi2", &AnisoFit::chi2},
                                                             {"dof", &AnisoFit::dof},
                                                             {"p_value", &AnisoFit::p_value},
                                                             {"extended_chi2", &AnisoFit::extended_chi2},
                                                             {"extended_dof", &AnisoFit::extended_dof},
                                                             {"extended_p_value", &AnisoFit::extended_p_value},
                                                             {"theta_max", &AnisoFit::theta_max},
                                                             {"theta_max_se", &AnisoFit::theta_max_se},
                                                             {"theta_max_bin", &AnisoFit::theta_max_bin},
                                                             {"compression_offset", &AnisoFit::compression_offset}};
constexpr results_io::Field<AnisoHarmonic, double> harmonic_columns[] = {
    {"cos", &AnisoHarmonic::cos_coef},
    {"sin", &AnisoHarmonic::sin_coef},
    {"amplitude", &AnisoHarmonic::amplitude},
    {"amplitude_se", &AnisoHarmonic::amplitude_se}};

}  // namespace

void write(ResultsWriter& w, const Provenance& provenance, const AnisoResults& r) {
  w.begin_group(std::string(group_name(ResultsGroup::aniso)), provenance);
  const std::string g = L::group;
  const std::uint64_t nt = r.theta.size();
  const std::uint64_t m = r.xi.size();
  if (m > nt) throw FormatError(w.path(), L::xi, "more values than angle bins");
  if (r.xi_not_applicable.size() != m)
    throw FormatError(w.path(), L::xi_not_applicable, "one entry per value of xi expected");
  w.write(L::theta, r.theta, {nt});
  w.write(L::xi, r.xi, {m});
  w.write(L::xi_se, r.xi_se, {m});
  w.write_strings(L::xi_not_applicable, r.xi_not_applicable);
  results_io::write_texts(w, L::info, r, info_texts);
  results_io::write_flag(w, g, applicable, r.fit.has_value());
  if (!r.fit) return;
  const auto& f = *r.fit;
  w.write(L::ratio, f.ratio, {nt});
  w.write(L::ratio_se, f.ratio_se, {nt});
  results_io::write_attributes(w, g, f, fit_attrs);
  const std::uint64_t nh = f.harmonics.size();
  std::vector<std::int64_t> n;
  for (const auto& h : f.harmonics) n.push_back(h.n);
  w.write(L::harmonics_n, n, {nh});
  results_io::write_columns(w, L::harmonics, f.harmonics, harmonic_columns);
}

AnisoResults read_aniso(const ResultsReader& reader) {
  reader.require(ResultsGroup::aniso);
  const In in(reader);
  const std::string g = L::group;
  AnisoResults r;
  r.theta = in.doubles(L::theta);
  const std::uint64_t nt = r.theta.size();
  r.xi = in.doubles(L::xi);
  const std::uint64_t m = r.xi.size();
  if (m > nt)
    in.fail(L::xi,
            "expected at most " + std::to_string(nt) + " values (one per angle bin), found " + std::to_string(m));
  r.xi_se = in.doubles(L::xi_se, {m});
  r.xi_not_applicable = in.strings(L::xi_not_applicable, m);
  results_io::read_texts(in, L::info, r, info_texts);
  if (!in.flag(g, applicable)) return r;
  AnisoFit f;
  f.ratio = in.doubles(L::ratio, {nt});
  f.ratio_se = in.doubles(L::ratio_se, {nt});
  results_io::read_attributes(in, g, f, fit_attrs);
  const auto n = in.ints(L::harmonics_n);
  f.harmonics.resize(n.size());
  for (std::size_t k = 0; k < n.size(); ++k) f.harmonics[k].n = n[k];
  results_io::read_columns(in, L::harmonics, f.harmonics, harmonic_columns);
  r.fit = std::move(f);
  return r;
}

}  // namespace grancorr::formats
