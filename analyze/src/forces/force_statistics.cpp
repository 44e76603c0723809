#include "grancorr/analyze/forces/force_statistics.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_histogram.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

namespace grancorr::analyze {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A GSL histogram over fixed edges, reused frame after frame; out-of-range samples are counted
// separately (gsl_histogram_increment leaves them out without calling the error handler).
class Binner {
 public:
  explicit Binner(const std::vector<double>& edges)
      : h_(gsl_histogram_alloc(edges.size() - 1), &gsl_histogram_free), edges_(edges) {
    if (!h_) throw std::runtime_error(fmt::format("cannot allocate a histogram of {} bins", edges.size() - 1));
    if (const int e = gsl_histogram_set_ranges(h_.get(), edges.data(), edges.size()); e != GSL_SUCCESS)
      throw std::runtime_error(fmt::format("histogram of {} bins: {}", edges.size() - 1, gsl_strerror(e)));
  }
  void reset() {
    gsl_histogram_reset(h_.get());
    below_ = above_ = 0.0;
  }
  void add(double x) {
    if (gsl_histogram_increment(h_.get(), x) != 0) (x < edges_.front() ? below_ : above_) += 1.0;
  }
  [[nodiscard]] std::size_t bins() const { return edges_.size() - 1; }
  // Appends below, the bins, above to `out`.
  void append_to(std::vector<double>& out) const {
    out.push_back(below_);
    for (std::size_t b = 0; b < bins(); ++b) out.push_back(gsl_histogram_get(h_.get(), b));
    out.push_back(above_);
  }

 private:
  std::unique_ptr<gsl_histogram, decltype(&gsl_histogram_free)> h_;
  std::vector<double> edges_;
  double below_ = 0.0, above_ = 0.0;
};

std::vector<double> uniform_edges(double lo, double hi, std::size_t bins) {
  std::vector<double> e(bins + 1);
  for (std::size_t b = 0; b <= bins; ++b) e[b] = lo + (hi - lo) * static_cast<double>(b) / static_cast<double>(bins);
  return e;
}

std::vector<double> log_edges(double lo, double hi, std::size_t bins) {
  std::vector<double> e(bins + 1);
  const double r = std::log(hi / lo);
  for (std::size_t b = 0; b <= bins; ++b) e[b] = lo * std::exp(r * static_cast<double>(b) / static_cast<double>(bins));
  return e;
}

// Layout of the per-frame vector given to BlockSeries: scalars, then histograms each stored as
// [below, bins..., above].
enum Scalar : std::size_t { s_n, s_nbc, s_sum, s_sum_bc, s_match, s_nfric, s_slide, s_count };

struct Layout {
  std::size_t lin, lin_bc, log, log_bc, fric, width;
  std::size_t nlin, nlog, nfric;
};

Layout make_layout(std::size_t nlin, std::size_t nlog, std::size_t nfric) {
  Layout l{};
  l.nlin = nlin;
  l.nlog = nlog;
  l.nfric = nfric;
  l.lin = s_count;
  l.lin_bc = l.lin + nlin + 2;
  l.log = l.lin_bc + nlin + 2;
  l.log_bc = l.log + nlog + 2;
  l.fric = l.log_bc + nlog + 2;
  l.width = l.fric + nfric + 2;
  return l;
}

double sum_of(const std::vector<float>& v, std::size_t b, std::size_t e) {
  double s = 0.0;
  for (std::size_t k = b; k < e; ++k) s += static_cast<double>(v[k]);
  return s;
}

}  // namespace

double ks_statistic(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) throw std::invalid_argument("Kolmogorov–Smirnov: empty sample");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == x) ++i;  // both CDFs jump at x before comparing
    while (j < b.size() && b[j] == x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  return d;  // once one sample is exhausted the difference only shrinks towards 0
}

namespace {
std::vector<double> probabilities(std::span<const double> c) {
  const double t = std::accumulate(c.begin(), c.end(), 0.0);
  if (!(t > 0.0)) throw std::invalid_argument("distance between distributions: empty histogram");
  std::vector<double> p(c.begin(), c.end());
  for (auto& x : p) x /= t;
  return p;
}
}  // namespace

double hellinger_distance(std::span<const double> ca, std::span<const double> cb) {
  if (ca.size() != cb.size()) throw std::invalid_argument("Hellinger distance: different bins");
  const auto p = probabilities(ca), q = probabilities(cb);
  double bc = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) bc += std::sqrt(p[k] * q[k]);
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

double l1_distance(std::span<const double> ca, std::span<const double> cb) {
  if (ca.size() != cb.size()) throw std::invalid_argument("L1 distance: different bins");
  const auto p = probabilities(ca), q = probabilities(cb);
  double s = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) s += std::abs(p[k] - q[k]);
  return s;
}

ForceStatistics::ForceStatistics(const ForceOptions& options) : options_(options) {
  if (options_.bins < 1 || options_.log_bins < 1 || options_.friction_bins < 1) {
    throw std::invalid_argument("force statistics: bin counts must be >= 1");
  }
  if (!(options_.range > 0.0)) throw std::invalid_argument("force statistics: --range must be > 0");
  if (!(options_.log_min > 0.0)) throw std::invalid_argument("force statistics: log_min must be > 0");
  if (!(options_.bc_tolerance >= 0.0) || !(options_.slip_tolerance >= 0.0)) {
    throw std::invalid_argument("force statistics: tolerances must be >= 0");
  }
}

void ForceStatistics::add(const formats::FrameContacts& contacts, const std::vector<double>& mass,
                          const RunForceParameters& run) {
  const std::size_t k = contacts.size();
  if (k > 0 && contacts.velocity_normal_pre.size() != k) {
    throw std::invalid_argument(
        "force statistics: the contacts carry no pre-solve normal velocities "
        "(velocity_normal_pre), needed for the binary-collision forces");
  }
  if (options_.friction) {
    if (!(run.friction > 0.0)) {
      throw std::invalid_argument("force statistics: friction statistics asked of a frictionless run (friction = " +
                                  std::to_string(run.friction) + ")");
    }
    if (k > 0 && contacts.force_tangential.size() != k) {
      throw std::invalid_argument("force statistics: friction statistics need the tangential contact forces");
    }
  }
  const std::vector<double> fbc =
      k > 0 ? binary_collision_forces(contacts, mass, run.collision) : std::vector<double>{};
  std::uint32_t matches = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const double fn = contacts.force_normal[c];
    if (!(fn >= 0.0) || !std::isfinite(fn)) {
      throw std::invalid_argument("force statistics: contact normal force " + std::to_string(fn) + " is not >= 0");
    }
    force_.push_back(static_cast<float>(fn));
    if (fbc[c] > 0.0) force_bc_.push_back(static_cast<float>(fbc[c]));
    if (equals_binary_force(fn, fbc[c], options_.bc_tolerance)) ++matches;
    if (options_.friction && fn > 0.0) {
      mobilisation_.push_back(static_cast<float>(std::abs(contacts.force_tangential[c]) / (run.friction * fn)));
    }
  }
  frame_end_.push_back(force_.size());
  frame_end_bc_.push_back(force_bc_.size());
  frame_end_mob_.push_back(mobilisation_.size());
  matches_.push_back(matches);
}

void ForceStatistics::merge(const ForceStatistics& later) {
  auto append = [](std::vector<float>& v, std::vector<std::size_t>& ends, const std::vector<float>& lv,
                   const std::vector<std::size_t>& lends) {
    const std::size_t base = v.size();
    v.insert(v.end(), lv.begin(), lv.end());
    for (auto e : lends) ends.push_back(base + e);
  };
  if (later.options_.friction != options_.friction)
    throw std::invalid_argument("force statistics: merging different options");
  append(force_, frame_end_, later.force_, later.frame_end_);
  append(force_bc_, frame_end_bc_, later.force_bc_, later.frame_end_bc_);
  append(mobilisation_, frame_end_mob_, later.mobilisation_, later.frame_end_mob_);
  matches_.insert(matches_.end(), later.matches_.begin(), later.matches_.end());
}

ForceStatisticsResult ForceStatistics::finish() const {
  ForceStatisticsResult r;
  r.frames = frame_end_.size();
  r.contacts = force_.size();
  r.approaching = force_bc_.size();
  if (r.contacts == 0) throw std::invalid_argument("force statistics: no contacts in the selected frames");
  if (r.approaching == 0) {
    throw std::invalid_argument(
        "force statistics: no approaching contact (velocity_normal_pre < 0) in the selected "
        "frames, so no binary-collision forces");
  }
  if (options_.friction && mobilisation_.empty()) {
    throw std::invalid_argument("force statistics: friction statistics asked but no contact with F_n > 0");
  }
  const double mean = sum_of(force_, 0, force_.size()) / static_cast<double>(r.contacts);
  const double mean_bc = sum_of(force_bc_, 0, force_bc_.size()) / static_cast<double>(r.approaching);
  if (!(mean > 0.0)) throw std::invalid_argument("force statistics: all contact forces are zero");
  std::vector<double> f(force_.size()), fbc(force_bc_.size());
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = static_cast<double>(force_[k]) / mean;
  for (std::size_t k = 0; k < fbc.size(); ++k) fbc[k] = static_cast<double>(force_bc_[k]) / mean_bc;

  // Bins.
  const auto lin = uniform_edges(0.0, options_.range, options_.bins);
  double top = std::max(*std::max_element(f.begin(), f.end()), *std::max_element(fbc.begin(), fbc.end()));
  top = std::max(top * (1.0 + 1e-9), 10.0 * options_.log_min);
  const auto lg = log_edges(options_.log_min, top, options_.log_bins);
  const auto fr = uniform_edges(0.0, 1.0, options_.friction_bins);
  const Layout L = make_layout(options_.bins, options_.log_bins, options_.friction_bins);
  Binner blin(lin), blin_bc(lin), blog(lg), blog_bc(lg), bfric(fr);

  // Per-frame vectors into block series; per-frame scalar series for τ_int.
  support::BlockSeries series(L.width, options_.max_blocks);
  std::vector<double> per_frame_sum(r.frames), per_frame_n(r.frames);
  std::vector<double> v;
  v.reserve(L.width);
  const double slip = 1.0 - options_.slip_tolerance, violation = 1.0 + options_.slip_tolerance;
  for (std::size_t t = 0; t < r.frames; ++t) {
    const std::size_t b0 = t ? frame_end_[t - 1] : 0, b1 = frame_end_[t];
    const std::size_t c0 = t ? frame_end_bc_[t - 1] : 0, c1 = frame_end_bc_[t];
    const std::size_t m0 = t ? frame_end_mob_[t - 1] : 0, m1 = frame_end_mob_[t];
    for (Binner* b : {&blin, &blin_bc, &blog, &blog_bc, &bfric}) b->reset();
    double sliding = 0.0;
    for (std::size_t k = b0; k < b1; ++k) {
      blin.add(f[k]);
      blog.add(f[k]);
    }
    for (std::size_t k = c0; k < c1; ++k) {
      blin_bc.add(fbc[k]);
      blog_bc.add(fbc[k]);
    }
    for (std::size_t k = m0; k < m1; ++k) {
      const double x = static_cast<double>(mobilisation_[k]);
      // Within the slip tolerance above 1 the contact is at the Coulomb limit: last bin.
      bfric.add(x >= 1.0 && x <= violation ? std::nextafter(1.0, 0.0) : x);
      if (x >= slip && x <= violation) sliding += 1.0;  // beyond 1 + tol: a violation, not sliding
    }
    v.assign(s_count, 0.0);
    v[s_n] = static_cast<double>(b1 - b0);
    v[s_nbc] = static_cast<double>(c1 - c0);
    v[s_sum] = sum_of(force_, b0, b1);
    v[s_sum_bc] = sum_of(force_bc_, c0, c1);
    v[s_match] = matches_[t];
    v[s_nfric] = static_cast<double>(m1 - m0);
    v[s_slide] = sliding;
    blin.append_to(v);
    blin_bc.append_to(v);
    blog.append_to(v);
    blog_bc.append_to(v);
    bfric.append_to(v);
    series.add(v);
    per_frame_sum[t] = v[s_sum];
    per_frame_n[t] = v[s_n];
  }

  // Block length from the correlation time of the per-frame totals.
  const double tau = std::max(support::integrated_autocorrelation_time(per_frame_sum),
                              support::integrated_autocorrelation_time(per_frame_n));
  const support::BlockGroups groups = support::block_groups_for(series, tau, r.frames, r.blocks);

  // Everything that is a function of the block totals, with jackknife errors.
  const std::size_t o_mean = 0, o_mean_bc = 1, o_match = 2, o_slide = 3, o_lin = 4;
  const std::size_t o_lin_bc = o_lin + L.nlin, o_log = o_lin_bc + L.nlin, o_log_bc = o_log + L.nlog,
                    o_fric = o_log_bc + L.nlog, o_end = o_fric + L.nfric;
  auto estimator = [&](std::span<const double> tot, std::vector<double>& out) {
    out.assign(o_end, nan);
    const double n = tot[s_n], nbc = tot[s_nbc], nf = tot[s_nfric];
    if (n > 0) {
      out[o_mean] = tot[s_sum] / n;
      out[o_match] = tot[s_match] / n;
      for (std::size_t b = 0; b < L.nlin; ++b) out[o_lin + b] = tot[L.lin + 1 + b] / (n * (lin[b + 1] - lin[b]));
      for (std::size_t b = 0; b < L.nlog; ++b) out[o_log + b] = tot[L.log + 1 + b] / (n * (lg[b + 1] - lg[b]));
    }
    if (nbc > 0) {
      out[o_mean_bc] = tot[s_sum_bc] / nbc;
      for (std::size_t b = 0; b < L.nlin; ++b)
        out[o_lin_bc + b] = tot[L.lin_bc + 1 + b] / (nbc * (lin[b + 1] - lin[b]));
      for (std::size_t b = 0; b < L.nlog; ++b) out[o_log_bc + b] = tot[L.log_bc + 1 + b] / (nbc * (lg[b + 1] - lg[b]));
    }
    if (nf > 0) {
      out[o_slide] = tot[s_slide] / nf;
      for (std::size_t b = 0; b < L.nfric; ++b) out[o_fric + b] = tot[L.fric + 1 + b] / (nf * (fr[b + 1] - fr[b]));
    }
  };
  const support::JackknifeResult jk = support::jackknife(groups, estimator);
  std::vector<double> total(L.width, 0.0);
  for (const auto& s : groups.sums)
    for (std::size_t k = 0; k < L.width; ++k) total[k] += s[k];

  auto fill = [&](Histogram& h, const std::vector<double>& edges, std::size_t out_at, std::size_t tot_at,
                  std::size_t nbins, double n) {
    h.edges = edges;
    h.density.assign(jk.value.begin() + static_cast<std::ptrdiff_t>(out_at),
                     jk.value.begin() + static_cast<std::ptrdiff_t>(out_at + nbins));
    h.error.assign(jk.error.begin() + static_cast<std::ptrdiff_t>(out_at),
                   jk.error.begin() + static_cast<std::ptrdiff_t>(out_at + nbins));
    h.count.assign(total.begin() + static_cast<std::ptrdiff_t>(tot_at + 1),
                   total.begin() + static_cast<std::ptrdiff_t>(tot_at + 1 + nbins));
    h.below = n > 0 ? total[tot_at] / n : 0.0;
    h.above = n > 0 ? total[tot_at + nbins + 1] / n : 0.0;
  };
  fill(r.pdf, lin, o_lin, L.lin, L.nlin, total[s_n]);
  fill(r.pdf_bc, lin, o_lin_bc, L.lin_bc, L.nlin, total[s_nbc]);
  fill(r.log_pdf, lg, o_log, L.log, L.nlog, total[s_n]);
  fill(r.log_pdf_bc, lg, o_log_bc, L.log_bc, L.nlog, total[s_nbc]);

  r.mean_force = mean;
  r.mean_force_error = jk.error[o_mean];
  r.mean_force_bc = mean_bc;
  r.mean_force_bc_error = jk.error[o_mean_bc];
  r.match_fraction = jk.value[o_match];
  r.match_fraction_error = jk.error[o_match];
  r.match_fraction_approaching = total[s_match] / total[s_nbc];
  r.approaching_fraction = static_cast<double>(r.approaching) / static_cast<double>(r.contacts);
  double m2 = 0.0;
  for (double x : f) m2 += x * x;
  r.second_moment = m2 / static_cast<double>(f.size());

  // Distances between P(f) and P(f_bc).
  r.ks = ks_statistic(f, fbc);
  std::vector<double> cf(total.begin() + static_cast<std::ptrdiff_t>(L.lin + 1),
                         total.begin() + static_cast<std::ptrdiff_t>(L.lin + L.nlin + 2));
  std::vector<double> cbc(total.begin() + static_cast<std::ptrdiff_t>(L.lin_bc + 1),
                          total.begin() + static_cast<std::ptrdiff_t>(L.lin_bc + L.nlin + 2));
  r.hellinger = hellinger_distance(cf, cbc);
  r.l1 = l1_distance(cf, cbc);

  // f_max with blocks = the jackknife groups (consecutive frames).
  std::vector<std::size_t> ends, ends_bc;
  double frames_done = 0.0;
  for (double gf : groups.frames) {
    frames_done += gf;
    const auto t = static_cast<std::size_t>(std::llround(frames_done));
    ends.push_back(frame_end_[t - 1]);
    ends_bc.push_back(frame_end_bc_[t - 1]);
  }
  auto drop_empty = [](std::vector<std::size_t>& e) { e.erase(std::unique(e.begin(), e.end()), e.end()); };
  drop_empty(ends);
  drop_empty(ends_bc);
  if (!ends.empty() && ends.front() == 0) ends.erase(ends.begin());
  if (!ends_bc.empty() && ends_bc.front() == 0) ends_bc.erase(ends_bc.begin());
  r.fmax = estimate_mode(f, ends, options_.kde);
  r.fmax_bc = estimate_mode(fbc, ends_bc, options_.kde);
  r.curve_f = uniform_edges(0.0, options_.range, std::max<std::size_t>(options_.curve_points, 2) - 1);
  r.curve_density = kde_curve(f, r.fmax.bandwidth, r.fmax.grid_step, r.curve_f);
  r.curve_density_bc = kde_curve(fbc, r.fmax_bc.bandwidth, r.fmax_bc.grid_step, r.curve_f);

  if (options_.friction) {
    r.has_friction = true;
    r.frictional_contacts = mobilisation_.size();
    fill(r.mobilisation, fr, o_fric, L.fric, L.nfric, total[s_nfric]);
    r.sliding_fraction = jk.value[o_slide];
    r.sliding_fraction_error = jk.error[o_slide];
  }
  return r;
}

}  // namespace grancorr::analyze
