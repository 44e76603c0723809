#include "grancorr/analyze/pictures/comparison_figures.hpp"

#include <algorithm>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace grancorr::analyze {

namespace {

constexpr double pi = std::numbers::pi;
constexpr std::size_t palette = 8;  // series_colour repeats after 8 (figure.hpp)

// The index the companion of series i (i < n) takes so that it gets the same colour: one whole
// palette further on for every palette the n series use. The slots between stay empty series,
// which the renderer skips.
std::size_t companion_offset(std::size_t n) { return palette * ((n + palette - 1) / palette); }

void place(std::vector<Series>& series, std::size_t index, Series s) {
  if (series.size() <= index) series.resize(index + 1);
  series[index] = std::move(s);
}

// Room above the data for a legend of n entries inside the top right of the frame.
double legend_headroom(std::size_t entries) { return std::min(0.8, 0.09 * static_cast<double>(entries)); }

// A sweep's file stem (nu0.700_e0.25_mu0.00[.results]) as "ν = 0.7, e = 0.25" (μ when not 0): the
// stem is what a run without --label is called, and in a legend of several runs it is too long to
// read. Any other label is kept as it is.
std::string short_run_label(const std::string& label) {
  double nu = 0, e = 0, mu = 0;
  int used = 0;
  if (std::sscanf(label.c_str(), "nu%lf_e%lf_mu%lf%n", &nu, &e, &mu, &used) != 3) return label;
  const std::string tail = label.substr(static_cast<std::size_t>(used));
  if (!tail.empty() && tail != ".results") return label;
  std::string out = fmt::format("ν = {:g}, e = {:g}", nu, e);
  if (mu != 0.0) out += fmt::format(", μ = {:g}", mu);
  return out;
}

double parse_cell(const Table& t, std::size_t row, std::size_t col) {
  const std::string& s = t.rows[row][col];
  std::size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t\r");
  if (b == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  const std::string v = s.substr(b, e - b + 1);
  std::string lower = v;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "nan" || lower == "-nan") return std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size()) {
    throw std::runtime_error(t.source + ": row " + std::to_string(row + 2) + ", column '" + t.columns[col] + "': '" +
                             v + "' is not a number");
  }
  return x;
}

std::size_t column(const Table& t, const std::string& name) {
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (t.columns[c] == name) return c;
  std::string all;
  for (const auto& c : t.columns) all += (all.empty() ? "" : ", ") + c;
  throw std::runtime_error(t.source + ": no column '" + name + "' (columns: " + all + ")");
}

}  // namespace

Figure correlation_comparison(const std::vector<CorrelationCurve>& runs, bool log, const std::string& title,
                              const std::string& length_unit) {
  Figure f;
  f.title =
      title.empty() ? (log ? "|C(ℓ)| of several runs, with e#u−ℓ/ξ#d" : "C(ℓ) of several runs, with e#u−ℓ/ξ#d") : title;
  f.xlabel = length_unit.empty() ? "ℓ" : "ℓ/" + length_unit;
  f.ylabel = log ? "|C(ℓ)|" : "C(ℓ)";
  f.log_y = log;
  const std::size_t off = companion_offset(runs.size());
  std::string estimator;  // named in the title when every run's ξ comes from the same one
  double noise = 0.0;     // log: the largest noise floor of the runs, drawn as one marker line
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto& run = runs[r];
    Series data;
    data.label = short_run_label(run.label);
    data.points = true;
    // log: bins whose |C| is within two standard errors of 0 are noise, and on a log axis their
    // error bars reach to the bottom and bury the decay. Only the significant bins are drawn (with
    // a band), and the level noise reaches, 2 × the median standard error, is marked instead.
    double floor = std::numeric_limits<double>::infinity();  // log: the model line stops here
    if (log) {
      std::vector<double> se;
      for (std::size_t i = 0; i < run.C_err.size() && i < run.C.size(); ++i)
        if (std::isfinite(run.C_err[i]) && run.C_err[i] > 0.0 && run.C[i] != 0.0) se.push_back(run.C_err[i]);
      if (!se.empty()) {
        std::nth_element(se.begin(), se.begin() + static_cast<std::ptrdiff_t>(se.size() / 2), se.end());
        floor = 2.0 * se[se.size() / 2];
        noise = std::max(noise, floor);
      }
      data.band = true;
    }
    bool started = false;
    for (std::size_t i = 0; i < run.l.size() && i < run.C.size(); ++i) {
      const double c = log ? std::abs(run.C[i]) : run.C[i];
      if (!std::isfinite(run.l[i]) || !std::isfinite(c)) continue;
      // Below the closest contact no pair exists and C is exactly 0: those bins only squeeze the shell.
      started = started || c != 0.0;
      if (!started) continue;
      const double e = i < run.C_err.size() ? run.C_err[i] : 0.0;
      if (log && !(c > 2.0 * e)) continue;
      data.x.push_back(run.l[i]);
      data.y.push_back(c);
      data.yerr.push_back(e);
    }
    if (log && !std::isfinite(floor)) {  // no errors: the model stops at the smallest |C| shown
      for (double c : data.y)
        if (c > 0.0) floor = std::min(floor, c);
    }
    // The model starts at the largest |C| (the contact shell) with its sign, and decays from there.
    Series model;
    std::size_t peak = 0;
    for (std::size_t i = 1; i < data.y.size(); ++i)
      if (std::abs(data.y[i]) > std::abs(data.y[peak])) peak = i;
    if (std::isfinite(run.xi) && run.xi > 0.0 && peak < data.y.size() && data.y[peak] != 0.0) {
      const double l0 = data.x[peak], A = data.y[peak], lmax = data.x.back();
      constexpr int steps = 200;
      for (int k = 0; k <= steps; ++k) {
        const double l = l0 + (lmax - l0) * k / steps;
        const double y = A * std::exp(-(l - l0) / run.xi);
        if (log && y < floor) {
          // Cut exactly where the line meets the noise floor, not at the next step.
          const double lc = l0 + run.xi * std::log(A / floor);
          if (!model.x.empty() && lc > model.x.back()) {
            model.x.push_back(lc);
            model.y.push_back(floor);
          }
          break;
        }
        model.x.push_back(l);
        model.y.push_back(y);
      }
      model.dashed = true;
      model.model = true;  // clipped to the data range by the renderer, never widens it
      // One legend entry per run: the line is in the run's colour.
      data.label += ": ξ = " + fmt::format("{:.3g}", run.xi) + length_unit;
      estimator = r == 0 || estimator == run.xi_name ? run.xi_name : "several estimators";
    } else {
      estimator = "several estimators";
    }
    place(f.series, r, std::move(data));
    if (!model.x.empty()) place(f.series, r + off, std::move(model));
  }
  if (log && noise > 0.0) {
    f.markers.push_back({noise, false, "noise: 2 × median standard error"});
    f.y_min = noise / 3.0;  // the floor inside the frame, a little above its bottom
  }
  if (title.empty() && !estimator.empty() && estimator != "several estimators") f.title += " (" + estimator + ")";
  if (!log) f.markers.push_back({0.0, false, ""});
  f.headroom = legend_headroom(runs.size() + (log && noise > 0.0 ? 1 : 0));
  return f;
}

Figure angular_comparison(const std::vector<AngularCurve>& runs, const std::string& title,
                          const std::string& length_unit) {
  Figure f;
  f.title = title.empty() ? "ξ(θ) of several runs, with each run's Eq. 5 fit" : title;
  f.xlabel = "θ (rad, from the flow direction)";
  f.ylabel = length_unit.empty() ? "ξ(θ)" : "ξ(θ)/" + length_unit;
  const std::size_t off = companion_offset(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto& run = runs[r];
    place(f.series, r, {run.theta, run.xi, run.xi_err, short_run_label(run.label), true, false, true});
    Series fit;
    for (int i = 0; i <= 180; ++i) {
      const double t = pi * i / 180.0;
      fit.x.push_back(t);
      fit.y.push_back(run.mean_xi * (1.0 - run.a0 * std::sin(2.0 * (t - run.theta0))));
    }
    fit.dashed = true;
    fit.model = true;
    place(f.series, r + off, std::move(fit));
  }
  f.markers.push_back({3.0 * pi / 4.0, true, "3π/4"});
  f.headroom = legend_headroom(runs.size());
  return f;
}

Eq5Fit pooled_eq5_fit(const std::vector<AngularCurve>& runs) {
  std::vector<double> theta, y, sigma;
  for (const auto& run : runs)
    for (std::size_t i = 0; i < run.theta.size() && i < run.ratio.size(); ++i) {
      if (!std::isfinite(run.ratio[i])) continue;
      theta.push_back(run.theta[i]);
      y.push_back(run.ratio[i]);
      sigma.push_back(i < run.ratio_err.size() ? run.ratio_err[i] : 0.0);
    }
  // fit_eq5 weights by 1/σ² only when every σ is usable: one missing error would otherwise mix scales.
  const bool all_errors = std::all_of(sigma.begin(), sigma.end(), [](double s) { return std::isfinite(s) && s > 0.0; });
  if (!all_errors) std::fill(sigma.begin(), sigma.end(), 0.0);
  if (theta.size() < 3) return {};
  return fit_eq5(theta, y, sigma);
}

Figure angular_collapse(const std::vector<AngularCurve>& runs, const Eq5Fit& fit, const std::string& title) {
  Figure f;
  f.title = title.empty() ? "Collapse ξ(θ)/⟨ξ⟩ and the Eq. 5 fit to all runs" : title;
  f.xlabel = "θ (rad, from the flow direction)";
  f.ylabel = "ξ(θ)/⟨ξ⟩";
  for (const auto& run : runs)
    f.series.push_back({run.theta, run.ratio, run.ratio_err, short_run_label(run.label), true, false, false});
  if (fit.ok) {
    Series line;
    for (int i = 0; i <= 180; ++i) {
      const double t = pi * i / 180.0;
      line.x.push_back(t);
      line.y.push_back(1.0 - fit.a0 * std::sin(2.0 * (t - fit.theta0)));
    }
    line.label = "Eq. 5, all runs: a#d0#u = " + fmt::format("{:.3f} ± {:.3f}", fit.a0, fit.a0_se) +
                 ", θ#d0#u = " + fmt::format("{:.3f} ± {:.3f}", fit.theta0, fit.theta0_se);
    f.series.push_back(std::move(line));
  }
  // The compressional axis unlabelled (named on the x axis): one legend row less over the data.
  f.xlabel = "θ (rad, from the flow direction; dotted: 3π/4)";
  f.markers.push_back({3.0 * pi / 4.0, true, ""});
  // A legend row takes about 0.07 of the frame's height at 800 × 600 (the renderer's spacing):
  // the data keep the lower part of the frame, the legend the upper.
  const double rows = static_cast<double>(f.series.size()), share = std::min(0.7, 0.07 * rows + 0.06);
  f.headroom = share / (1.0 - share);
  return f;
}

std::vector<Figure> force_panels(const std::vector<ForceCurve>& runs) {
  std::vector<Figure> out;
  for (const auto& run : runs) {
    Figure f;
    f.log_y = true;
    f.xlabel = "f = F#dn#u/⟨F#dn#u⟩";
    f.ylabel = "P(f)";
    f.title = short_run_label(run.label);
    if (std::isfinite(run.ratio)) {
      f.title +=
          (run.label.empty() ? "" : ": ") + std::string("ξ/ξ#del#u = ") +
          (std::isfinite(run.ratio_err) && run.ratio_err > 0 ? fmt::format("{:.2f} ± {:.2f}", run.ratio, run.ratio_err)
                                                             : fmt::format("{:.2f}", run.ratio));
    } else if (std::isfinite(run.xi) && run.xi > 0) {
      f.title +=
          (run.label.empty() ? "" : ": ") + std::string("ξ = ") + fmt::format("{:.3g}", run.xi) + run.length_unit;
    }
    f.series.push_back({run.f, run.P, run.P_err, "P(f)", true, false, false});
    f.series.push_back({run.f_bc, run.P_bc, {}, "P(f#dbc#u)", false, false, false});
    f.headroom = 0.15;
    out.push_back(std::move(f));
  }
  return out;
}

Table read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the table");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Table t;
  t.source = path;
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> rec;
  std::string field;
  bool quoted = false, any = false;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      rec.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        rec.push_back(std::move(field));
        records.push_back(std::move(rec));
      }
      rec.clear();
      field.clear();
      any = false;
      ++line;
    } else {
      field += c;
    }
  }
  if (quoted) throw std::runtime_error(path + ": line " + std::to_string(line) + ": unterminated quoted field");
  if (any || !field.empty()) {
    rec.push_back(std::move(field));
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw std::runtime_error(path + ": empty table (a header row is expected)");
  t.columns = std::move(records.front());
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.columns.size()) {
      throw std::runtime_error(path + ": row " + std::to_string(r + 1) + " has " + std::to_string(records[r].size()) +
                               " fields, the header " + std::to_string(t.columns.size()));
    }
    t.rows.push_back(std::move(records[r]));
  }
  return t;
}

Figure xy_figure(const Table& t, const XYOptions& o) {
  const std::size_t cx = column(t, o.x), cy = column(t, o.y);
  const bool has_err = !o.yerr.empty(), has_group = !o.group.empty();
  const std::size_t ce = has_err ? column(t, o.yerr) : 0, cg = has_group ? column(t, o.group) : 0;
  struct Point {
    double x, y, e;
  };
  std::vector<std::string> order;
  std::map<std::string, std::vector<Point>> groups;
  std::size_t finite = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double x = parse_cell(t, r, cx), y = parse_cell(t, r, cy);
    const double e = has_err ? parse_cell(t, r, ce) : 0.0;
    const std::string g = has_group ? t.rows[r][cg] : "";
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    if (o.log_y && !(y > 0.0)) continue;
    ++finite;
    if (!groups.count(g)) order.push_back(g);
    groups[g].push_back({x, y, std::isfinite(e) ? e : 0.0});
  }
  if (finite == 0) {
    throw std::runtime_error(t.source + ": no row with finite '" + o.x + "' and " + (o.log_y ? "positive" : "finite") +
                             " '" + o.y + "'");
  }
  Figure f;
  f.xlabel = o.xlabel.empty() ? o.x : o.xlabel;
  f.ylabel = o.ylabel.empty() ? o.y : o.ylabel;
  f.title = o.title.empty() ? f.ylabel + " against " + f.xlabel : o.title;
  f.log_y = o.log_y;
  f.pad_x = 0.04;  // end points off the frame
  for (const auto& g : order) {
    auto pts = groups[g];
    std::stable_sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    Series s;
    s.points = true;
    s.joined = true;
    // A value that names itself ("nu=0.7 xi/xi_el=1.03") needs no "column = " before it.
    s.label = !has_group ? "" : g.find('=') != std::string::npos ? g : o.group + " = " + g;
    for (const auto& p : pts) {
      s.x.push_back(p.x);
      s.y.push_back(p.y);
      if (has_err) s.yerr.push_back(p.e);
    }
    f.series.push_back(std::move(s));
  }
  for (double v : o.hlines) f.markers.push_back({v, false, fmt::format("{:g}", v)});
  for (double v : o.vlines) f.markers.push_back({v, true, fmt::format("{:g}", v)});
  // A reference line outside the data (the paper's ν_c = 0.845 beyond our last ν, say) is the point
  // of asking for it: the axes are widened to show it instead of leaving it out.
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : f.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  const double vx0 = std::min(x0, o.vlines.empty() ? x0 : *std::min_element(o.vlines.begin(), o.vlines.end()));
  const double vx1 = std::max(x1, o.vlines.empty() ? x1 : *std::max_element(o.vlines.begin(), o.vlines.end()));
  if (vx0 < x0 || vx1 > x1) {
    const double pad = 0.04 * (vx1 > vx0 ? vx1 - vx0 : 1.0);
    f.x_min = vx0 - pad;
    f.x_max = vx1 + pad;
  }
  for (double v : o.hlines) {
    if (o.log_y && !(v > 0.0)) continue;
    if (v < y0) f.y_min = o.log_y ? v / 1.15 : v - 0.04 * (y1 - v);
    if (v > y1) f.y_max = o.log_y ? v * 1.15 : v + 0.04 * (v - y0);
  }
  f.headroom = has_group ? legend_headroom(order.size()) : 0.0;
  return f;
}

}  // namespace grancorr::analyze
