// Other readers open our files: h5dump (hdf5-tools) and h5py (python3-h5py). CI installs both;
// elsewhere a missing tool is reported with a warning and the check is skipped.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/temp_dir.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "formats/random_run.hpp"

using namespace grancorr;

namespace {
std::string make_file(const test::TempDir& dir) {
  const auto path = dir.file("ext.h5");
  formats::WriterOptions opt = test::frictional_writer();
  opt.compression = 3;
  opt.single_precision = true;
  test::write_random_run(path, 9, 3, opt);
  return path;
}
// The system Python (Debian's python3-h5py lives there), not a user's pyenv shim.
const char* system_python() { return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : nullptr; }
}  // namespace

TEST_CASE("h5dump opens a written file", "[formats][external]") {
  if (std::system("command -v h5dump > /dev/null 2>&1") != 0) {
    WARN("h5dump not installed (Debian package hdf5-tools): check skipped");
    return;
  }
  test::TempDir dir;
  const auto path = make_file(dir);
  const auto out = dir.file("dump.txt");
  REQUIRE(std::system(("h5dump -A " + path + " > " + out + " 2>&1").c_str()) == 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("GROUP \"h5md\"") != std::string::npos);
  CHECK(text.find("\"periodic\"") != std::string::npos);
  REQUIRE(std::system(("h5dump -d /particles/grains/position/value " + path + " > /dev/null 2>&1").c_str()) == 0);
}

TEST_CASE("h5py opens a written file and sees the layout", "[formats][external]") {
  const char* py = system_python();
  if (!py || std::system((std::string(py) + " -c 'import h5py' > /dev/null 2>&1").c_str()) != 0) {
    WARN("h5py not installed (Debian package python3-h5py): check skipped");
    return;
  }
  test::TempDir dir;
  const auto path = make_file(dir);
  const auto script = dir.file("check.py");
  std::ofstream(script) << "import sys, h5py\n"
                           "f = h5py.File(sys.argv[1], 'r')\n"
                           "assert list(f['h5md'].attrs['version']) == [1, 1]\n"
                           "assert f['particles/grains/position/value'].shape == (3, 9, 2)\n"
                           "assert f['particles/grains/box/edges/value'].shape == (3, 2, 2)\n"
                           "assert f['contacts/offset'].shape == (4,)\n"
                           "assert f['contacts/offset'][-1] == f['contacts/pair'].shape[0]\n"
                           "assert f['particles/grains/velocity/step'][2] == 23\n"
                           "assert f['parameters'].attrs['friction'] == 0.3\n";
  CHECK(std::system((std::string(py) + " " + script + " " + path).c_str()) == 0);
}
