// The option tables of the subcommands (analyze/src/cli/option_table.hpp): every option a command
// offers (--help) is in its table, every option of the table is in the provenance the command
// writes, and a bad value is refused as the options are parsed (one line naming the option, exit
// code 2, before any file is opened).
#include <catch2/catch.hpp>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/formats/results_file.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {

const std::string exe = GRANCORR_ANALYZE_EXE;
const std::string sample = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dilute_nu0.30_e0.9_mu0.h5";

struct Table {
  std::set<std::string> names, keys;
};

// The command's table, as its hidden --print-option-table prints it.
Table table_of(const std::string& command) {
  const auto r = test::run_command(exe + " " + command + " --print-option-table");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  Table t;
  for (const auto& e : nlohmann::json::parse(r.output)) {
    t.names.insert(e.at("names").get<std::string>());
    t.keys.insert(e.at("key").get<std::string>());
  }
  REQUIRE(t.keys.size() == t.names.size());  // one key per option
  return t;
}

// The options and positionals that --help lists (CLI11: an entry starts two blanks in, its names
// first; continuation lines are indented further).
std::set<std::string> help_names(const std::string& command) {
  const auto r = test::run_command(exe + " " + command + " --help");
  REQUIRE(r.exit_code == 0);
  std::set<std::string> names;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() < 3 || line.rfind("  ", 0) != 0 || line[2] == ' ') continue;
    const std::string name = line.substr(2, line.find(' ', 2) - 2);
    if (name != "-h,--help") names.insert(name);
  }
  return names;
}

std::set<std::string> provenance_keys(const std::string& results, const std::string& group) {
  const formats::ResultsReader r(results);
  std::set<std::string> keys;
  const auto options = nlohmann::json::parse(r.provenance(group).options_json);
  for (const auto& [k, v] : options.items()) keys.insert(k);
  return keys;
}

void check_table(const std::string& command, const std::string& results, const std::string& group) {
  INFO(command);
  const Table t = table_of(command);
  CHECK(help_names(command) == t.names);             // no option registered outside the table
  CHECK(provenance_keys(results, group) == t.keys);  // every option of the table recorded, nothing else
}

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("option tables: --help lists the table, the provenance records every option of it", "[cli][options]") {
  test::TempDir dir;
  const auto run = dir.file("run.h5");
  fs::copy_file(sample, run);
  const auto res = dir.file("res.h5");
  const std::string fast = " --bootstrap 20";
  for (const std::string& args :
       {" corr " + run + " -q --method direct --threads 1 -o " + res, " xi " + res + fast + " --json",
        " aniso " + res + fast + " --json", " forces " + run + fast + " --json -o " + res}) {
    const auto r = test::run_command(exe + args);
    INFO(args << "\n" << r.output);
    REQUIRE(r.exit_code == 0);
  }
  check_table("corr", res, "corr");
  check_table("xi", res, "xi");
  check_table("aniso", res, "aniso");
  check_table("forces", res, "forces");
  const auto table = dir.file("t.h5");
  const auto b = test::run_command(exe + " batch " + run + " -q --analyses corr -o " + table + " --results-dir " +
                                   dir.file("per-run") + " --corr-args '--method direct'");
  INFO(b.output);
  REQUIRE(b.exit_code == 0);
  check_table("batch", table, "batch");
  // A switch_off flag records the field it clears; a recorded value may differ from the text given.
  const auto corr = nlohmann::json::parse(formats::ResultsReader(res).provenance("corr").options_json);
  CHECK(corr.at("compensate") == true);
  CHECK(corr.at("threads") == 1);
  const auto forces = nlohmann::json::parse(formats::ResultsReader(res).provenance("forces").options_json);
  CHECK(forces.at("bandwidth") == "silverman");
  const auto batch = nlohmann::json::parse(formats::ResultsReader(table).provenance("batch").options_json);
  CHECK(batch.at("analyses") == nlohmann::json::array({"corr"}));
}

TEST_CASE("option tables: a bad value is refused as parsed: one line naming the option, exit 2, nothing read",
          "[cli][options][bad]") {
  test::TempDir dir;
  const auto missing = dir.file("missing.h5");  // never opened: the option is refused first
  const auto out = dir.file("out.h5");
  for (const auto& [args, option] : std::vector<std::pair<std::string, std::string>>{
           {"corr --method fast", "--method"},
           {"corr --assignment quadratic", "--assignment"},
           {"corr --forces both", "--forces"},
           {"corr --ntheta 0", "--ntheta"},
           {"corr --ntheta 2.5", "--ntheta"},
           {"corr --dl -0.1", "--dl"},
           {"corr --lmax nan", "--lmax"},
           {"corr --split inf", "--split"},
           {"corr --grid 7", "--grid"},
           {"corr --threads -2", "--threads"},
           {"corr --frames 1:x", "--frames"},
           {"xi --normalisation both", "--normalisation"},
           {"xi --estimators ratio,bogus", "--estimators"},
           {"xi --lmax-rule sometimes", "--lmax-rule"},
           {"xi --noise-sigma 0", "--noise-sigma"},
           {"xi --lmin nan", "--lmin"},
           {"xi --kmax inf", "--kmax"},
           {"xi --max-cutoff-change -1", "--max-cutoff-change"},
           {"xi --bootstrap -5", "--bootstrap"},
           {"xi --xi-el -1", "--xi-el"},
           {"aniso --estimator oz", "--estimator"},
           {"aniso --harmonics 0", "--harmonics"},
           {"aniso --lmax inf", "--lmax"},
           {"aniso --normalisation x", "--normalisation"},
           {"forces --confidence 0.3", "--confidence"},
           {"forces --bins 0", "--bins"},
           {"forces --range nan", "--range"},
           {"forces --bandwidth -1", "--bandwidth"},
           {"forces --friction --no-friction", "--friction"},
           {"batch --analyses corr,foo", "--analyses"},
           {"batch --jobs -3", "--jobs"},
           {"batch --xi-el 0", "--xi-el"},
       }) {
    const auto r = test::run_command(exe + " " + args + " " + missing + " -o " + out);
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(lines(r.output) == 1);
    CHECK(r.output.rfind("grancorr-analyze: ", 0) == 0);
    CHECK(r.output.find(option) != std::string::npos);
    CHECK(r.output.find("missing.h5") == std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
}
