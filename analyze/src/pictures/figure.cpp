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
// PLplot colour-map-0 slots we set: 0 background, 1 axes/text, 2.. series.
constexpr int series_colours[][3] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},   {148, 103, 189},
                                     {255, 127, 14}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
constexpr int n_colours = 8;

std::string device_for(const std::string& path) {
  auto ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return "pngcairo";
  if (ext == ".svg") return "svgcairo";
  if (ext == ".pdf") return "pdfcairo";
  throw std::runtime_error(path + ": unknown figure format '" + ext + "' (use .png, .svg or .pdf)");
}

struct Prepared {
  std::vector<PLFLT> x, y, lo, hi;
};

Prepared prepare(const Series& s, const Figure& f) {
  Prepared p;
  const std::size_t n = std::min(s.x.size(), s.y.size());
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
      lo = lo > 0.0 ? std::log10(lo) : std::log10(y) - 1.0;
      hi = std::log10(hi);
      y = std::log10(y);
    }
    p.x.push_back(x);
    p.y.push_back(y);
    p.lo.push_back(lo);
    p.hi.push_back(hi);
  }
  return p;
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

PlotFrame render_figure(const Figure& f, const std::string& path, int width, int height) {
  const std::string device = device_for(path);
  std::vector<Prepared> data;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const auto& s : f.series) {
    data.push_back(prepare(s, f));
    const auto& p = data.back();
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      xmin = std::min(xmin, p.x[i]);
      xmax = std::max(xmax, p.x[i]);
      ymin = std::min({ymin, p.y[i], p.lo[i]});
      ymax = std::max({ymax, p.y[i], p.hi[i]});
    }
  }
  if (!std::isfinite(xmin) || !std::isfinite(ymin))
    throw std::runtime_error(path + ": nothing to plot (no finite data)");
  if (f.polar) {
    const double r = std::max({std::abs(xmin), std::abs(xmax), std::abs(ymin), std::abs(ymax)}) * 1.1;
    xmin = ymin = -r;
    xmax = ymax = r;
  }
  if (xmax <= xmin) xmax = xmin + 1.0;
  if (ymax <= ymin) ymax = ymin + 1.0;
  if (!f.polar) {
    const double px = f.pad_x * (xmax - xmin);
    xmin -= px;
    xmax += px;
    ymax += f.headroom * (ymax - ymin);
  }
  const double pad = 0.05 * (ymax - ymin);
  if (!f.polar) {
    ymin -= pad;
    ymax += pad;
  }

  const std::string tmp = path + ".tmp";
  plsdev(device.c_str());
  plsfnam(tmp.c_str());
  const std::string geometry = std::to_string(width) + "x" + std::to_string(height);
  plsetopt("geometry", geometry.c_str());
  plscolbg(255, 255, 255);
  plscol0(1, 0, 0, 0);
  for (int c = 0; c < n_colours; ++c) plscol0(2 + c, series_colours[c][0], series_colours[c][1], series_colours[c][2]);
  plscol0(10, 120, 120, 120);
  plinit();
  plcol0(1);
  plenv(xmin, xmax, ymin, ymax, f.polar ? 1 : 0, f.polar ? -1 : (f.log_y ? 20 : 0));
  pllab(f.xlabel.c_str(), f.ylabel.c_str(), f.title.c_str());
  if (f.log_y && !f.polar && ymax - ymin < 2.0) {
    // PLplot labels a log axis at decades only: within two decades that leaves one label or none,
    // so the 2 and 5 of each decade are labelled too (as plain numbers, beside the ticks).
    for (double k = std::floor(ymin); k <= std::ceil(ymax); k += 1.0)
      for (double m : {2.0, 5.0}) {
        const double ly = k + std::log10(m);
        if (ly <= ymin || ly >= ymax) continue;
        char text[32];
        std::snprintf(text, sizeof text, "%g", m * std::pow(10.0, k));
        plmtex("lv", 0.5, (ly - ymin) / (ymax - ymin), 1.0, text);
      }
  }
  PlotFrame frame;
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
      const double r = xmax;
      xs[0] = -r * std::cos(m.at), ys[0] = -r * std::sin(m.at);
      xs[1] = r * std::cos(m.at), ys[1] = r * std::sin(m.at);
    } else if (m.vertical) {
      xs[0] = xs[1] = m.at, ys[0] = ymin, ys[1] = ymax;
    } else {
      xs[0] = xmin, xs[1] = xmax, ys[0] = ys[1] = f.log_y ? std::log10(m.at) : m.at;
    }
    plline(2, xs, ys);
    pllsty(1);
    if (!m.label.empty()) {
      plcol0(1);
      // Just inside the frame, at 90 % of the line, so it does not run into the title.
      const double lx = xs[0] + 0.9 * (xs[1] - xs[0]), ly = ys[0] + 0.9 * (ys[1] - ys[0]);
      plptex(lx, ly, 0.0, 0.0, m.vertical && !f.polar ? 1.05 : 0.0, m.label.c_str());
    }
  }
  // Series and the legend.
  std::vector<PLINT> opt, text_colors, line_colors, line_styles, symbol_colors, symbol_numbers;
  std::vector<PLFLT> symbol_scales, line_widths;
  std::vector<std::string> texts;
  std::vector<const char*> text_ptrs, symbol_ptrs;
  for (std::size_t s = 0; s < f.series.size(); ++s) {
    const auto& p = data[s];
    const int colour = 2 + static_cast<int>(s % n_colours);
    plcol0(colour);
    const auto n = static_cast<PLINT>(p.x.size());
    if (n == 0) continue;
    if (f.series[s].points) {
      plpoin(n, p.x.data(), p.y.data(), 17);
      if (f.series[s].joined) plline(n, p.x.data(), p.y.data());
    } else {
      pllsty(f.series[s].dashed ? 2 : 1);
      plline(n, p.x.data(), p.y.data());
      pllsty(1);
    }
    if (!f.polar && !f.series[s].yerr.empty()) plerry(n, p.x.data(), p.lo.data(), p.hi.data());
    if (!f.series[s].label.empty()) {
      opt.push_back(f.series[s].points ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE);
      texts.push_back(f.series[s].label);
      text_colors.push_back(1);
      line_colors.push_back(colour);
      line_styles.push_back(f.series[s].dashed ? 2 : 1);
      line_widths.push_back(1.0);
      symbol_colors.push_back(colour);
      symbol_scales.push_back(1.0);
      symbol_numbers.push_back(1);
    }
  }
  if (!texts.empty()) {
    for (const auto& t : texts) {
      text_ptrs.push_back(t.c_str());
      symbol_ptrs.push_back("•");
    }
    PLFLT lw = 0, lh = 0;
    const auto nl = static_cast<PLINT>(texts.size());
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.02, 0.02, 0.1, 0, 1, 1, 0, 0, nl, opt.data(),
             1.0, 1.0, 2.0, 0.0, text_colors.data(), text_ptrs.data(), nullptr, nullptr, nullptr, nullptr,
             line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(), symbol_scales.data(),
             symbol_numbers.data(), symbol_ptrs.data());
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
