// Issue 19 (D8, D9, the CLI11 messages): an explicit option value is checked as it is parsed and
// refused with exit code 2 and one line naming the option, never replaced by a default; parse
// errors of both programs are one readable line whatever was typed or given as a file.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "refusal_check.hpp"

using namespace grancorr;

namespace {

const std::string analyze = GRANCORR_ANALYZE_EXE, sim = GRANCORR_SIM_EXE;
const std::string sample = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dilute_nu0.30_e0.9_mu0.h5";

bool empty_dir(const std::string& d) { return std::filesystem::is_empty(d); }

}  // namespace

TEST_CASE("explicit analysis options out of range: exit 2, one line naming the option, nothing written",
          "[cli][options]") {
  test::TempDir dir;
  const std::string out = dir.file("out");
  std::filesystem::create_directory(out);
  const std::string res = out + "/r.h5";
  // On bc56c4a every corr/xi/aniso/batch/snapshot case but the negative ones ran (exit 0) with
  // the default instead, and forces --bins 100000000 died with SIGABRT (GSL's handler).
  const std::vector<test::Refusal> cases = {
      {"corr RUN -o RES --dl 0", "--dl"},
      {"corr RUN -o RES --dl nan", "--dl"},
      {"corr RUN -o RES --dl -0.1", "--dl"},
      {"corr RUN -o RES --lmax 0", "--lmax"},
      {"corr RUN -o RES --lmax nan", "--lmax"},
      {"corr RUN -o RES --split 0", "--split"},
      {"corr RUN -o RES --grid 0", "--grid"},
      {"corr RUN -o RES --grid 7", "--grid"},
      {"corr RUN -o RES --threads 0", "--threads"},
      {"corr RUN -o RES --threads -1", "--threads"},
      {"corr RUN -o RES --ntheta 0", "--ntheta"},
      {"corr RUN -o RES --ntheta 100000", "--ntheta"},
      {"xi RUN -o RES --lmax 0", "--lmax"},
      {"xi RUN -o RES --lmin -1", "--lmin"},
      {"xi RUN -o RES --kmax nan", "--kmax"},
      {"xi RUN -o RES --bootstrap 1e12", "--bootstrap"},
      {"aniso RES --lmax 0", "--lmax"},
      {"aniso RES --harmonics 0", "--harmonics"},
      {"forces RUN -o RES --bins 0", "--bins"},
      {"forces RUN -o RES --bins 100000000", "--bins"},
      {"forces RUN -o RES --log-bins 100000000", "--log-bins"},
      {"forces RUN -o RES --bootstrap -1", "--bootstrap"},
      {"batch RUN -o RES --results-dir OUT/res -j 0", "--jobs"},
      {"snapshot RUN -o OUT/s.png --frame -100", "--frame"},
  };
  for (const auto& c : cases) {
    std::string args = c.args;
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"RUN", sample}, {"RES", res}, {"OUT", out}})
      for (auto p = args.find(from); p != std::string::npos; p = args.find(from, p + to.size()))
        args.replace(p, from.size(), to);
    test::check_refused(analyze + " " + args, c.says);
    CHECK(empty_dir(out));
  }
}

TEST_CASE("the help shows no default that the option's check refuses", "[cli][options]") {
  // --dl's default is computed (sigma/20): "[0]" beside "POSITIVE" would say 0 is the default.
  const auto r = test::run_command(analyze + " corr --help");
  REQUIRE(r.exit_code == 0);
  const auto at = r.output.find("--dl");
  REQUIRE(at != std::string::npos);
  const auto line = r.output.substr(at, r.output.find('\n', at) - at);
  INFO(line);
  CHECK(line.find("[0]") == std::string::npos);
  CHECK(line.find("POSITIVE") != std::string::npos);
}

TEST_CASE("parse errors of both programs: one readable line, exit 2", "[cli][options]") {
  test::TempDir dir;
  // bc56c4a: two lines ("... Run with --help for more information."), the range error of
  // forces --bins -3 printed its bound as a 309-digit number, and a binary --manifest echoed bytes.
  for (const std::string& cmd :
       {analyze + " corr " + sample + " --bogus", analyze + " forces " + sample + " --bins -3",
        analyze + " batch --manifest " + sample + " -o " + dir.file("t.h5"),
        analyze + " snapshot " + sample + " --width 5", analyze, sim + " run -N abc -o " + dir.file("a.h5"),
        sim + " run --bogus", sim + " sweep --nu"}) {
    const auto r = test::run_command(cmd);
    INFO(cmd << " -> exit " << r.exit_code << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(test::one_line(r.output));
    CHECK(r.output.size() < 300);  // no 300-digit bound, no file echoed
    bool printable = true;
    for (char c : r.output.substr(0, r.output.size() - 1))
      if (static_cast<unsigned char>(c) < 0x20) printable = false;
    CHECK(printable);
  }
  CHECK(empty_dir(dir.path().string()));
}
