#include "grancorr/analyze/pictures/figure.hpp"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace grancorr::analyze {

namespace {
// PLplot colour-map-0 slots we set: 0 background, 1 axes/text, 2..9 series, 10 grey (markers),
// 11 the translucent fill of error bands (re-coloured per band).
constexpr int series_colours[][3] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},   {148, 103, 189},
                                     {255, 127, 14}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
constexpr int n_colours = 8;
constexpr int band_slot = 11;
constexpr double band_alpha = 0.25;  // light enough that lines and points of other series show through
// Labels per axis: at most this many, so that they never crowd at 800 × 600 (issue 20 §5: ≤ 6–8).
constexpr int max_labels = 7;

std::string device_for(const std::string& path) {
  auto ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return "pngcairo";
  if (ext == ".svg") return "svgcairo";
  if (ext == ".pdf") return "pdfcairo";
  throw std::runtime_error(path + ": unknown figure format '" + ext + "' (use .png, .svg or .pdf)");
}

// A series in plot coordinates: log10 of y for log_y figures, the plane for polar ones. lo is −inf
// where a log band or bar reaches zero or below (drawn down to the frame's bottom).
struct Prepared {
  std::vector<PLFLT> x, y, lo, hi;
  std::vector<std::size_t> index;  // of each point in the series: a gap where points were left out
};

Prepared prepare(const Series& s, const Figure& f) {
  Prepared p;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const double minus_inf = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    double x = s.x[i], y = s.y[i];
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    double e = (i < s.yerr.size() && std::isfinite(s.yerr[i])) ? s.yerr[i] : 0.0;
    double lo = y - e, hi = y + e;
    if (f.polar) {
      // r(θ) → plane; the π-periodic quantity is drawn over the full circle by the caller.
      const double r = y;
      y = r * std::sin(x);
      x = r * std::cos(x);
      lo = hi = y;
    } else if (f.log_y) {
      if (y <= 0.0) continue;
      lo = lo > 0.0 ? std::log10(lo) : minus_inf;
      hi = std::log10(hi);
      y = std::log10(y);
    }
    p.x.push_back(x);
    p.y.push_back(y);
    p.lo.push_back(lo);
    p.hi.push_back(hi);
    p.index.push_back(i);
  }
  return p;
}

// The smallest step 1, 2 or 5 × 10^k that leaves at most max_labels multiples in [lo, hi].
double nice_step(double lo, double hi) {
  const double span = hi - lo;
  double step = std::pow(10.0, std::floor(std::log10(span / max_labels)));
  for (int i = 0; i < 12; ++i) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double s = m * step;
      if (std::floor(hi / s + 1e-9) - std::ceil(lo / s - 1e-9) + 1 <= max_labels) return s;
    }
    step *= 10.0;
  }
  return span;
}

std::vector<double> multiples(double lo, double hi, double step) {
  std::vector<double> out;
  for (double k = std::ceil(lo / step - 1e-9); k <= std::floor(hi / step + 1e-9); k += 1.0) {
    const double v = k * step;
    out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return out;
}

struct Ranges {
  double xmin, xmax, ymin, ymax;
};

// The frame's ranges from the data series (model series only when there is nothing else), with the
// figure's fixed limits, pads and headroom applied. Throws when there is no finite point.
Ranges ranges_of(const Figure& f, const std::vector<Prepared>& data, const std::string& what) {
  const double inf = std::numeric_limits<double>::infinity();
  bool any_data = false;
  for (std::size_t s = 0; s < data.size(); ++s) any_data = any_data || (!f.series[s].model && !data[s].x.empty());
  auto counts = [&](std::size_t s) { return !data[s].x.empty() && (!f.series[s].model || !any_data); };
  Ranges r{inf, -inf, inf, -inf};
  for (std::size_t s = 0; s < data.size(); ++s)
    if (counts(s))
      for (double x : data[s].x) r.xmin = std::min(r.xmin, x), r.xmax = std::max(r.xmax, x);
  if (!std::isfinite(r.xmin)) throw std::runtime_error(what + ": nothing to plot (no finite data)");
  const bool fixed_x0 = !f.polar && std::isfinite(f.x_min), fixed_x1 = !f.polar && std::isfinite(f.x_max);
  if (fixed_x0) r.xmin = f.x_min;
  if (fixed_x1) r.xmax = f.x_max;
  // y from the points inside the x range (a zoomed view takes the y range of what it shows).
  for (std::size_t s = 0; s < data.size(); ++s) {
    if (!counts(s)) continue;
    const auto& p = data[s];
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      if (!f.polar && (p.x[i] < r.xmin || p.x[i] > r.xmax)) continue;
      r.ymin = std::min(r.ymin, p.y[i]);
      r.ymax = std::max(r.ymax, p.y[i]);
      if (std::isfinite(p.lo[i])) r.ymin = std::min(r.ymin, p.lo[i]);
      if (std::isfinite(p.hi[i])) r.ymax = std::max(r.ymax, p.hi[i]);
    }
  }
  if (!std::isfinite(r.ymin)) throw std::runtime_error(what + ": nothing to plot (no finite data in the x range)");
  if (f.polar) {
    const double m = std::max({std::abs(r.xmin), std::abs(r.xmax), std::abs(r.ymin), std::abs(r.ymax)}) * 1.1;
    return {-m, m, -m, m};
  }
  if (f.log_y && f.max_decades > 0.0) r.ymin = std::max(r.ymin, r.ymax - f.max_decades);
  if (r.xmax <= r.xmin) r.xmax = r.xmin + 1.0;
  if (r.ymax <= r.ymin) {  // one value: a decade (log) or a unit around it
    r.ymin -= 0.5;
    r.ymax += 0.5;
  }
  const double px = f.pad_x * (r.xmax - r.xmin);
  if (!fixed_x0) r.xmin -= px;
  if (!fixed_x1) r.xmax += px;
  r.ymax += f.headroom * (r.ymax - r.ymin);
  const double pad = 0.05 * (r.ymax - r.ymin);
  r.ymin -= pad;
  r.ymax += pad;
  auto y_as_plotted = [&](double v) {
    return f.log_y ? (v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v;
  };
  if (std::isfinite(y_as_plotted(f.y_min))) r.ymin = y_as_plotted(f.y_min);
  if (std::isfinite(y_as_plotted(f.y_max))) r.ymax = y_as_plotted(f.y_max);
  if (r.ymax <= r.ymin) throw std::runtime_error(what + ": the fixed y range is empty");
  return r;
}

// Log axis: labels at every k-th decade (k = 1, 2, 5, 10, ...: at most max_labels), the 2 and 5
// (or 3) of each decade as well when fewer than three decades are labelled. Returns the labelled log10 values.
std::vector<double> draw_log_y_axis(double ymin, double ymax) {
  double k = 1.0;
  while (std::floor(ymax / k + 1e-9) - std::ceil(ymin / k - 1e-9) + 1 > max_labels) {
    const double m = k / std::pow(10.0, std::floor(std::log10(k) + 1e-9));
    k *= (m == 2.0) ? 2.5 : 2.0;  // 1, 2, 5, 10, 20, 50, ...
  }
  // Ticks: every decade with the 2..9 minor ticks when k = 1; otherwise a major tick at each
  // label and a minor one per decade (or per 10 decades beyond 10 per label).
  if (k == 1.0) {
    plbox("", 0.0, 0, "bcstl", 0.0, 0);
  } else {
    plbox("", 0.0, 0, "bcst", k, k <= 10.0 ? static_cast<PLINT>(k) : static_cast<PLINT>(k / 10.0));
  }
  std::vector<double> labels;
  for (double v : multiples(ymin, ymax, k)) {
    char text[32];
    const long d = std::lround(v);
    if (d == 0) {
      std::snprintf(text, sizeof text, "1");
    } else if (d == 1) {
      std::snprintf(text, sizeof text, "10");
    } else {
      std::snprintf(text, sizeof text, "10#u%ld#d", d);
    }
    plmtex("lv", 0.6, (v - ymin) / (ymax - ymin), 1.0, text);
    labels.push_back(v);
  }
  if (labels.size() < 3) {
    // Within about two decades the decade labels alone are too few to read values off: the 2 and
    // 5 of each decade too, as plain numbers (or the 3 alone when that would make too many).
    for (const std::vector<double>& mantissas : {std::vector<double>{2.0, 5.0}, std::vector<double>{3.0}}) {
      std::vector<double> extra;
      for (double d = std::floor(ymin); d <= std::ceil(ymax); d += 1.0)
        for (double m : mantissas) {
          const double ly = d + std::log10(m);
          if (ly > ymin && ly < ymax) extra.push_back(ly);
        }
      if (labels.size() + extra.size() > static_cast<std::size_t>(max_labels) && mantissas.size() > 1) continue;
      for (double ly : extra) {
        char text[32];
        std::snprintf(text, sizeof text, "%g", std::pow(10.0, ly));
        plmtex("lv", 0.6, (ly - ymin) / (ymax - ymin), 1.0, text);
        labels.push_back(ly);
      }
      break;
    }
    std::sort(labels.begin(), labels.end());
  }
  return labels;
}

// Characters of a PLplot text as drawn (UTF-8 continuation bytes and #u/#d escapes take no room).
std::size_t drawn_length(const std::string& t) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '#' && i + 1 < t.size() && (t[i + 1] == 'u' || t[i + 1] == 'd')) {
      ++i;
      continue;
    }
    n += (static_cast<unsigned char>(t[i]) & 0xc0) != 0x80;
  }
  return n;
}

// The inside corner of the frame where the legend covers the fewest points and line segments of
// the figure. The legend's size is estimated from its text (PLplot gives it only once drawn): a
// character is about 0.6 of the character height wide, a row 2 × 0.9 character heights high.
PLINT legend_corner(const std::vector<Prepared>& data, const Ranges& r, const std::vector<std::string>& texts) {
  PLFLT ch_default = 0, ch = 0, vx0 = 0, vx1 = 0, vy0 = 0, vy1 = 0, px0 = 0, px1 = 0, py0 = 0, py1 = 0;
  plgchr(&ch_default, &ch);  // mm
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  plgspa(&px0, &px1, &py0, &py1);  // the subpage in mm (the page, for render_figure)
  const double vw = (vx1 - vx0) * (px1 - px0), vh = (vy1 - vy0) * (py1 - py0);
  std::size_t longest = 0;
  for (const auto& t : texts) longest = std::max(longest, drawn_length(t));
  const double w = std::min(0.95, 0.1 + (3.0 + 0.6 * 0.9 * static_cast<double>(longest)) * ch / vw + 0.02);
  const double h = std::min(0.95, (1.8 * static_cast<double>(texts.size()) + 1.0) * ch / vh + 0.02);
  const PLINT corners[4] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                            PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  long best_count = -1;
  PLINT best = corners[0];
  for (PLINT c : corners) {
    const bool right = (c & PL_POSITION_RIGHT) != 0, top = (c & PL_POSITION_TOP) != 0;
    long count = 0;
    for (const auto& p : data)
      for (std::size_t i = 0; i < p.x.size(); ++i) {
        // Points and four points along each segment, so a line through the corner counts too.
        const int steps = i + 1 < p.x.size() ? 4 : 1;
        for (int k = 0; k < steps; ++k) {
          const double t = k / 4.0;
          const double x = k ? (1 - t) * p.x[i] + t * p.x[i + 1] : p.x[i];
          const double y = k ? (1 - t) * p.y[i] + t * p.y[i + 1] : p.y[i];
          const double u = (x - r.xmin) / (r.xmax - r.xmin), v = (y - r.ymin) / (r.ymax - r.ymin);
          if (u < 0 || u > 1 || v < 0 || v > 1) continue;
          const bool in_x = right ? u > 1 - w : u < w, in_y = top ? v > 1 - h : v < h;
          count += in_x && in_y;
        }
      }
    if (best_count < 0 || count < best_count) best_count = count, best = c;
  }
  return best;
}

void set_palette() {
  plscol0(1, 0, 0, 0);
  for (int c = 0; c < n_colours; ++c) plscol0(2 + c, series_colours[c][0], series_colours[c][1], series_colours[c][2]);
  plscol0(10, 120, 120, 120);
}
}  // namespace

std::array<double, 2> PlotFrame::pixel(double x, double y, bool log_y) const {
  if (log_y) y = std::log10(y);
  return {left + (x - xmin) / (xmax - xmin) * (right - left), bottom - (y - ymin) / (ymax - ymin) * (bottom - top)};
}

std::array<int, 3> series_colour(std::size_t s) {
  const auto& c = series_colours[s % n_colours];
  return {c[0], c[1], c[2]};
}

bool has_data(const Figure& f) {
  for (const auto& s : f.series)
    if (!prepare(s, f).x.empty()) return true;
  return false;
}

PlotFrame draw_figure_in_current_subpage(const Figure& f, int width, int height, const std::string& what) {
  std::vector<Prepared> data;
  for (const auto& s : f.series) data.push_back(prepare(s, f));
  const Ranges r = ranges_of(f, data, what);
  const double xmin = r.xmin, xmax = r.xmax, ymin = r.ymin, ymax = r.ymax;

  set_palette();
  plcol0(1);
  plschr(0.0, 1.15);  // a little above PLplot's default, legible at 800 × 600
  if (f.polar) {
    plvpas(0.1, 0.9, 0.3, 0.92, 1.0);  // square, with the bottom 30 % of the subpage for the legend
  } else {
    plvsta();
  }
  plwind(xmin, xmax, ymin, ymax);
  PlotFrame frame;
  if (f.polar) {
    plbox("bc", 0.0, 0, "bc", 0.0, 0);
  } else {
    const double xs = nice_step(xmin, xmax);
    plbox("bcnst", xs, 0, "", 0.0, 0);
    frame.x_labels = multiples(xmin, xmax, xs);
    if (f.log_y) {
      frame.y_labels = draw_log_y_axis(ymin, ymax);
    } else {
      const double ys = nice_step(ymin, ymax);
      plbox("", 0.0, 0, "bcnstv", ys, 0);
      frame.y_labels = multiples(ymin, ymax, ys);
    }
  }
  // Title and axis labels; the y label further out than PLplot's default, clear of wide tick labels.
  plmtex("t", 2.0, 0.5, 0.5, f.title.c_str());
  plmtex("b", 3.2, 0.5, 0.5, f.xlabel.c_str());
  plmtex("l", f.log_y ? 5.0 : 5.6, 0.5, 0.5, f.ylabel.c_str());
  {  // The viewport in normalised device coordinates (y up) → pixels (y down).
    PLFLT vx0 = 0, vx1 = 0, vy0 = 0, vy1 = 0;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    frame.left = vx0 * width;
    frame.right = vx1 * width;
    frame.top = (1.0 - vy1) * height;
    frame.bottom = (1.0 - vy0) * height;
    plgvpw(&vx0, &vx1, &vy0, &vy1);
    frame.xmin = vx0, frame.xmax = vx1, frame.ymin = vy0, frame.ymax = vy1;
  }
  // Error bands first, under every line and point; a band stops where points were left out (a
  // zero on a log axis), so that it does not bridge ranges without data.
  for (std::size_t s = 0; s < f.series.size(); ++s) {
    const auto& p = data[s];
    if (f.polar || !f.series[s].band || f.series[s].yerr.empty()) continue;
    const auto& c = series_colours[s % n_colours];
    plscol0a(band_slot, c[0], c[1], c[2], band_alpha);
    plcol0(band_slot);
    for (std::size_t a = 0; a < p.x.size();) {
      std::size_t b = a + 1;
      while (b < p.x.size() && p.index[b] == p.index[b - 1] + 1) ++b;
      if (b - a >= 2) {
        std::vector<PLFLT> bx, by;
        for (std::size_t i = a; i < b; ++i) bx.push_back(p.x[i]), by.push_back(std::min(p.hi[i], ymax));
        for (std::size_t i = b; i-- > a;) bx.push_back(p.x[i]), by.push_back(std::clamp(p.lo[i], ymin, ymax));
        plfill(static_cast<PLINT>(bx.size()), bx.data(), by.data());
      } else {  // an isolated point has no area to fill: its error bar, in the band's colour
        PLFLT x = p.x[a], lo = std::max(p.lo[a], ymin), hi = p.hi[a];
        plerry(1, &x, &lo, &hi);
      }
      a = b;
    }
  }
  if (f.polar) {
    // Reference circle r = 1 and the axes.
    std::vector<PLFLT> cx(181), cy(181);
    for (int i = 0; i <= 180; ++i) {
      cx[static_cast<std::size_t>(i)] = std::cos(2 * M_PI * i / 180);
      cy[static_cast<std::size_t>(i)] = std::sin(2 * M_PI * i / 180);
    }
    plcol0(10);
    pllsty(2);
    plline(181, cx.data(), cy.data());
    pllsty(1);
  }
  // Marker lines (e.g. f_max, the compressional axis).
  for (const auto& m : f.markers) {
    plcol0(10);
    pllsty(3);
    PLFLT xs[2], ys[2];
    if (f.polar) {
      const double rr = xmax;
      xs[0] = -rr * std::cos(m.at), ys[0] = -rr * std::sin(m.at);
      xs[1] = rr * std::cos(m.at), ys[1] = rr * std::sin(m.at);
    } else if (m.vertical) {
      xs[0] = xs[1] = m.at, ys[0] = ymin, ys[1] = ymax;
    } else {
      xs[0] = xmin, xs[1] = xmax, ys[0] = ys[1] = f.log_y ? std::log10(m.at) : m.at;
    }
    plline(2, xs, ys);
    pllsty(1);
  }
  // Series (models over the data range only: PLplot clips lines to the frame) and the legend.
  std::vector<PLINT> opt, text_colors, line_colors, line_styles, symbol_colors, symbol_numbers;
  std::vector<PLFLT> symbol_scales, line_widths;
  std::vector<std::string> texts;
  std::vector<const char*> text_ptrs, symbol_ptrs;
  for (std::size_t s = 0; s < f.series.size(); ++s) {
    const auto& p = data[s];
    const auto& series = f.series[s];
    const int colour = 2 + static_cast<int>(s % n_colours);
    plcol0(colour);
    const auto n = static_cast<PLINT>(p.x.size());
    if (n == 0) continue;
    plwidth(series.model ? 1.5 : 1.2);
    if (series.points) {
      plssym(0.0, 0.9);
      plpoin(n, p.x.data(), p.y.data(), 17);
      if (series.joined) plline(n, p.x.data(), p.y.data());
    } else {
      pllsty(series.dashed ? 2 : 1);
      plline(n, p.x.data(), p.y.data());
      pllsty(1);
    }
    plwidth(1.0);
    if (!f.polar && !series.yerr.empty() && !series.band) {
      std::vector<PLFLT> lo(p.lo);
      for (auto& v : lo) v = std::max(v, ymin);
      plerry(n, p.x.data(), lo.data(), p.hi.data());
    }
    if (!series.label.empty()) {
      opt.push_back(series.points ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE);
      texts.push_back(series.label);
      text_colors.push_back(1);
      line_colors.push_back(colour);
      line_styles.push_back(series.dashed ? 2 : 1);
      line_widths.push_back(1.5);
      symbol_colors.push_back(colour);
      symbol_scales.push_back(1.0);
      symbol_numbers.push_back(1);
    }
  }
  // Marker lines with a label go into the legend (grey dotted), where their text covers no data.
  for (const auto& m : f.markers) {
    if (m.label.empty()) continue;
    opt.push_back(PL_LEGEND_LINE);
    texts.push_back(m.label);
    text_colors.push_back(1);
    line_colors.push_back(10);
    line_styles.push_back(3);
    line_widths.push_back(1.0);
    symbol_colors.push_back(10);
    symbol_scales.push_back(1.0);
    symbol_numbers.push_back(1);
  }
  if (!texts.empty()) {
    for (const auto& t : texts) {
      text_ptrs.push_back(t.c_str());
      symbol_ptrs.push_back("•");
    }
    PLFLT lw = 0, lh = 0;
    const auto nl = static_cast<PLINT>(texts.size());
    // Polar: below the frame (the circle fills it); otherwise inside, in the emptiest corner.
    const PLINT where =
        f.polar ? (PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE) : (legend_corner(data, r, texts) | PL_POSITION_INSIDE);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, where, f.polar ? 0.0 : 0.02,
             f.polar ? 0.03 : 0.02, 0.1, 0, 1, 1, 0, 0, nl, opt.data(), 1.0, 0.9, 2.0, 0.0, text_colors.data(),
             text_ptrs.data(), nullptr, nullptr, nullptr, nullptr, line_colors.data(), line_styles.data(),
             line_widths.data(), symbol_colors.data(), symbol_scales.data(), symbol_numbers.data(), symbol_ptrs.data());
  }
  return frame;
}

PlotFrame render_figure(const Figure& f, const std::string& path, int width, int height) {
  const std::string device = device_for(path);
  {  // Refuse before PLplot opens a file.
    bool any = has_data(f);
    if (!any) throw std::runtime_error(path + ": nothing to plot (no finite data)");
  }
  const std::string tmp = path + ".tmp";
  plsdev(device.c_str());
  plsfnam(tmp.c_str());
  const std::string geometry = std::to_string(width) + "x" + std::to_string(height);
  plsetopt("geometry", geometry.c_str());
  plscolbg(255, 255, 255);
  plinit();
  pladv(0);
  PlotFrame frame;
  try {
    frame = draw_figure_in_current_subpage(f, width, height, path);
  } catch (...) {
    plend();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  plend();
  std::error_code ec;
  if (!std::filesystem::exists(tmp, ec) || std::filesystem::file_size(tmp, ec) == 0) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": the plotting library wrote nothing");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot move the figure into place");
  }
  return frame;
}

}  // namespace grancorr::analyze
