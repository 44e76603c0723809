// grancorr-analyze batch end to end on copies of data-samples/: the table equals the per-run
// analyses run separately; a second batch skips everything; a truncated run fails alone (exit 1);
// bad options exit 2 with no table; manifests; under mpirun -n 2 the table equals the serial one.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <thread>

#include "common/mpirun.hpp"
#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results/batch_results.hpp"
#include "grancorr/formats/results_file.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
const std::string samples = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/";
const char* dilute = "dilute_nu0.30_e0.9_mu0.h5";
const char* transition = "transition_nu0.70_e0.5_mu0.h5";

std::string copy_sample(const test::TempDir& dir, const char* name) {
  const auto to = dir.file(name);
  fs::copy_file(samples + name, to, fs::copy_options::overwrite_existing);
  return to;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double num(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

const nlohmann::json& row_of(const nlohmann::json& table, const std::string& path) {
  for (const auto& r : table["runs"])
    if (r["path"] == path) return r;
  FAIL("no row for " << path);
  return table;
}

// The schema (docs/analyses/batch.md), in order: formats/ names it once for the writer, the
// reader and this test.
const std::vector<std::string> columns = [] {
  std::vector<std::string> c = formats::batch_string_columns();
  const auto& floats = formats::batch_float_columns();
  c.insert(c.end(), floats.begin(), floats.end());
  return c;
}();

// corr with 1 thread (batch children) and with all cores (a plain call) sums pairs in a different
// order: the results agree to rounding, far below any statistical error.
constexpr double rounding = 1e-9;

void check_same(double batch, double alone, const char* what) {
  INFO(what << ": batch " << batch << ", alone " << alone);
  if (std::isnan(alone)) {
    CHECK(std::isnan(batch));
  } else {
    CHECK(batch == Approx(alone).epsilon(rounding).margin(1e-300));
  }
}

}  // namespace

TEST_CASE("batch: the table equals the per-run analyses called separately, in all three formats", "[cli][batch]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition);
  const auto res = dir.file("res");
  const auto r = test::run_command(exe + " batch " + a + " " + b + " -j 2 -q --xi-el 1.41 --results-dir " + res +
                                   " -o " + dir.file("table.h5"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("2 computed, 0 up to date") != std::string::npos);
  const auto table = read_json(dir.file("table.json"));
  REQUIRE(table["runs"].size() == 2);
  CHECK(table["runs"][0]["path"] == a);  // run order kept
  for (const auto& run : {a, b}) {
    const auto& row = row_of(table, run);
    CHECK(row["status"] == "ok");
    CHECK(row["error"] == "");
    // Separately, as a user would: xi on the trajectory (runs corr first), aniso, forces.
    const auto alone = dir.file("alone.results.h5");
    fs::remove(alone);
    const auto xi = test::run_command(exe + " xi " + run + " -o " + alone + " --xi-el 1.41 --json");
    REQUIRE(xi.exit_code == 0);
    const auto xj = nlohmann::json::parse(xi.output.substr(xi.output.find('{')));
    for (const auto& e : xj["estimators"]) {
      const std::string name = e["estimator"];
      check_same(num(row["xi_" + name]), e["applicable"].get<bool>() ? num(e["xi"]) : std::nan(""), name.c_str());
      check_same(num(row["xi_" + name + "_err"]), e["applicable"].get<bool>() ? num(e["standard_error"]) : std::nan(""),
                 name.c_str());
      if (name == "integral_ratio") {
        check_same(num(row["xi_ratio"]), num(e["ratio_to_xi_el"]), "xi_ratio");
        check_same(num(row["xi_ratio_err"]), num(e["ratio_standard_error"]), "xi_ratio_err");
        CHECK(row["regime"] == e["regime"]);
        CHECK(num(row["xi_el"]) == 1.41);
      }
    }
    const auto an = test::run_command(exe + " aniso " + alone + " --json");
    REQUIRE(an.exit_code == 0);
    const auto aj = nlohmann::json::parse(an.output.substr(an.output.find('{')));
    check_same(num(row["a0"]), aj["applicable"].get<bool>() ? num(aj["a0"][0]) : std::nan(""), "a0");
    check_same(num(row["theta0"]), aj["applicable"].get<bool>() ? num(aj["theta0"][0]) : std::nan(""), "theta0");
    const auto fo = test::run_command(exe + " forces " + run + " --json");
    REQUIRE(fo.exit_code == 0);
    const auto fj = nlohmann::json::parse(fo.output.substr(fo.output.find('{')));
    check_same(num(row["f_max"]), num(fj["fmax"]["f_max"]), "f_max");
    check_same(num(row["f_max_err"]), num(fj["fmax"]["bootstrap_sd"]), "f_max_err");
    check_same(num(row["ks"]), num(fj["ks"]), "ks");
    check_same(num(row["z"]), num(fj["coordination"]["z"]), "z");
    check_same(num(row["cluster_mean"]), num(fj["clusters"]["mean_size"][0]), "cluster_mean");
    // Parameters and observable means, by hand from the trajectory.
    const formats::TrajectoryReader t(run);
    CHECK(num(row["nu"]) == t.require_parameter("packing_fraction"));
    CHECK(num(row["e"]) == t.require_parameter("restitution_normal"));
    CHECK(num(row["N"]) == 300);
    CHECK(num(row["frames"]) == 200);
    const auto T = t.observable("temperature", 0, t.frames());
    CHECK(num(row["temperature"]) ==
          Approx(std::accumulate(T.begin(), T.end(), 0.0) / static_cast<double>(T.size())).epsilon(1e-12));
    const auto s = t.stress(0, t.frames());
    double p = 0, tau = 0;
    for (std::int64_t k = 0; k < t.frames(); ++k) p += (s[4 * k] + s[4 * k + 3]) / 2, tau -= s[4 * k + 1];
    CHECK(num(row["pressure"]) == Approx(p / static_cast<double>(t.frames())).epsilon(1e-12));
    CHECK(num(row["tau_over_p"]) == Approx(tau / p).epsilon(1e-12));
    const auto& d = t.diameter();
    CHECK(num(row["sigma"]) ==
          Approx(std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size())).epsilon(1e-12));
  }
  // The sample table (data-samples/README.md): T = 6.83 and 0.52, τ/p = 0.26 and 0.46.
  CHECK(num(row_of(table, a)["temperature"]) == Approx(6.83).margin(0.005));
  CHECK(num(row_of(table, b)["tau_over_p"]) == Approx(0.46).margin(0.005));
  // CSV: the header is the schema; HDF5: every column, same values as the JSON.
  const auto csv = read_text(dir.file("table.csv"));
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  CHECK(csv.substr(0, csv.find('\n')) == header);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);
  const formats::ResultsReader h5(dir.file("table.h5"));
  CHECK(h5.provenance(formats::ResultsGroup::batch).analysis == "batch");
  const formats::BatchResults bt = formats::read_batch(h5);
  REQUIRE(bt.runs.size() == 2);
  for (std::size_t k = 4; k < columns.size(); ++k) {
    const auto v = bt.column(columns[k]);
    for (std::size_t i = 0; i < 2; ++i) {
      const double j = num(table["runs"][i][columns[k]]);
      INFO(columns[k]);
      CHECK(((std::isnan(j) && std::isnan(v[i])) || j == v[i]));
    }
  }
  CHECK(bt.runs[0].status == "ok");
  CHECK(bt.runs[1].status == "ok");
  CHECK(bt.nu_bc.size() == 2);  // two (e, μ) groups
  CHECK(bt.nu_c.size() == 2);
  // One results file per run, with the four groups.
  const formats::ResultsReader per(res + "/dilute_nu0.30_e0.9_mu0.results.h5");
  for (const auto g : {formats::ResultsGroup::corr, formats::ResultsGroup::xi, formats::ResultsGroup::aniso,
                       formats::ResultsGroup::forces, formats::ResultsGroup::batch_run})
    CHECK(per.has(g));
}

TEST_CASE("batch: a second run skips everything, says so, and is fast; a changed input or option is redone",
          "[cli][batch]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition);
  const std::string base = exe + " batch " + a + " " + b + " -q -o " + dir.file("t.h5");
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const auto first = test::run_command(base);
  const auto t1 = clock::now();
  REQUIRE(first.exit_code == 0);
  const auto results = dir.file("dilute_nu0.30_e0.9_mu0.results.h5");  // default: beside the run
  const auto stamp = fs::last_write_time(results);
  const auto csv1 = read_text(dir.file("t.csv"));
  const auto second = test::run_command(base);
  const auto t2 = clock::now();
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  CHECK(second.output.find("0 computed, 2 up to date (skipped), 0 failed") != std::string::npos);
  CHECK(fs::last_write_time(results) == stamp);  // not rewritten
  CHECK(read_text(dir.file("t.csv")) == csv1);   // the same table from the stored results
  // No analysis runs: reading back two results files is a small fraction of computing them.
  CHECK(std::chrono::duration<double>(t2 - t1).count() < 0.5 * std::chrono::duration<double>(t1 - t0).count());
  // A run whose file changed (new mtime) is redone; the other stays skipped.
  fs::last_write_time(b, fs::last_write_time(b) + std::chrono::seconds(5));
  const auto third = test::run_command(base);
  CHECK(third.output.find("1 computed, 1 up to date") != std::string::npos);
  // Other options for an analysis: everything is redone.
  const auto fourth = test::run_command(base + " --xi-args '--bootstrap 50'");
  CHECK(fourth.output.find("2 computed, 0 up to date") != std::string::npos);
}

TEST_CASE("batch: a killed batch continues; leftovers of a killed run are not trusted", "[cli][batch]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition);
  const std::string opts = " -q --analyses forces -o " + dir.file("t.h5");
  REQUIRE(test::run_command(exe + " batch " + a + opts).exit_code == 0);
  // What a kill during b's analyses leaves: a half-written .part and no results file for b.
  std::ofstream(dir.file("transition_nu0.70_e0.5_mu0.results.h5.part")) << "half";
  // b's results file without the completion marker (e.g. written by a plain `forces -o`): not trusted.
  const auto r = test::run_command(exe + " batch " + a + " " + b + opts);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("1 computed, 1 up to date") != std::string::npos);
  CHECK_FALSE(fs::exists(dir.file("transition_nu0.70_e0.5_mu0.results.h5.part")));
  REQUIRE(test::run_command(exe + " forces " + b + " -o " + dir.file("c_nu0.70.results.h5")).exit_code == 0);
  const auto c = dir.file("c_nu0.70.h5");
  fs::copy_file(b, c);
  const auto r2 = test::run_command(exe + " batch " + a + " " + c + opts);
  CHECK(r2.output.find("1 computed, 1 up to date") != std::string::npos);
  // A group of another analysis already in a results file is kept (here: corr written by hand).
  REQUIRE(test::run_command(exe + " corr " + c + " -q -o " + dir.file("c_nu0.70.results.h5")).exit_code == 0);
  fs::last_write_time(c, fs::last_write_time(c) + std::chrono::seconds(5));  // so that c is redone
  const auto r3 = test::run_command(exe + " batch " + a + " " + c + opts);
  CHECK(r3.output.find("1 computed, 1 up to date") != std::string::npos);
  const formats::ResultsReader kept(dir.file("c_nu0.70.results.h5"));
  CHECK(kept.has(formats::ResultsGroup::corr));
  CHECK(kept.has(formats::ResultsGroup::forces));
}

TEST_CASE("batch: killed (SIGKILL) after its first run, the same command continues with the others", "[cli][batch]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition), c = dir.file("again_nu0.30.h5");
  fs::copy_file(a, c);
  const std::string cmd =
      exe + " batch " + a + " " + b + " " + c + " -j 1 -q --analyses corr,xi -o " + dir.file("t.h5");
  const auto pidfile = dir.file("pid");
  REQUIRE(std::system((cmd + " > /dev/null 2>&1 & echo $! > " + pidfile).c_str()) == 0);
  long pid = 0;
  std::ifstream(pidfile) >> pid;
  REQUIRE(pid > 0);
  const auto first = dir.file("dilute_nu0.30_e0.9_mu0.results.h5");
  for (int k = 0; k < 3000 && !fs::exists(first); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(fs::exists(first));
  REQUIRE(std::system(("kill -KILL " + std::to_string(pid)).c_str()) == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the child dies with it (PR_SET_PDEATHSIG)
  const bool finished = fs::exists(dir.file("t.csv"));
  const auto r = test::run_command(cmd);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  if (!finished) {  // killed in time (the usual case): at least the first run is kept
    CHECK(r.output.find("0 up to date") == std::string::npos);
    CHECK(r.output.find("3 computed") == std::string::npos);
  }
  CHECK(read_json(dir.file("t.json"))["runs"].size() == 3);
  for (const char* leftover : {"transition_nu0.70_e0.5_mu0.results.h5.part", "again_nu0.30.results.h5.part"})
    CHECK_FALSE(fs::exists(dir.file(leftover)));
}

TEST_CASE("batch: a truncated run gets a failed row naming it, the others complete, exit code 1", "[cli][batch]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition);
  const auto bad = dir.file("truncated.h5");
  {
    const auto text = read_text(b);
    std::ofstream(bad, std::ios::binary) << text.substr(0, text.size() / 3);
  }
  const auto r = test::run_command(exe + " batch " + a + " " + bad + " " + b + " -j 2 -q -o " + dir.file("t.h5"));
  INFO(r.output);
  CHECK(r.exit_code == 1);
  const auto t = read_json(dir.file("t.json"));
  REQUIRE(t["runs"].size() == 3);
  CHECK(t["runs"][0]["status"] == "ok");
  CHECK(t["runs"][2]["status"] == "ok");
  CHECK(t["runs"][1]["status"] == "failed");
  const std::string err = t["runs"][1]["error"];
  CHECK(err.find(bad) == 0);
  CHECK(err.find("truncated") != std::string::npos);
  CHECK(t["runs"][1]["xi_integral_ratio"].is_null());
  CHECK(r.output.find("failed: " + bad) != std::string::npos);
  CHECK(fs::exists(dir.file("t.h5")));
  CHECK(fs::exists(dir.file("t.csv")));
}

TEST_CASE("batch: manifests: sweep.json (relative paths, pending runs fail) and text with comments", "[cli][batch]") {
  test::TempDir dir;
  fs::create_directories(dir.path() / "grid");
  fs::copy_file(samples + dilute, dir.path() / "grid" / dilute);
  std::ofstream(dir.file("grid/sweep.json"))
      << R"({"runs":[{"path":")" << dilute << R"(","nu":0.3,"e":0.9,"mu":0,"status":"done"},)"
      << R"({"path":"later.h5","nu":0.5,"e":0.9,"mu":0,"status":"pending"}]})";
  const auto r = test::run_command(exe + " batch --manifest " + dir.file("grid/sweep.json") +
                                   " -q --analyses forces -o " + dir.file("s.h5"));
  INFO(r.output);
  CHECK(r.exit_code == 1);
  const auto t = read_json(dir.file("s.json"));
  REQUIRE(t["runs"].size() == 2);
  CHECK(t["runs"][0]["status"] == "ok");
  CHECK(t["runs"][1]["status"] == "failed");
  CHECK(t["runs"][1]["error"].get<std::string>().find("pending") != std::string::npos);
  CHECK(num(t["runs"][1]["nu"]) == 0.5);  // from the manifest, the file does not exist
  std::ofstream(dir.file("grid/list.txt")) << "# runs\n" << dilute << "   # the dilute one\n\n";
  const auto r2 = test::run_command(exe + " batch --manifest " + dir.file("grid/list.txt") +
                                    " -q --analyses forces -o " + dir.file("l.h5"));
  INFO(r2.output);
  CHECK(r2.exit_code == 0);
  CHECK(r2.output.find("0 computed, 1 up to date") != std::string::npos);  // same results file as above
}

TEST_CASE("batch: bad options exit 2 with one line and no table", "[cli][batch][bad]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute);
  const auto out = " -o " + dir.file("t.h5");
  for (const auto& [args, expect] :
       std::vector<std::pair<std::string, std::string>>{{"", "no runs"},
                                                        {a + " --analyses corr,foo", "--analyses"},
                                                        {a + " --corr-args '--bogus'", "--corr-args"},
                                                        {a + " --xi-args '--bootstrap many'", "--xi-args"},
                                                        {a + " --xi-el -1", "--xi-el"},
                                                        {a + " --xi-el " + dir.file("missing.h5"), "--xi-el"},
                                                        {a + " -j -3", "-j"},
                                                        {a + " " + a, "share the results file"},
                                                        {a + " --manifest " + dir.file("none.txt"), "not both"},
                                                        {"--manifest " + dir.file("none.txt"), "--manifest"},
                                                        {a + " --bogus", "--bogus"}}) {
    const auto r = test::run_command(exe + " batch " + args + out);
    INFO(args << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(expect) != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') <= 2);
    CHECK_FALSE(fs::exists(dir.file("t.h5")));
    CHECK_FALSE(fs::exists(dir.file("t.csv")));
    CHECK_FALSE(fs::exists(dir.file("dilute_nu0.30_e0.9_mu0.results.h5")));
  }
}

#ifdef GRANCORR_MPIEXEC
TEST_CASE("batch under mpirun -n 2 gives the serial table, failed rows included", "[cli][batch][mpi]") {
  test::TempDir dir;
  const auto a = copy_sample(dir, dilute), b = copy_sample(dir, transition);
  const auto bad = dir.file("truncated.h5");  // run 1: rank 1's, so its error reaches rank 0 by the gather
  {
    const auto text = read_text(b);
    std::ofstream(bad, std::ios::binary) << text.substr(0, text.size() / 3);
  }
  const std::string runs = " " + a + " " + bad + " " + b;
  const auto serial =
      test::run_command(exe + " batch" + runs + " -q --results-dir " + dir.file("s") + " -o " + dir.file("serial.h5"));
  REQUIRE(serial.exit_code == 1);
  const auto mpi = test::run_command(test::mpirun_prefix(2) + exe + " batch" + runs + " -q --results-dir " +
                                     dir.file("m") + " -o " + dir.file("mpi.h5"));
  INFO(mpi.output);
  CHECK(mpi.exit_code == 1);
  CHECK(mpi.output.find("2 computed, 0 up to date (skipped), 1 failed") != std::string::npos);
  const auto s = read_json(dir.file("serial.json")), m = read_json(dir.file("mpi.json"));
  REQUIRE(m["runs"].size() == 3);
  CHECK(m["runs"][1]["status"] == "failed");
  for (std::size_t i = 0; i < 3; ++i)
    for (const auto& c : columns) {
      INFO(c);
      if (s["runs"][i][c].is_number())
        CHECK(num(m["runs"][i][c]) == Approx(num(s["runs"][i][c])).epsilon(rounding).margin(1e-300));
      else
        CHECK(m["runs"][i][c] == s["runs"][i][c]);
    }
}
#endif
