// The sweep's library unit: grid expansion, file names that give back their values, the rank
// split and the finished-run check (the manifest is formats': tests/formats/test_sweep_manifest.cpp).
#include "grancorr/sim/sweep.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "formats/random_run.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_writer.hpp"

using namespace grancorr;
using namespace grancorr::sim;

TEST_CASE("expand_grid: the Cartesian product, nu slowest, mu fastest", "[sim][sweep]") {
  const auto g = expand_grid({0.7, 0.8}, {0.5}, {0.0, 0.2, 0.4});
  REQUIRE(g.size() == 6);
  CHECK(g[0] == SweepPoint{0.7, 0.5, 0.0});
  CHECK(g[2] == SweepPoint{0.7, 0.5, 0.4});
  CHECK(g[3] == SweepPoint{0.8, 0.5, 0.0});
  CHECK(g[5] == SweepPoint{0.8, 0.5, 0.4});
  // Bad lists name their option.
  CHECK_THROWS_WITH(expand_grid({}, {0.5}, {0.0}), Catch::Contains("--nu") && Catch::Contains("empty"));
  CHECK_THROWS_WITH(expand_grid({0.7}, {}, {0.0}), Catch::Contains("--e"));
  CHECK_THROWS_WITH(expand_grid({0.7}, {0.5}, {}), Catch::Contains("--mu"));
  CHECK_THROWS_WITH(expand_grid({0.7, 0.7}, {0.5}, {0.0}), Catch::Contains("twice"));
  CHECK_THROWS_WITH(expand_grid({0.7}, {std::nan("")}, {0.0}), Catch::Contains("--e") && Catch::Contains("finite"));
}

TEST_CASE("run_file_name: the documented form, and names that read back exactly", "[sim][sweep]") {
  CHECK(run_file_name({0.8, 0.5, 0.0}) == "nu0.800_e0.50_mu0.00.h5");
  CHECK(run_file_name({0.76, 0.0, 0.5}) == "nu0.760_e0.00_mu0.50.h5");
  // More decimals only where the value needs them.
  CHECK(run_file_name({0.8125, 0.5, 0.0}) == "nu0.8125_e0.50_mu0.00.h5");
  CHECK(run_file_name({0.1, 0.05, 0.005}) == "nu0.100_e0.05_mu0.005.h5");
  // Values that a fixed 3/2/2-decimal name would merge get distinct names, each reading back exactly.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> nu(0.05, 0.84), e(0.0, 1.0), mu(0.0, 1.0);
  std::set<std::string> names;
  std::vector<SweepPoint> points{{0.8, 0.5, 0.0},     {0.8000000000000002, 0.5, 0.0},
                                 {0.80001, 0.5, 0.0}, {0.8, 0.5000001, 0.0},
                                 {0.8, 0.5, 1e-12},   {0.84, 1.0, 2.0}};
  for (int k = 0; k < 2000; ++k) points.push_back({nu(rng), e(rng), mu(rng)});
  for (const SweepPoint& p : points) {
    const std::string n = run_file_name(p);
    INFO(n);
    const auto back = parse_run_file_name(n);
    REQUIRE(back);
    CHECK(*back == p);  // exact, bit for bit
    names.insert(n);
  }
  CHECK(names.size() == points.size());
}

TEST_CASE("parse_run_file_name: only canonical run names", "[sim][sweep]") {
  CHECK(parse_run_file_name("nu0.800_e0.50_mu0.00.h5") == SweepPoint{0.8, 0.5, 0.0});
  CHECK_FALSE(parse_run_file_name("nu0.8000_e0.50_mu0.00.h5"));  // a second spelling of nu0.800
  CHECK_FALSE(parse_run_file_name("nu0.8_e0.50_mu0.00.h5"));
  CHECK_FALSE(parse_run_file_name("nu0.800_e0.50_mu0.00.h5.part"));
  CHECK_FALSE(parse_run_file_name("dir/nu0.800_e0.50_mu0.00.h5"));
  CHECK_FALSE(parse_run_file_name("sweep.json"));
  CHECK_FALSE(parse_run_file_name(""));
  CHECK_FALSE(parse_run_file_name("nunan_e0.50_mu0.00.h5"));
  CHECK_FALSE(parse_run_file_name("nu8e-1_e0.50_mu0.00.h5"));
  CHECK_FALSE(parse_run_file_name("nu0.800_e0.50_mu.h5"));
  CHECK_FALSE(parse_run_file_name("nu0.800_e0.50.h5"));
  CHECK_FALSE(parse_run_file_name("nu0.800_e0.50_mu0.00_mu0.00.h5"));
}

TEST_CASE("runs_of_rank: every run on exactly one rank, i % size == rank", "[sim][sweep]") {
  for (const int size : {1, 2, 3, 7}) {
    std::vector<int> owner(10, -1);
    for (int r = 0; r < size; ++r)
      for (const std::size_t i : runs_of_rank(10, r, size)) {
        CHECK(owner[i] == -1);
        owner[i] = r;
        CHECK(static_cast<int>(i) % size == r);
      }
    for (const int o : owner) CHECK(o >= 0);
  }
  CHECK(runs_of_rank(1, 1, 2).empty());  // more ranks than runs: idle ranks
  CHECK_THROWS_AS(runs_of_rank(4, 2, 2), std::invalid_argument);
  CHECK_THROWS_AS(runs_of_rank(4, 0, 0), std::invalid_argument);
}

TEST_CASE("check_run_file: absent, finished with these parameters, or why not", "[sim][sweep]") {
  test::TempDir dir;
  const std::string path = dir.file("run.h5");
  const formats::Parameters expected{{"grain_count", std::int64_t{12}}, {"packing_fraction", 0.5}, {"friction", 0.3}};
  CHECK_FALSE(check_run_file(path, expected, 3));
  test::write_random_run(path, 12, 3);
  CHECK(check_run_file(path, expected, 3) == std::string());
  // An integer-valued number matches whichever type it is stored as.
  CHECK(check_run_file(path, {{"grain_count", 12.0}}, 3) == std::string());
  const auto frames = check_run_file(path, expected, 4);
  REQUIRE(frames);
  CHECK_THAT(*frames, Catch::Contains("run.h5") && Catch::Contains("3 frames"));
  const auto other = check_run_file(path, {{"packing_fraction", 0.6}}, 3);
  REQUIRE(other);
  CHECK_THAT(*other, Catch::Contains("packing_fraction"));
  const auto missing = check_run_file(path, {{"seed", std::int64_t{1}}}, 3);
  REQUIRE(missing);
  CHECK_THAT(*missing, Catch::Contains("seed"));
  std::ofstream(dir.file("junk.h5")) << "not HDF5";
  const auto junk = check_run_file(dir.file("junk.h5"), expected, 3);
  REQUIRE(junk);
  CHECK_THAT(*junk, Catch::Contains("junk.h5") && Catch::Contains("not a readable run"));
}
