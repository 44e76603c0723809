// Tests of force-network clusters and coordination (analyze/force_clusters.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "grancorr/analyze/forces/force_clusters.hpp"

using namespace grancorr::analyze;
using grancorr::formats::LeesEdwardsBox;

namespace {

// Brute-force union-find: no path compression, no ranks, one pass per contact.
std::vector<std::size_t> brute_roots(const std::vector<std::int32_t>& pair, std::size_t n) {
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i];
    return i;
  };
  for (std::size_t c = 0; c < pair.size() / 2; ++c) {
    const auto a = find(static_cast<std::size_t>(pair[2 * c])), b = find(static_cast<std::size_t>(pair[2 * c + 1]));
    if (a != b) parent[a] = b;
  }
  std::vector<std::size_t> root(n);
  for (std::size_t i = 0; i < n; ++i) root[i] = find(i);
  return root;
}

// Radius of gyration of the given (unwrapped) points.
double rg_of(const std::vector<std::pair<double, double>>& pts) {
  double cx = 0, cy = 0;
  for (auto [x, y] : pts) {
    cx += x;
    cy += y;
  }
  cx /= static_cast<double>(pts.size());
  cy /= static_cast<double>(pts.size());
  double s = 0;
  for (auto [x, y] : pts) s += (x - cx) * (x - cx) + (y - cy) * (y - cy);
  return std::sqrt(s / static_cast<double>(pts.size()));
}

}  // namespace

TEST_CASE("clusters agree with a brute-force union-find on random contact graphs", "[force][clusters]") {
  std::mt19937_64 rng(17);
  const LeesEdwardsBox box{30.0, 30.0, 11.0};
  for (int trial = 0; trial < 40; ++trial) {
    const std::size_t n = 50 + static_cast<std::size_t>(trial) * 7;
    const std::size_t k = static_cast<std::size_t>(trial % 8) * n / 6;  // from no contact to supercritical
    std::uniform_int_distribution<std::int32_t> g(0, static_cast<std::int32_t>(n) - 1);
    std::uniform_real_distribution<double> u(-15.0, 15.0);
    std::vector<std::int32_t> pair;
    while (pair.size() < 2 * k) {
      const auto a = g(rng), b = g(rng);
      if (a == b) continue;
      pair.push_back(a);
      pair.push_back(b);
    }
    std::vector<double> pos(2 * n);
    for (auto& x : pos) x = u(rng);
    const auto net = find_clusters(pair, n, pos, box);
    const auto root = brute_roots(pair, n);
    // Same partition of the contacting grains; isolated grains unlabelled.
    std::map<std::size_t, std::int32_t> root_to_label;
    std::map<std::int32_t, std::size_t> size_of;
    for (std::size_t i = 0; i < n; ++i) {
      const bool isolated = net.degree[i] == 0;
      CHECK((net.label[i] < 0) == isolated);
      if (isolated) continue;
      auto [it, inserted] = root_to_label.emplace(root[i], net.label[i]);
      if (!inserted) CHECK(it->second == net.label[i]);
      ++size_of[net.label[i]];
    }
    CHECK(root_to_label.size() == net.clusters.size());
    std::set<std::int32_t> labels;
    for (const auto& [r, l] : root_to_label) labels.insert(l);
    CHECK(labels.size() == root_to_label.size());  // distinct components never share a label
    std::size_t contacts = 0, contacting = 0;
    for (std::size_t c = 0; c < net.clusters.size(); ++c) {
      CHECK(net.clusters[c].size == size_of[static_cast<std::int32_t>(c)]);
      contacts += net.clusters[c].contacts;
      contacting += net.clusters[c].size;
    }
    CHECK(contacts == k);
    CHECK(contacting == net.contacting);
  }
}

TEST_CASE("radius of gyration of clusters wrapping across the Lees–Edwards boundary", "[force][clusters]") {
  // Grains placed in unwrapped space around a centre near a corner of the cell, contacts between
  // pairs closer than 1.3 (a geometric contact graph, with cycles), then positions wrapped into
  // the sheared cell. Each cluster's R_g must equal that of its unwrapped points, and no cluster
  // may be flagged as winding (all are far smaller than the cell).
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 30; ++trial) {
    const LeesEdwardsBox box{24.0, 20.0, std::uniform_real_distribution<double>(0.0, 24.0)(rng)};
    std::uniform_real_distribution<double> off(-3.0, 3.0);
    const double cx = (trial % 2 ? 0.5 : -0.5) * box.Lx + off(rng) * 0.3;  // straddle x and y edges
    const double cy = (trial % 3 ? 0.5 : -0.5) * box.Ly + off(rng) * 0.3;
    const std::size_t n = 40;
    std::vector<std::pair<double, double>> un(n);
    for (auto& p : un) p = {cx + off(rng), cy + off(rng)};
    std::vector<std::int32_t> pair;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if (std::hypot(un[i].first - un[j].first, un[i].second - un[j].second) < 1.3) {
          pair.push_back(static_cast<std::int32_t>(i));
          pair.push_back(static_cast<std::int32_t>(j));
        }
    std::vector<double> pos(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      double x = un[i].first, y = un[i].second;
      box.wrap(x, y);
      pos[2 * i] = x;
      pos[2 * i + 1] = y;
    }
    const auto net = find_clusters(pair, n, pos, box);
    bool crossing = false;
    for (std::size_t c = 0; c < net.clusters.size(); ++c) {
      std::vector<std::pair<double, double>> members;
      double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
      for (std::size_t i = 0; i < n; ++i)
        if (net.label[i] == static_cast<std::int32_t>(c)) {
          members.push_back(un[i]);
          xmin = std::min(xmin, pos[2 * i]);
          xmax = std::max(xmax, pos[2 * i]);
          ymin = std::min(ymin, pos[2 * i + 1]);
          ymax = std::max(ymax, pos[2 * i + 1]);
        }
      CHECK_FALSE(net.clusters[c].wraps);
      CHECK(net.clusters[c].rg == Approx(rg_of(members)).margin(1e-9));
      // Wrapped members spread over more than half the cell: the cluster is split by an edge.
      if (xmax - xmin > 0.5 * box.Lx || ymax - ymin > 0.5 * box.Ly) crossing = true;
    }
    CHECK(crossing);  // the construction puts a cluster across an edge in every trial
  }
}

TEST_CASE("a chain closed through the sheared boundary winds around the cell", "[force][clusters]") {
  // u_k = (x0 + k Δ/n, −Ly/2 + k Ly/n): consecutive grains are ~1 apart, and the last one touches
  // the image of the first across the top boundary, which the Lees–Edwards shift Δ places at
  // u_0 + (Δ, Ly). With the closing contact the cluster percolates (wraps, R_g undefined);
  // without it the open chain has the R_g of its unwrapped points.
  const LeesEdwardsBox box{20.0, 16.0, 6.4};
  const std::size_t n = 16;
  std::vector<std::pair<double, double>> un(n);
  std::vector<double> pos(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    un[k] = {-3.0 + static_cast<double>(k) * box.offset / n,
             -0.5 * box.Ly + 0.25 + static_cast<double>(k) * box.Ly / n};
    double x = un[k].first, y = un[k].second;
    box.wrap(x, y);
    pos[2 * k] = x;
    pos[2 * k + 1] = y;
  }
  std::vector<std::int32_t> chain;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    chain.push_back(static_cast<std::int32_t>(k));
    chain.push_back(static_cast<std::int32_t>(k + 1));
  }
  const auto open = find_clusters(chain, n, pos, box);
  REQUIRE(open.clusters.size() == 1);
  CHECK_FALSE(open.clusters[0].wraps);
  CHECK(open.clusters[0].rg == Approx(rg_of(un)).margin(1e-9));
  auto ring = chain;
  ring.push_back(static_cast<std::int32_t>(n - 1));
  ring.push_back(0);
  const auto closed = find_clusters(ring, n, pos, box);
  REQUIRE(closed.clusters.size() == 1);
  CHECK(closed.clusters[0].wraps);
  CHECK(std::isnan(closed.clusters[0].rg));
  // The closing contact is a genuine short contact through the sheared boundary.
  const auto d = box.minimum_image(pos[0] - pos[2 * (n - 1)], pos[1] - pos[2 * (n - 1) + 1]);
  CHECK(std::hypot(d.x, d.y) < 1.5);
  CHECK(box.image_y(pos[1] - pos[2 * (n - 1) + 1]) != 0.0);
  // Statistics: the percolating frame is counted, and its cluster kept out of the R_g mean.
  ForceNetworkStatistics s;
  s.add(closed);
  s.add(open);
  const auto r = s.finish();
  CHECK(r.wrapping_clusters == 1);
  CHECK(r.wrapping_frame_fraction == Approx(0.5));
  CHECK(r.mean_rg == Approx(rg_of(un)).margin(1e-9));  // only the open chain has an R_g
}

TEST_CASE("coordination and cluster-size statistics on hand-made frames", "[force][clusters][coordination]") {
  // Frame 1 (8 grains): a star 0–{1,2,3} and a pair 4–5; grains 6, 7 without contacts.
  // K = 4, contacting 6: z = 8/6. Clusters of sizes 4 and 2.
  // Frame 2: one pair 0–1 only: z = 1, one cluster of size 2.
  const LeesEdwardsBox box{10, 10, 0};
  std::vector<double> pos(16);
  for (std::size_t i = 0; i < 8; ++i) {
    pos[2 * i] = static_cast<double>(i);
    pos[2 * i + 1] = 0.0;
  }
  const std::vector<std::int32_t> f1{0, 1, 0, 2, 3, 0, 4, 5}, f2{0, 1};
  const auto net = find_clusters(f1, 8, pos, box);
  CHECK(net.contacting == 6);
  CHECK(net.degree == std::vector<std::int32_t>{3, 1, 1, 1, 1, 1, 0, 0});
  REQUIRE(net.clusters.size() == 2);
  CHECK(net.clusters[0].size == 4);
  CHECK(net.clusters[0].contacts == 3);
  CHECK(net.clusters[1].size == 2);
  CHECK(net.clusters[1].rg == Approx(0.5));
  ForceNetworkStatistics a, b;
  a.add(f1, 8, pos, box);
  b.add(f2, 8, pos, box);
  ForceNetworkStatistics ab = a;
  ab.merge(b);
  const auto r = ab.finish();
  CHECK(r.frames == 2);
  CHECK(r.z == Approx(10.0 / 8.0));  // pooled: 2K = 8 + 2, contacting = 6 + 2
  CHECK(r.contacting_fraction == Approx(8.0 / 16.0));
  REQUIRE(r.degree_fraction.size() == 4);
  CHECK(r.degree_fraction[0] == Approx(8.0 / 16.0));
  CHECK(r.degree_fraction[1] == Approx(7.0 / 16.0));
  CHECK(r.degree_fraction[3] == Approx(1.0 / 16.0));
  CHECK(r.sizes == std::vector<std::int64_t>{2, 4});
  CHECK(r.clusters_per_frame == std::vector<double>{1.0, 0.5});
  CHECK(r.mean_size == Approx(8.0 / 3.0));
  CHECK(r.weighted_size == Approx((16.0 + 4.0 + 4.0) / 8.0));
  CHECK(r.largest_mean == Approx(3.0));
  CHECK(r.clusters_mean == Approx(1.5));
  CHECK(r.rg_by_size[0] == Approx(0.5));
  CHECK(r.wrapping_clusters == 0);
}

TEST_CASE("bad contact graphs are rejected", "[force][clusters]") {
  const LeesEdwardsBox box{10, 10, 0};
  const std::vector<double> pos(6, 0.0);
  CHECK_THROWS_AS(find_clusters(std::vector<std::int32_t>{0, 3}, 3, pos, box), std::invalid_argument);
  CHECK_THROWS_AS(find_clusters(std::vector<std::int32_t>{1, 1}, 3, pos, box), std::invalid_argument);
  CHECK_THROWS_AS(find_clusters(std::vector<std::int32_t>{0, 1}, 4, pos, box), std::invalid_argument);
  ForceNetworkStatistics empty;
  CHECK_THROWS_AS(empty.finish(), std::invalid_argument);
  empty.add(std::vector<std::int32_t>{}, 3, pos, box);
  CHECK_THROWS_AS(empty.finish(), std::invalid_argument);  // frames but no contact
}
