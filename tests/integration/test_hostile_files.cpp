// Hostile files through every subcommand that reads them: truncations, random byte flips (fixed
// seeds), each inconsistency the reader must refuse, NaN/Inf values and absurd claimed sizes,
// generated here from a small real run and its results (committed: tests/integration/hostile/).
// Every case must end with exit 0 (a result) or exit 2 and one line; never a signal, a hang (60 s,
// then killed) or a partial output file. The cases that the reader must refuse are checked to be
// refused, naming the dataset.
//
// GRANCORR_TEST_ANALYZE_EXE in the environment runs the same cases against another binary (e.g.
// an older build).
#include <hdf5.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"

using namespace grancorr;
namespace fs = std::filesystem;

namespace {

std::string exe_from(const char* env, const char* built) {
  const char* e = std::getenv(env);
  return e && *e ? e : built;
}
const std::string analyze = exe_from("GRANCORR_TEST_ANALYZE_EXE", GRANCORR_ANALYZE_EXE);
const std::string base_dir = std::string(GRANCORR_SOURCE_DIR) + "/tests/integration/hostile/";

// Case counts: the sanitize build runs each command ~5x slower, so it takes a third of the random
// cases (GRANCORR_HOSTILE_RANDOM_CASES, set by tests/integration/CMakeLists.txt); every designed
// case runs in both.
constexpr int random_cases = GRANCORR_HOSTILE_RANDOM_CASES;

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const std::string& p, const std::vector<char>& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Edits of a copy through the HDF5 C API (the file is a closed, non-SWMR file).
struct H5Edit {
  hid_t file;
  explicit H5Edit(const std::string& p) : file(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) { REQUIRE(file >= 0); }
  ~H5Edit() { H5Fclose(file); }
  H5Edit(const H5Edit&) = delete;
  H5Edit& operator=(const H5Edit&) = delete;
  // Writes one element at `index` (row-major over the whole dataset).
  template <class T>
  void put(const std::string& dset, std::vector<hsize_t> index, T value) {
    const hid_t d = H5Dopen2(file, dset.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    std::vector<hsize_t> count(index.size(), 1);
    REQUIRE(H5Sselect_hyperslab(space, H5S_SELECT_SET, index.data(), nullptr, count.data(), nullptr) >= 0);
    const hsize_t one = 1;
    const hid_t mem = H5Screate_simple(1, &one, nullptr);
    const hid_t type = std::is_floating_point_v<T> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    REQUIRE(H5Dwrite(d, type, mem, space, H5P_DEFAULT, &value) >= 0);
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(d);
  }
  std::vector<hsize_t> dims(const std::string& dset) const {
    const hid_t d = H5Dopen2(file, dset.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t space = H5Dget_space(d);
    std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, out.data(), nullptr);
    H5Sclose(space);
    H5Dclose(d);
    return out;
  }
  void set_rows(const std::string& dset, hsize_t rows) {
    const hid_t d = H5Dopen2(file, dset.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    auto dim = dims(dset);
    dim[0] = rows;
    REQUIRE(H5Dset_extent(d, dim.data()) >= 0);
    H5Dclose(d);
  }
  // Replaces a dataset by an empty chunked float64 one of the given (claimed) shape: no storage.
  void replace_claimed(const std::string& dset, const std::vector<hsize_t>& shape) {
    REQUIRE(H5Ldelete(file, dset.c_str(), H5P_DEFAULT) >= 0);
    const hid_t space = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
    // Chunks of at most 1024 values along each dimension but the first (one row) of a [T][...].
    std::vector<hsize_t> chunk(shape.size(), 1);
    for (std::size_t i = shape.size() == 1 ? 0 : 1; i < shape.size(); ++i) chunk[i] = std::min<hsize_t>(shape[i], 1024);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    const hid_t d = H5Dcreate2(file, dset.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    REQUIRE(d >= 0);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
  }
};

// refused: at open, by every command; refused_when_read: values checked as a frame is read
// (FORMAT.md), so by corr, which reads every frame, while info, which reads none, may accept.
enum class Expect { any, refused, refused_when_read, accepted };
struct Case {
  std::string name, path;
  Expect expect = Expect::any;
  std::string message;  // a refusal must contain it
};

struct Outcome {
  int exit_code;
  std::string output;
};

// One command under a 60 s limit (killed after it: a hang fails the case like a signal does).
Outcome run(const std::string& args) {
  const auto r = test::run_command("timeout -s KILL 60 " + args);
  return {r.exit_code, r.output};
}

std::size_t lines(const std::string& s) {
  std::size_t n = static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

bool leftovers(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos || n.find(".part") != std::string::npos) return true;
  }
  return false;
}

struct Tally {
  std::map<std::string, std::map<int, int>> by_command;  // command -> exit code -> count
  void add(const std::string& c, int code) { ++by_command[c][code]; }
  void print() const {
    for (const auto& [c, m] : by_command) {
      std::string s;
      for (const auto& [code, n] : m) s += " exit " + std::to_string(code) + ": " + std::to_string(n) + ";";
      WARN(c << ":" << s);
    }
  }
};

// A subcommand's run on one case. `output` is the file or directory it writes (removed before);
// `target` a file that must be unchanged on failure (the input written in place), or "".
void check(Tally& tally, const Case& c, const std::string& command, const std::string& args, const fs::path& output,
           const std::string& target = "") {
  std::error_code ec;
  fs::remove_all(output, ec);
  const auto before = target.empty() ? std::vector<char>{} : slurp(target);
  const auto r = run(analyze + " " + command + " " + args);
  tally.add(command, r.exit_code);
  INFO("case " << c.name << ": " << command << " " << args << "\n" << r.output);
  REQUIRE((r.exit_code == 0 || r.exit_code == 2));  // 137: killed (timeout), 128+n: signal n
  if (r.exit_code == 2) {
    CHECK(lines(r.output) == 1);
    CHECK(!fs::exists(output));
    if (!target.empty()) CHECK(slurp(target) == before);
  }
  CHECK(!leftovers(output.parent_path()));
  if (c.expect == Expect::refused || (c.expect == Expect::refused_when_read && command == "corr")) {
    REQUIRE(r.exit_code == 2);
    CHECK(r.output.find(c.message) != std::string::npos);
  }
  if (c.expect == Expect::accepted) CHECK(r.exit_code == 0);
}

struct Corpus {
  test::TempDir dir;
  std::string run, results;
  std::vector<Case> trajectories, results_files;
  std::size_t frames = 0;
  // The base files are committed (tests/integration/hostile/, made as its README says), not made
  // here: a run records the build's git revision and the paths it was run with, each string at
  // its own length, so a file made here by another commit (a "-dirty" revision, another process
  // id in the temporary directory) has every byte after them moved, and the same seeds would cut
  // and flip other bytes. From fixed bytes every case is the same on every commit.
  Corpus() {
    run = dir.file("base.h5");
    results = dir.file("base.results.h5");
    for (const auto& f : {run, results})
      fs::copy_file(base_dir + fs::path(f).filename().string(), f, fs::copy_options::overwrite_existing);
    // The base files still read: an accepted trajectory of 8 frames, and every results group.
    auto r = test::run_command(analyze + " info " + run);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.output.find("frames       8") != std::string::npos);
    for (const auto& a :
         {"xi " + results + " -o " + dir.file("check.h5"), "plot " + results + " --out " + dir.file("check")}) {
      r = test::run_command(analyze + " " + a);
      INFO(a << "\n" << r.output);
      REQUIRE(r.exit_code == 0);
    }
    frames = 8;
    trajectories = make_cases(run, "t", true);
    results_files = make_cases(results, "r", false);
  }

  std::string copy(const std::string& from, const std::string& name) const {
    const auto p = dir.file(name + ".h5");
    fs::copy_file(from, p, fs::copy_options::overwrite_existing);
    return p;
  }

  std::vector<Case> make_cases(const std::string& base, const std::string& prefix, bool trajectory) const {
    std::vector<Case> out;
    const auto bytes = slurp(base);
    // Truncations: a few tiny sizes, then evenly over the file.
    std::vector<std::size_t> cuts{0, 8, 512, 2048};
    for (int k = 1; k <= random_cases; ++k)
      cuts.push_back(bytes.size() * static_cast<std::size_t>(k) / (random_cases + 1));
    for (const auto cut : cuts) {
      const auto p = dir.file(prefix + "-cut" + std::to_string(cut) + ".h5");
      spit(p, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
      out.push_back({"truncated at " + std::to_string(cut), p, Expect::any, ""});
    }
    // Byte flips: 1 to 4 random bytes of the file XOR a random non-zero byte, seed = case number.
    for (int k = 0; k < random_cases; ++k) {
      std::mt19937 rng(static_cast<std::uint32_t>(1900 + k));
      auto b = bytes;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) b[rng() % b.size()] ^= static_cast<char>(1 + rng() % 255);
      const auto p = dir.file(prefix + "-flip" + std::to_string(k) + ".h5");
      spit(p, b);
      out.push_back({"flipped, seed " + std::to_string(1900 + k), p, Expect::any, ""});
    }
    if (trajectory)
      add_trajectory_inconsistencies(base, out);
    else
      add_results_inconsistencies(base, out);
    return out;
  }

  void add_trajectory_inconsistencies(const std::string& base, std::vector<Case>& out) const {
    const std::string pos = "/particles/grains/position/value", step = "/particles/grains/position/step";
    const std::string off = "/contacts/offset", fn = "/contacts/force_normal";
    const auto T = static_cast<hsize_t>(frames);
    auto edited = [&](const std::string& name, Expect e, const std::string& msg,
                      const std::function<void(H5Edit&)>& f) {
      const auto p = copy(base, "t-" + name);
      {
        H5Edit h(p);
        f(h);
      }
      out.push_back({name, p, e, msg});
    };
    const auto K = H5Edit(base).dims(fn)[0];
    // D6: contact tables that do not add up are refused, not read as a shorter file.
    edited("offset-beyond-rows", Expect::refused, "/contacts/",
           [&](H5Edit& h) { h.put<std::int64_t>(off, {T}, static_cast<std::int64_t>(K) + 100); });
    edited("offset-beyond-rows-mid", Expect::refused, off,
           [&](H5Edit& h) { h.put<std::int64_t>(off, {T / 2}, static_cast<std::int64_t>(K) + 100); });
    edited("offset-decreasing", Expect::refused, off, [&](H5Edit& h) { h.put<std::int64_t>(off, {T - 1}, 0); });
    edited("offset-not-from-0", Expect::refused, off, [&](H5Edit& h) { h.put<std::int64_t>(off, {0}, 1); });
    edited("offset-short", Expect::refused, off, [&](H5Edit& h) { h.set_rows(off, T - 2); });
    edited("force-normal-short", Expect::refused, fn, [&](H5Edit& h) { h.set_rows(fn, K - 1); });
    edited("pair-short", Expect::refused, "/contacts/pair", [&](H5Edit& h) { h.set_rows("/contacts/pair", K / 2); });
    edited("normal-short", Expect::refused, "/contacts/normal", [&](H5Edit& h) { h.set_rows("/contacts/normal", 0); });
    edited("position-short", Expect::refused, pos, [&](H5Edit& h) { h.set_rows(pos, T - 3); });
    edited("velocity-short", Expect::refused, "/particles/grains/velocity/value",
           [&](H5Edit& h) { h.set_rows("/particles/grains/velocity/value", 1); });
    edited("stress-short", Expect::refused, "/observables/stress/value",
           [&](H5Edit& h) { h.set_rows("/observables/stress/value", T - 1); });
    edited("steps-repeat", Expect::refused, step, [&](H5Edit& h) { h.put<std::int64_t>(step, {3}, 0); });
    edited("step-unwritten-mid", Expect::refused, step, [&](H5Edit& h) { h.put<std::int64_t>(step, {3}, -1); });
    edited("step-negative", Expect::refused, step, [&](H5Edit& h) { h.put<std::int64_t>(step, {0}, -7); });
    // The one tolerated inconsistency: a killed writer's trailing frame whose step is unwritten.
    edited("step-unwritten-last", Expect::accepted, "", [&](H5Edit& h) { h.put<std::int64_t>(step, {T - 1}, -1); });
    // NaN/Inf: every per-frame dataset and the per-grain constants refuse them, naming the dataset.
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    edited("position-nan", Expect::refused_when_read, pos, [&](H5Edit& h) { h.put(pos, {2, 5, 1}, nan); });
    edited("position-inf", Expect::refused_when_read, pos, [&](H5Edit& h) { h.put(pos, {0, 0, 0}, inf); });
    edited("force-inf", Expect::any, "", [&](H5Edit& h) { h.put("/particles/grains/force/value", {1, 3, 0}, -inf); });
    edited("force-normal-nan", Expect::any, "", [&](H5Edit& h) { h.put(fn, {0}, nan); });
    edited("time-nan", Expect::refused, "/particles/grains/position/time",
           [&](H5Edit& h) { h.put("/particles/grains/position/time", {4}, nan); });
    edited("diameter-inf", Expect::refused, "/particles/grains/diameter",
           [&](H5Edit& h) { h.put("/particles/grains/diameter", {7}, inf); });
    edited("edges-nan", Expect::refused, "/particles/grains/box/edges/value", [&](H5Edit& h) {
      h.put("/particles/grains/box/edges/value", {0, 0, 0}, nan);
    });
    edited("offset-nan", Expect::refused, "/particles/grains/lees_edwards/offset/value",
           [&](H5Edit& h) { h.put("/particles/grains/lees_edwards/offset/value", {2}, nan); });
    edited("stress-nan", Expect::any, "", [&](H5Edit& h) { h.put("/observables/stress/value", {3, 0, 1}, nan); });
    // D10: absurd claimed sizes are refused by name before anything is allocated.
    edited("claims-2^34-frames", Expect::refused, step, [&](H5Edit& h) { h.set_rows(step, hsize_t{1} << 34); });
    edited("claims-2^27-grains", Expect::refused, "/particles/grains/", [&](H5Edit& h) {
      const hsize_t n = hsize_t{1} << 27;
      h.replace_claimed(pos, {T, n, 2});
      h.replace_claimed("/particles/grains/diameter", {n});
      h.replace_claimed("/particles/grains/mass", {n});
    });
    edited("claims-2^31-grains", Expect::refused, pos, [&](H5Edit& h) {
      const hsize_t n = hsize_t{1} << 31;
      h.replace_claimed(pos, {T, n, 2});
      h.replace_claimed("/particles/grains/diameter", {n});
      h.replace_claimed("/particles/grains/mass", {n});
    });
    edited("claims-2^40-contacts", Expect::refused, "/contacts/",
           [&](H5Edit& h) { h.put<std::int64_t>(off, {T}, std::int64_t{1} << 40); });
    // A results file given where a trajectory is expected.
    out.push_back({"results file", results, Expect::refused, "a results file, not a trajectory"});
  }

  void add_results_inconsistencies(const std::string& base, std::vector<Case>& out) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto edited = [&](const std::string& name, const std::function<void(H5Edit&)>& f) {
      const auto p = copy(base, "r-" + name);
      {
        H5Edit h(p);
        f(h);
      }
      out.push_back({name, p, Expect::any, ""});
    };
    edited("corr-C-nan", [&](H5Edit& h) { h.put("/corr/C", {0}, nan); });
    edited("corr-C-short", [&](H5Edit& h) { h.replace_claimed("/corr/C", {1}); });
    edited("corr-C-claims-2^33", [&](H5Edit& h) { h.replace_claimed("/corr/C", {hsize_t{1} << 33}); });
    edited("corr-l-centers-inf",
           [&](H5Edit& h) { h.put("/corr/l_centers", {1}, std::numeric_limits<double>::infinity()); });
    edited("forces-pdf-claims-2^33", [&](H5Edit& h) { h.replace_claimed("/forces/pdf", {hsize_t{1} << 33}); });
    out.push_back({"trajectory as results", run, Expect::any, ""});
  }
};

Corpus& corpus() {
  static Corpus c;
  return c;
}

}  // namespace

TEST_CASE("hostile trajectories through info, corr, forces, snapshot: a result or one line and exit 2",
          "[cli][hostile]") {
  auto& c = corpus();
  Tally tally;
  const fs::path out = c.dir.path() / "out";
  fs::create_directories(out);
  for (const auto& k : c.trajectories) {
    check(tally, k, "info", k.path, out / "none");
    check(tally, k, "corr", "-q " + k.path + " -o " + (out / "corr.h5").string(), out / "corr.h5");
    check(tally, k, "forces", k.path + " -o " + (out / "forces.h5").string(), out / "forces.h5");
    check(tally, k, "snapshot", k.path + " --frame 0 -o " + (out / "snap.png").string(), out / "snap.png");
  }
  WARN(c.trajectories.size() << " trajectory cases");
  tally.print();
}

TEST_CASE("hostile results files through xi, aniso, plot: a result or one line and exit 2", "[cli][hostile]") {
  auto& c = corpus();
  Tally tally;
  const fs::path out = c.dir.path() / "rout";
  fs::create_directories(out);
  for (const auto& k : c.results_files) {
    // xi and aniso write into their input: on failure it must be left as it was.
    const auto target = (out / "in.h5").string();
    fs::copy_file(k.path, target, fs::copy_options::overwrite_existing);
    check(tally, k, "xi", target + " -o " + (out / "xi.h5").string(), out / "xi.h5", target);
    check(tally, k, "aniso", target + " -o " + (out / "aniso.h5").string(), out / "aniso.h5", target);
    check(tally, k, "plot", target + " --out " + (out / "plots").string(), out / "plots", target);
  }
  WARN(c.results_files.size() << " results-file cases");
  tally.print();
}

TEST_CASE("hostile trajectories through batch: failed rows, never a crash; results files skipped", "[cli][hostile]") {
  auto& c = corpus();
  // One batch over every trajectory case (a child per run): each row ok or failed with a reason.
  std::string args;
  std::size_t runs = 0;
  for (const auto& k : c.trajectories) {
    if (k.name == "results file") continue;
    args += " " + k.path;
    ++runs;
  }
  const fs::path rd = c.dir.path() / "batch";
  const auto table = (c.dir.path() / "batch-table.h5").string();
  const auto r = test::run_command("timeout -s KILL 300 " + analyze + " batch -q -j 2 --analyses corr,forces" + args +
                                   " " + c.run + " " + c.results + " --results-dir " + rd.string() + " -o " + table);
  INFO(r.output);
  REQUIRE((r.exit_code == 0 || r.exit_code == 1));  // 1: some runs failed (their rows say why)
  CHECK(fs::exists(table));
  CHECK(r.output.find(c.results + ": a results file, not a trajectory (skipped)") != std::string::npos);
  CHECK(!leftovers(rd));
  WARN(runs + 1 << " runs through batch, exit " << r.exit_code);
}

TEST_CASE("the reader refuses each inconsistency with one line naming file and dataset", "[formats][hostile]") {
  // The designed cases alone, so that a failure names the case (the corpus above runs them
  // through every subcommand too): info for what is checked at open, corr for values.
  auto& c = corpus();
  const auto out = c.dir.file("designed-corr.h5");
  for (const auto& k : c.trajectories) {
    if (k.expect == Expect::any) continue;
    const auto r = k.expect == Expect::refused_when_read ? run(analyze + " corr -q " + k.path + " -o " + out)
                                                         : run(analyze + " info " + k.path);
    INFO(k.name << "\n" << r.output);
    if (k.expect == Expect::accepted) {
      CHECK(r.exit_code == 0);
      CHECK(r.output.find("frames       " + std::to_string(c.frames - 1)) != std::string::npos);
    } else {
      CHECK(r.exit_code == 2);
      CHECK(lines(r.output) == 1);
      CHECK(r.output.rfind("grancorr-analyze: " + k.path + ": ", 0) == 0);
      CHECK(r.output.find(k.message) != std::string::npos);
    }
  }
}
