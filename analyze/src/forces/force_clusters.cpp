#include "grancorr/analyze/forces/force_clusters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grancorr::analyze {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// Per-frame row of ForceNetworkStatistics.
enum Row : std::size_t {
  r_twok,
  r_contacting,
  r_grains,
  r_clusters,
  r_sum_s,
  r_sum_s2,
  r_sum_rg,
  r_n_rg,
  r_largest,
  r_wraps
};
}  // namespace

FrameNetwork find_clusters(std::span<const std::int32_t> pair, std::size_t grains, std::span<const double> position,
                           const formats::LeesEdwardsBox& box) {
  if (pair.size() % 2 != 0) throw std::invalid_argument("force network: pair array has odd length");
  if (position.size() != 2 * grains) {
    throw std::invalid_argument("force network: " + std::to_string(position.size()) + " position values for " +
                                std::to_string(grains) + " grains");
  }
  const std::size_t k = pair.size() / 2;
  FrameNetwork net;
  net.contacts = k;
  net.degree.assign(grains, 0);
  net.label.assign(grains, -1);
  for (std::size_t c = 0; c < k; ++c) {
    const std::int64_t i = pair[2 * c], j = pair[2 * c + 1];
    const auto n = static_cast<std::int64_t>(grains);
    if (i < 0 || j < 0 || i >= n || j >= n) {
      throw std::invalid_argument("force network: contact " + std::to_string(c) + " (" + std::to_string(i) + ", " +
                                  std::to_string(j) + ") outside the " + std::to_string(grains) + " grains");
    }
    if (i == j)
      throw std::invalid_argument("force network: contact " + std::to_string(c) + " joins grain " + std::to_string(i) +
                                  " to itself");
    ++net.degree[static_cast<std::size_t>(i)];
    ++net.degree[static_cast<std::size_t>(j)];
  }
  // Adjacency (CSR): neighbour grain and contact index.
  std::vector<std::size_t> start(grains + 1, 0);
  for (std::size_t g = 0; g < grains; ++g) start[g + 1] = start[g] + static_cast<std::size_t>(net.degree[g]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  std::vector<std::int32_t> nbr(2 * k);
  for (std::size_t c = 0; c < k; ++c) {
    const auto i = static_cast<std::size_t>(pair[2 * c]), j = static_cast<std::size_t>(pair[2 * c + 1]);
    nbr[fill[i]++] = static_cast<std::int32_t>(j);
    nbr[fill[j]++] = static_cast<std::int32_t>(i);
  }
  // A discrepancy around a cycle is a non-zero lattice vector, of length ≥ min(Lx, Ly); rounding
  // errors are ~1e-12 of that.
  const double wrap_tol = 0.5 * std::min(box.Lx, box.Ly);
  std::vector<double> ux(grains), uy(grains);
  std::vector<std::size_t> queue;
  queue.reserve(grains);
  for (std::size_t root = 0; root < grains; ++root) {
    if (net.degree[root] == 0 || net.label[root] >= 0) continue;
    const auto id = static_cast<std::int32_t>(net.clusters.size());
    Cluster cl;
    queue.clear();
    queue.push_back(root);
    net.label[root] = id;
    ux[root] = position[2 * root];
    uy[root] = position[2 * root + 1];
    std::size_t ends = 0;  // adjacency entries visited (each contact twice)
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t i = queue[q];
      for (std::size_t a = start[i]; a < start[i + 1]; ++a) {
        ++ends;
        const auto j = static_cast<std::size_t>(nbr[a]);
        const auto d = box.minimum_image(position[2 * j] - position[2 * i], position[2 * j + 1] - position[2 * i + 1]);
        if (net.label[j] < 0) {
          net.label[j] = id;
          ux[j] = ux[i] + d.x;
          uy[j] = uy[i] + d.y;
          queue.push_back(j);
        } else if (std::abs(ux[j] - ux[i] - d.x) > wrap_tol || std::abs(uy[j] - uy[i] - d.y) > wrap_tol) {
          cl.wraps = true;
        }
      }
    }
    cl.size = queue.size();
    cl.contacts = ends / 2;
    double sx = 0.0, sy = 0.0;
    for (auto g : queue) {
      sx += ux[g];
      sy += uy[g];
    }
    const double s = static_cast<double>(cl.size);
    cl.cx = sx / s;
    cl.cy = sy / s;
    if (cl.wraps) {
      cl.rg = nan;
    } else {
      double r2 = 0.0;
      for (auto g : queue) r2 += (ux[g] - cl.cx) * (ux[g] - cl.cx) + (uy[g] - cl.cy) * (uy[g] - cl.cy);
      cl.rg = std::sqrt(r2 / s);
    }
    net.contacting += cl.size;
    net.clusters.push_back(cl);
  }
  return net;
}

ForceNetworkStatistics::ForceNetworkStatistics(const NetworkOptions& options) : options_(options) {}

void ForceNetworkStatistics::add(std::span<const std::int32_t> pair, std::size_t grains,
                                 std::span<const double> position, const formats::LeesEdwardsBox& box) {
  add(find_clusters(pair, grains, position, box));
}

void ForceNetworkStatistics::add(const FrameNetwork& net) {
  double row[row_width] = {};
  row[r_twok] = 2.0 * static_cast<double>(net.contacts);
  row[r_contacting] = static_cast<double>(net.contacting);
  row[r_grains] = static_cast<double>(net.degree.size());
  for (auto d : net.degree) {
    const auto k = static_cast<std::size_t>(d);
    if (degree_count_.size() <= k) degree_count_.resize(k + 1, 0.0);
    degree_count_[k] += 1.0;
  }
  for (const auto& c : net.clusters) {
    const double s = static_cast<double>(c.size);
    row[r_clusters] += 1.0;
    row[r_sum_s] += s;
    row[r_sum_s2] += s * s;
    row[r_largest] = std::max(row[r_largest], s);
    if (size_count_.size() <= c.size) {
      size_count_.resize(c.size + 1, 0.0);
      rg_sum_by_size_.resize(c.size + 1, 0.0);
      rg_n_by_size_.resize(c.size + 1, 0.0);
    }
    size_count_[c.size] += 1.0;
    if (c.wraps) {
      row[r_wraps] += 1.0;
    } else {
      row[r_sum_rg] += c.rg;
      row[r_n_rg] += 1.0;
      rg_sum_by_size_[c.size] += c.rg;
      rg_n_by_size_[c.size] += 1.0;
    }
  }
  rows_.insert(rows_.end(), row, row + row_width);
}

void ForceNetworkStatistics::merge(const ForceNetworkStatistics& later) {
  rows_.insert(rows_.end(), later.rows_.begin(), later.rows_.end());
  auto add_into = [](std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() < b.size()) a.resize(b.size(), 0.0);
    for (std::size_t k = 0; k < b.size(); ++k) a[k] += b[k];
  };
  add_into(degree_count_, later.degree_count_);
  add_into(size_count_, later.size_count_);
  add_into(rg_sum_by_size_, later.rg_sum_by_size_);
  add_into(rg_n_by_size_, later.rg_n_by_size_);
}

NetworkResult ForceNetworkStatistics::finish() const {
  NetworkResult r;
  r.frames = frames();
  if (r.frames == 0) throw std::invalid_argument("force network: no frames");
  support::BlockSeries series(row_width, options_.max_blocks);
  std::vector<double> twok(r.frames), s2(r.frames);
  double total[row_width] = {};
  double wrapping_frames = 0.0;
  for (std::size_t t = 0; t < r.frames; ++t) {
    const std::span<const double> row(rows_.data() + t * row_width, row_width);
    series.add(row);
    twok[t] = row[r_twok];
    s2[t] = row[r_sum_s2];
    for (std::size_t k = 0; k < row_width; ++k) total[k] += row[k];
    if (row[r_wraps] > 0) wrapping_frames += 1.0;
  }
  if (!(total[r_contacting] > 0.0)) throw std::invalid_argument("force network: no contacts in the selected frames");
  const double tau =
      std::max(support::integrated_autocorrelation_time(twok), support::integrated_autocorrelation_time(s2));
  const support::BlockGroups groups = support::block_groups_for(series, tau, r.frames, r.blocks);
  const auto jk = support::jackknife(groups, [](std::span<const double> t, std::vector<double>& out) {
    auto ratio = [](double a, double b) { return b > 0.0 ? a / b : nan; };
    out = {ratio(t[r_twok], t[r_contacting]), ratio(t[r_sum_s], t[r_clusters]), ratio(t[r_sum_s2], t[r_sum_s]),
           ratio(t[r_sum_rg], t[r_n_rg])};
  });
  r.z = jk.value[0];
  r.z_error = jk.error[0];
  r.mean_size = jk.value[1];
  r.mean_size_error = jk.error[1];
  r.weighted_size = jk.value[2];
  r.weighted_size_error = jk.error[2];
  r.mean_rg = jk.value[3];
  r.mean_rg_error = jk.error[3];
  const double frames = static_cast<double>(r.frames);
  r.contacting_fraction = total[r_contacting] / total[r_grains];
  for (double c : degree_count_) r.degree_fraction.push_back(c / total[r_grains]);
  for (std::size_t s = 0; s < size_count_.size(); ++s) {
    if (size_count_[s] == 0.0) continue;
    r.sizes.push_back(static_cast<std::int64_t>(s));
    r.clusters_per_frame.push_back(size_count_[s] / frames);
    r.rg_by_size.push_back(rg_n_by_size_[s] > 0 ? rg_sum_by_size_[s] / rg_n_by_size_[s] : nan);
  }
  r.clusters_mean = total[r_clusters] / frames;
  r.largest_mean = total[r_largest] / frames;
  r.wrapping_frame_fraction = wrapping_frames / frames;
  r.wrapping_clusters = static_cast<std::size_t>(total[r_wraps]);
  return r;
}

}  // namespace grancorr::analyze
