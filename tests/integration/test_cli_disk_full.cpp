// A full disk while results are written (corr -o, forces -o, xi, aniso), without a mount: the
// child's file size is limited (ulimit -f, i.e. setrlimit(RLIMIT_FSIZE)) with SIGXFSZ ignored, so
// that its writes fail with EFBIG as on a full disk. Expected: exit 2, one line, no temporary file
// left, the previous results file byte for byte as it was.
#include <catch2/catch.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {
const std::string exe = GRANCORR_ANALYZE_EXE;

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

int temp_files(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) ++n;
  return n;
}
}  // namespace

TEST_CASE("a full disk: corr -o, forces -o, xi and aniso exit 2 with one line, no temporary file, results intact",
          "[cli][disk-full]") {
  test::TempDir dir;
  const auto run = dir.file("run.h5");
  fs::copy_file(std::string(GRANCORR_SOURCE_DIR) + "/data-samples/dilute_nu0.30_e0.9_mu0.h5", run);
  const auto res = dir.file("res.h5");
  for (const std::string& args : {"corr " + run + " -o " + res, "xi " + res, "aniso " + res + " --bootstrap 20"}) {
    const auto r = test::run_command(exe + " " + args);
    INFO(args << " -> " << r.output);
    REQUIRE(r.exit_code == 0);
  }
  const std::string before = bytes_of(res);
  // 64 blocks of 512 bytes (POSIX sh's unit for ulimit -f): far below the 5 MB the results take,
  // far above nothing, so that the limit is met while the results are being written.
  const std::string limit = "(trap '' XFSZ; ulimit -f 64; exec ";
  for (const std::string& args : {"corr -q " + run + " -o " + res, "forces " + run + " -o " + res + " --bootstrap 0",
                                  "xi " + res, "aniso " + res + " --bootstrap 20"}) {
    // stdout to /dev/null: the summaries are printed there; the error line alone goes to stderr.
    const auto r = test::run_command(limit + exe + " " + args + " 2>&1 > /dev/null)");
    INFO(args << " -> " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(res) != std::string::npos);
    CHECK(r.output.find("File too large") != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(temp_files(dir.path()) == 0);
    CHECK(bytes_of(res) == before);
  }
}
