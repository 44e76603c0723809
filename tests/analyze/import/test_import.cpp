// grancorr-analyze import (issue 21): LAMMPS / LIGGGHTS dumps into grancorr trajectories. The real
// sheared run is data-samples/lammps (480 soft discs, LAMMPS 29 Sep 2021, data-samples/README.md).
#include <zlib.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "grancorr/analyze/import/dump_import.hpp"
#include "grancorr/analyze/import/dump_reader.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

using namespace grancorr;
namespace fs = std::filesystem;
namespace imp = grancorr::analyze::import;

namespace {
const std::string analyze_exe = GRANCORR_ANALYZE_EXE;
const std::string sample_dir = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/lammps";
const std::string atoms_gz = sample_dir + "/atoms.dump.gz";
const std::string pairs_gz = sample_dir + "/pairs.dump.gz";
const std::string log_file = sample_dir + "/log.lammps";

std::string read_gz(const std::string& path) {
  gzFile g = gzopen(path.c_str(), "rb");
  REQUIRE(g != nullptr);
  std::string s;
  char buf[1 << 16];
  int n = 0;
  while ((n = gzread(g, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
  gzclose(g);
  return s;
}
void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
void write_gz(const std::string& path, const std::string& text) {
  gzFile g = gzopen(path.c_str(), "wb");
  REQUIRE(g != nullptr);
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
}
// The frames of a dump text, split at "ITEM: TIMESTEP".
std::vector<std::string> split_frames(const std::string& text) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while ((p = text.find("ITEM: TIMESTEP", p)) != std::string::npos) {
    std::size_t q = text.find("ITEM: TIMESTEP", p + 1);
    out.push_back(text.substr(p, q == std::string::npos ? std::string::npos : q - p));
    p = q == std::string::npos ? text.size() : q;
  }
  return out;
}
std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

imp::ImportOptions sample_options(const std::string& out) {
  imp::ImportOptions o;
  o.atoms = atoms_gz;
  o.pairs = pairs_gz;
  o.log = log_file;
  o.output = out;
  return o;
}

struct Refusal {
  int code;
  std::string out;
};
Refusal run_import(const std::string& args) {
  const auto r = test::run_command(analyze_exe + " import lammps " + args);
  return {r.exit_code, r.output};
}
}  // namespace

TEST_CASE("dump reader: columns in any order, triclinic bounds undone, gzip and plain alike", "[import]") {
  test::TempDir dir;
  const std::string text =
      "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
      "-2 10 -2\n0 5 0\n-0.5 0.5 0\nITEM: ATOMS y x id\n1.5 2.5 4\n+3 -1e-1 9\n";
  write_text(dir.file("a.dump"), text);
  write_gz(dir.file("a.dump.gz"), text);
  for (const auto& f : {dir.file("a.dump"), dir.file("a.dump.gz")}) {
    imp::DumpStream s(f, "--atoms");
    imp::DumpHeader h;
    REQUIRE(s.next_header(h));
    CHECK(h.step == 7);
    CHECK(h.rows == 2);
    CHECK(h.box.triclinic);
    CHECK(h.box.xy == -2.0);
    CHECK(h.box.xlo == 0.0);  // bounding box -2 = xlo + min(0, xy)
    CHECK(h.box.Lx() == 10.0);
    std::vector<std::vector<double>> v;
    s.read_rows({2, 1}, {"id", "x"}, v);
    CHECK(v[0] == std::vector<double>{4, 9});
    CHECK(v[1] == std::vector<double>{2.5, -0.1});
    CHECK_FALSE(s.next_header(h));
  }
}

TEST_CASE("dump patterns: LAMMPS '*' numbering in step order, '%' processor parts merged", "[import]") {
  test::TempDir dir;
  auto frame = [](int step, const std::string& rows, int n) {
    return "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(n) +
           "\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x\n" + rows;
  };
  write_text(dir.file("d.100.txt"), frame(100, "1 0.1\n", 1));
  write_text(dir.file("d.20.txt"), frame(20, "1 0.2\n", 1));
  write_text(dir.file("d.3.txt"), frame(3, "1 0.3\n", 1));
  imp::DumpStream s(dir.file("d.*.txt"), "--atoms");
  imp::DumpHeader h;
  std::vector<std::int64_t> steps;
  while (s.next_header(h)) {
    std::vector<std::vector<double>> v;
    s.read_rows({0}, {"id"}, v);
    steps.push_back(h.step);
  }
  CHECK(steps == std::vector<std::int64_t>{3, 20, 100});  // numeric, not lexicographic
  write_text(dir.file("p.0"), frame(5, "1 0.1\n2 0.2\n", 2) + frame(6, "1 0.1\n", 1));
  write_text(dir.file("p.1"), frame(5, "3 0.3\n", 1) + frame(6, "2 0.2\n3 0.3\n", 2));
  imp::DumpStream p(dir.file("p.%"), "--atoms");
  REQUIRE(p.next_header(h));
  CHECK(h.rows == 3);
  std::vector<std::vector<double>> v;
  p.read_rows({0}, {"id"}, v);
  CHECK(v[0] == std::vector<double>{1, 2, 3});
  REQUIRE(p.next_header(h));
  CHECK(h.step == 6);
  p.read_rows({0}, {"id"}, v);
  CHECK(v[0] == std::vector<double>{1, 2, 3});
}

TEST_CASE("the LAMMPS sample imports into a valid trajectory with the Lees-Edwards conventions", "[import][lammps]") {
  test::TempDir dir;
  const auto out = dir.file("run.h5");
  const auto rep = imp::import_dump(sample_options(out));
  CHECK(rep.frames == 8);
  CHECK(rep.grains == 480);
  CHECK_FALSE(fs::exists(out + ".part"));
  formats::TrajectoryReader r(out);  // the reader's validation (FORMAT.md, What the reader checks)
  REQUIRE(r.frames() == 8);
  CHECK(r.grains() == 480);
  CHECK(r.has(formats::Element::contacts));
  CHECK(r.has(formats::Element::contact_velocities));
  CHECK(r.require_parameter("shear_rate") == 1.0);
  CHECK(r.require_parameter("time_step") == 1e-4);
  CHECK(std::get<std::string>(r.parameters().at("source_program")) == "LAMMPS (29 Sep 2021 - Update 2)");
  CHECK(r.parameters().count("contact_velocity_definition") == 1);
  CHECK(r.parameters().count("import_atoms_files") == 1);
  const double Lx = r.Lx(), Ly = r.Ly(), rate = 1.0, dt = 1e-4;
  // Offsets: header tilt - rate Ly dt (pitfall 1), modulo Lx; but frame 0 (step 15000) is the first
  // step of the log's second `run`, whose forces come from the run's setup at the header tilt
  // (pitfall 3). Its header tilt is -9.4405150348891880 (flipped: 1.5 Ly rate t would be 33.4).
  {
    double want = std::fmod(-9.4405150348891880, Lx);
    if (want < 0) want += Lx;
    CHECK(r.offset(0) == Approx(want).margin(1e-12));
    CHECK(r.require_parameter("import_run_start_frames") == 1);
  }
  for (std::int64_t t = 1; t < r.frames(); ++t) {
    double adv = std::fmod(r.offset(t) - r.offset(t - 1), Lx);
    if (adv < 0) adv += Lx;
    const double steps = t == 1 ? 499 : 500;                     // frame 0 has no lag: one step less
    CHECK(adv == Approx(rate * Ly * dt * steps).epsilon(1e-9));  // continuous modulo Lx, through the flip
  }
  // Positions in the centred cell; Σ m c conserved through boundary crossings.
  const auto& m = r.mass();
  double total_mass = 0;
  for (double x : m) total_mass += x;
  std::vector<double> prev_y;
  int crossings = 0;
  double px0 = 0, py0 = 0;
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto p = r.position(t), v = r.velocity(t);
    double px = 0, py = 0;
    for (std::size_t g = 0; g < m.size(); ++g) {
      const double x = p[2 * g], y = p[2 * g + 1];
      CHECK((x >= -0.5 * Lx && x < 0.5 * Lx && y >= -0.5 * Ly && y < 0.5 * Ly));
      px += m[g] * (v[2 * g] - rate * y);
      py += m[g] * v[2 * g + 1];
      if (!prev_y.empty() && std::abs(y - prev_y[g]) > 0.5 * Ly) ++crossings;
    }
    prev_y.clear();
    for (std::size_t g = 0; g < m.size(); ++g) prev_y.push_back(p[2 * g + 1]);
    if (t == 0) {
      px0 = px;
      py0 = py;
    }
    // Scale: the momentum of the mean flow at the top, total_mass rate Ly/2 (~2e3); the dump's 12
    // digits and LAMMPS's own round-off keep Σ m c to ~1e-9 of it. 1e-6 allowed.
    INFO("frame " << t << " P_x " << px << " P_y " << py);
    CHECK(std::abs(px - px0) < 1e-6 * total_mass * rate * Ly / 2);
    CHECK(std::abs(py - py0) < 1e-6 * total_mass * rate * Ly / 2);
    CHECK(std::abs(px) < 1e-3 * total_mass * rate * Ly / 2);  // the input centres the mean flow
  }
  INFO("boundary crossings between frames: " << crossings);
  CHECK(crossings > 0);  // the case under test occurs
}

TEST_CASE("imported per-grain forces equal the summed contact forces within the stated pitfall", "[import][lammps]") {
  test::TempDir dir;
  const auto out = dir.file("run.h5");
  const auto rep = imp::import_dump(sample_options(out));
  formats::TrajectoryReader r(out);
  const double reported = r.require_parameter("import_force_check_max_relative_deviation");
  CHECK(reported == Approx(rep.max_force_deviation));
  INFO("largest deviation of summed pair forces from per-atom forces: " << reported);
  // Pitfall 2 of issue 21: compute pair/local evaluates the damping with full-step local and
  // half-step ghost velocities; the issue saw 7.7 % in the sum. Measured on the sample: see
  // docs/measurements/import.md. Bound: 10 %.
  CHECK(reported < 0.10);
  CHECK(reported > 0.0);  // the pair forces are not copied from the atoms
  // The stored contacts (positive normal force only) against the stored per-grain forces.
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto c = r.contacts(t);
    const auto from_contacts = analyze::forces_from_contacts(480, c.pair, c.normal, c.force_normal, c.force_tangential);
    const auto f = r.force(t);
    double num = 0, den = 0;
    for (std::size_t q = 0; q < f.size(); ++q) {
      num += (from_contacts[q] - f[q]) * (from_contacts[q] - f[q]);
      den += f[q] * f[q];
    }
    INFO("frame " << t << ": " << std::sqrt(num / den));
    // Attractive (damping-dominated) overlaps are dropped from /contacts: they add to the pitfall.
    CHECK(std::sqrt(num / den) < 0.15);
  }
  CHECK(rep.overlapping_without_force >= 0);
}

TEST_CASE("the offset pairs forces with positions as LAMMPS did: pair distances match the dump's dist",
          "[import][lammps]") {
  // pair/local's dist is computed at dump time from ghost atoms placed with the tilt the forces
  // were computed with: our minimum-image distances under the stored offset must equal it for the
  // pairs across the sheared boundary too.
  test::TempDir dir;
  imp::import_dump(sample_options(dir.file("run.h5")));
  formats::TrajectoryReader r(dir.file("run.h5"));
  const double dev = r.require_parameter("import_pair_distance_max_deviation");
  INFO("largest |distance - dump dist| with the log: " << dev);
  CHECK(dev < 1e-8);  // 12 significant digits of positions ~10 and of dist: ~1e-11
  // Without the log the importer cannot know that frame 0 starts a run: it lags that frame's
  // offset by rate Ly dt, and its cross-boundary pairs then miss by up to ~2e-3.
  auto o = sample_options(dir.file("nolog.h5"));
  o.log.clear();
  o.shear_rate = 1.0;
  o.time_step = 1e-4;
  const auto rep = imp::import_dump(o);
  INFO("without the log: " << rep.max_distance_deviation);
  CHECK(rep.max_distance_deviation > 1e-5);
}

TEST_CASE("a direct C(l) of an imported frame equals a brute-force pair sum", "[import][lammps][corr]") {
  test::TempDir dir;
  const auto out = dir.file("run.h5");
  imp::import_dump(sample_options(out));
  formats::TrajectoryReader r(out);
  const std::int64_t t = 3;
  const auto box = r.box(t);
  const auto c = r.contacts(t);
  const auto frame = analyze::make_force_frame(box, r.position(t), r.force(t), c.pair);
  const auto bin = analyze::CorrelationBinning::make(6.0, 0.25, 4);
  analyze::DirectCorrelator dc(bin, 1);
  analyze::FrameHistogram h;
  dc.compute(frame, h);
  // Brute force: every unordered pair, every image within 2 cells, the shortest one.
  std::vector<double> sum(bin.bins(), 0.0), count(bin.bins(), 0.0);
  const std::size_t n = frame.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      double best = 1e300, bx = 0, by = 0;
      for (int ky = -2; ky <= 2; ++ky)
        for (int kx = -2; kx <= 2; ++kx) {
          const double dx = frame.x[j] - frame.x[i] + kx * box.Lx + ky * box.offset;
          const double dy = frame.y[j] - frame.y[i] + ky * box.Ly;
          if (dx * dx + dy * dy < best) {
            best = dx * dx + dy * dy;
            bx = dx;
            by = dy;
          }
        }
      const double l = std::sqrt(best);
      if (l >= bin.l_max()) continue;
      double th = std::atan2(by, bx);
      if (th < 0) th += M_PI;
      if (th >= M_PI) th -= M_PI;
      const int il = static_cast<int>(l / bin.dl);
      const int it = std::min(bin.n_theta - 1, static_cast<int>(th / M_PI * bin.n_theta));
      sum[bin.index(il, it)] += frame.fx[i] * frame.fx[j] + frame.fy[i] * frame.fy[j];
      count[bin.index(il, it)] += 1;
    }
  }
  double total = 0;
  for (std::size_t k = 0; k < bin.bins(); ++k) {
    total += count[k];
    CHECK(h.pair_count[k] == count[k]);
    // sums of ~10^4 products of forces ~10^2: round-off in another order ~1e-9 relative
    CHECK(h.pair_sum[k] == Approx(sum[k]).epsilon(1e-9).margin(1e-6));
  }
  CHECK(total > 1000);  // a real test: many pairs
}

TEST_CASE("import refuses bad input with one line naming file, frame and column; nothing written", "[import][cli]") {
  test::TempDir dir;
  const std::string atoms = read_gz(atoms_gz), pairs = read_gz(pairs_gz);
  const auto fa = split_frames(atoms), fp = split_frames(pairs);
  REQUIRE(fa.size() == 8);
  REQUIRE(fp.size() == 8);
  const auto out = dir.file("bad.h5");
  auto expect_refused = [&](const std::string& args, const std::string& needle) {
    const auto r = run_import(args + " -o " + out);
    INFO(args << "\n" << r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(needle) != std::string::npos);
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(out + ".part"));
  };
  const std::string lg = " --log " + log_file;
  // mismatched timesteps: the pairs dump without its first frame
  std::string p2;
  for (std::size_t k = 1; k < fp.size(); ++k) p2 += fp[k];
  write_text(dir.file("pairs_shifted.dump"), p2);
  expect_refused("--atoms " + atoms_gz + " --pairs " + dir.file("pairs_shifted.dump") + lg,
                 "pairs_shifted.dump: frame 0 (step 15500): step 15500, but frame 0 of the atoms dump");
  // an id out of range in the pairs dump (frame 2): its first row's id1 becomes 99999
  {
    std::string f2 = fp[2];
    const auto row = f2.find('\n', f2.find("ITEM: ENTRIES")) + 1;
    f2.replace(row, f2.find(' ', row) - row, "99999");
    std::string p3 = fp[0] + fp[1] + f2;
    for (std::size_t k = 3; k < fp.size(); ++k) p3 += fp[k];
    write_text(dir.file("pairs_id.dump"), p3);
    expect_refused("--atoms " + atoms_gz + " --pairs " + dir.file("pairs_id.dump") + lg,
                   "pairs_id.dump: frame 2 (step 16000), row 0, column 'id1': atom id 99999 is not in the atoms dump");
  }
  // a missing column
  write_text(dir.file("nomass.dump"), replace_first(atoms, " mass ", " massx "));
  expect_refused("--atoms " + dir.file("nomass.dump") + lg, "no column 'mass' and no --density");
  write_text(dir.file("noy.dump"), replace_first(atoms, " y vx", " yy vx"));
  expect_refused("--atoms " + dir.file("noy.dump") + lg, "frame 0 (step 15000): missing column 'y'");
  // NaN in frame 1
  const std::string an = fa[0] + replace_first(fa[1], "\n186 1 ", "\n186 1 nan ");
  write_text(dir.file("nan.dump"), an);
  {
    const auto r = run_import("--atoms " + dir.file("nan.dump") + lg + " -o " + out);
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("frame 1 (step 15500)") != std::string::npos);
    CHECK(r.out.find("not a finite number ('nan')") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // a non-sheared box while --shear-rate says otherwise: the same tilt in every frame
  std::string flat;
  for (const auto& f : fa) {
    std::string g = f;
    const auto b = g.find("ITEM: BOX BOUNDS");
    const auto e = g.find("ITEM: ATOMS");
    g.replace(b, e - b,
              "ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 21.399577446381993 0\n0 22.239093238583198 0\n-0.5 0.5 0\n");
    flat += g;
  }
  write_text(dir.file("flat.dump"), flat);
  expect_refused("--atoms " + dir.file("flat.dump") + " --shear-rate 1 --dt 1e-4", "the box is not sheared");
  // an orthogonal box
  write_text(
      dir.file("ortho.dump"),
      replace_first(fa[0],
                    "ITEM: BOX BOUNDS xy xz yz pp pp pp\n-9.4405150348891880e+00 2.1399577446381993e+01 "
                    "-9.4405150348891880e+00\n0.0000000000000000e+00 2.2239093238583198e+01 "
                    "0.0000000000000000e+00\n-5.3498943615954986e-01 5.3498943615954986e-01 0.0000000000000000e+00",
                    "ITEM: BOX BOUNDS pp pp pp\n0 21.4\n0 22.2\n-0.5 0.5"));
  expect_refused("--atoms " + dir.file("ortho.dump") + " --shear-rate 1 --dt 1e-4", "orthogonal box");
  // no shear rate, no time step
  expect_refused("--atoms " + atoms_gz, "no shear rate: give --shear-rate");
  expect_refused("--atoms " + atoms_gz + " --shear-rate 1", "no time step: give --dt");
  // a 3D run
  std::string z3 = replace_first(fa[0], " y vx", " y z vx");
  {
    std::istringstream in(z3);
    std::string line, outtext;
    bool rows = false;
    int k = 0;
    while (std::getline(in, line)) {
      if (rows) {
        const auto sp = [&] {
          std::size_t p = 0;
          for (int w = 0; w < 6; ++w) p = line.find(' ', p) + 1;
          return p;
        }();
        line.insert(sp, std::to_string(0.1 * (k++ % 3)) + " ");
      }
      if (line.rfind("ITEM: ATOMS", 0) == 0) rows = true;
      outtext += line + "\n";
    }
    write_text(dir.file("z.dump"), outtext);
  }
  expect_refused("--atoms " + dir.file("z.dump") + lg, "column 'z': spread");
}

TEST_CASE("a truncated last frame: the complete frames are imported, and it is said", "[import][cli]") {
  test::TempDir dir;
  const std::string atoms = read_gz(atoms_gz);
  const auto cut = atoms.substr(0, atoms.size() - 5000);  // inside frame 7's rows
  write_gz(dir.file("cut.dump.gz"), cut);
  const auto out = dir.file("cut.h5");
  const auto r =
      run_import("--atoms " + dir.file("cut.dump.gz") + " --pairs " + pairs_gz + " --log " + log_file + " -o " + out);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("cut.dump.gz: frame 7 (step 18500): the file ends after") != std::string::npos);
  CHECK(r.out.find("imported the 7 complete frames") != std::string::npos);
  formats::TrajectoryReader t(out);
  CHECK(t.frames() == 7);
  CHECK(std::get<std::string>(t.parameters().at("import_notes")).find("imported the 7 complete frames") !=
        std::string::npos);
  // a gzip stream cut short (no gzip trailer) is a truncation too
  {
    std::ifstream in(atoms_gz, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write_text(dir.file("torn.dump.gz"), bytes.substr(0, bytes.size() * 9 / 10));
  }
  const auto r2 =
      run_import("--atoms " + dir.file("torn.dump.gz") + " --log " + log_file + " -o " + dir.file("torn.h5"));
  INFO(r2.out);
  CHECK(r2.code == 0);
  CHECK(r2.out.find("complete frames") != std::string::npos);
}

TEST_CASE("a dump over two run commands: the repeated step is dropped, with a warning", "[import][cli]") {
  test::TempDir dir;
  const std::string atoms = read_gz(atoms_gz);
  const auto fa = split_frames(atoms);
  std::string two;
  for (std::size_t k = 0; k < 4; ++k) two += fa[k];
  two += fa[3];  // the first step of the second run repeats the last of the first
  for (std::size_t k = 4; k < fa.size(); ++k) two += fa[k];
  write_text(dir.file("two.dump"), two);
  const auto out = dir.file("two.h5");
  const auto r = run_import("--atoms " + dir.file("two.dump") + " --shear-rate 1 --dt 1e-4 --density 1 -o " + out);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("1 steps dumped twice (the dump spans 2 'run' commands)") != std::string::npos);
  formats::TrajectoryReader t(out);
  CHECK(t.frames() == 8);
  // --density 1 gives the same masses as the input's set density/disc 1.0
  formats::TrajectoryReader ref_sample = [&] {
    imp::import_dump(sample_options(dir.file("ref.h5")));
    return formats::TrajectoryReader(dir.file("ref.h5"));
  }();
  for (std::size_t g = 0; g < 480; ++g) CHECK(t.mass()[g] == Approx(ref_sample.mass()[g]).epsilon(1e-10));
}

namespace {
// A LAMMPS pairs dump (columns id1 id2 dist and the force on id1, or its normal and tangential
// parts) rewritten as LIGGGHTS writes `compute pair/gran/local` (LIGGGHTS-PUBLIC
// src/compute_pair_gran_local.cpp, add_pair and count_pairs): only pairs that overlap
// (r < r_i + r_j), the values in the compute's fixed order whatever the keyword order, pos (6), vel
// (6), id (3: the two ids and a periodic-image flag), force (3: on the first atom), force_normal
// (3: (F.n) n with n along x_j - x_i), force_tangential (3: F minus that), torque (3), history,
// contactArea (1), delta (1: r_i + r_j - r). `keywords` selects them; values not known here (pos,
// vel, torque, history, area, the periodic flag) are written as 0: the importer skips them.
// The ids must be 1..N (the samples'); positions and offsets from `run`, the LAMMPS import.
std::string liggghts_pairs(const std::string& lammps_pairs, int force_columns, const formats::TrajectoryReader& run,
                           const std::vector<std::string>& keywords) {
  const auto has = [&](const char* k) { return std::find(keywords.begin(), keywords.end(), k) != keywords.end(); };
  std::ostringstream out;
  out.precision(17);
  const auto frames = split_frames(lammps_pairs);
  REQUIRE(static_cast<std::int64_t>(frames.size()) == run.frames());
  const auto& diam = run.diameter();
  const auto N = static_cast<double>(diam.size());
  for (std::size_t t = 0; t < frames.size(); ++t) {
    const auto p = run.position(static_cast<std::int64_t>(t));
    const formats::LeesEdwardsBox le{run.Lx(), run.Ly(), run.offset(static_cast<std::int64_t>(t))};
    std::istringstream in(frames[t]);
    std::string line, head, rows;
    std::int64_t count = 0;
    bool in_rows = false;
    while (std::getline(in, line)) {
      if (!in_rows) {
        if (line.rfind("ITEM: ENTRIES", 0) == 0) {
          int ncol = 0;
          line = "ITEM: ENTRIES";
          ncol = 6 * has("pos") + 6 * has("vel") + 3 * has("id") + 3 * has("force") + 3 * has("force_normal") +
                 3 * has("force_tangential") + 3 * has("torque") + 3 * has("history") + has("contactArea") +
                 has("delta");
          for (int k = 1; k <= ncol; ++k) line += " c_pgl[" + std::to_string(k) + "]";
          in_rows = true;
        }
        head += line + "\n";
        continue;
      }
      std::istringstream w(line);
      double id1 = 0, id2 = 0, dist = 0, F[2] = {0, 0};
      w >> id1 >> id2 >> dist;
      for (int k = 0; k < force_columns; ++k) {  // the parts given (normal, tangential) add up to F
        double v = 0;
        w >> v;
        F[k % 2] += v;
      }
      REQUIRE((id1 >= 1 && id1 <= N && id2 >= 1 && id2 <= N));
      const auto a = static_cast<std::size_t>(id1) - 1, b = static_cast<std::size_t>(id2) - 1;
      const double delta = 0.5 * (diam[a] + diam[b]) - dist;
      if (!(delta > 0)) continue;  // count_pairs: rsq < (r_i + r_j)^2 only
      ++count;
      const auto d = le.minimum_image(p[2 * b] - p[2 * a], p[2 * b + 1] - p[2 * a + 1]);
      const double r = std::hypot(d.x, d.y), nx = d.x / r, ny = d.y / r, fdn = F[0] * nx + F[1] * ny;
      const double fn[2] = {fdn * nx, fdn * ny}, ft[2] = {F[0] - fn[0], F[1] - fn[1]};
      if (has("pos")) rows += "0 0 0 0 0 0 ";
      if (has("vel")) rows += "0 0 0 0 0 0 ";
      std::ostringstream v;
      v.precision(17);
      if (has("id")) v << id1 << ' ' << id2 << " 0 ";
      if (has("force")) v << F[0] << ' ' << F[1] << " 0 ";
      if (has("force_normal")) v << fn[0] << ' ' << fn[1] << " 0 ";
      if (has("force_tangential")) v << ft[0] << ' ' << ft[1] << " 0 ";
      if (has("torque")) v << "0 0 0 ";
      if (has("history")) v << "0 0 0 ";
      if (has("contactArea")) v << "0 ";
      if (has("delta")) v << delta;
      rows += v.str() + "\n";
    }
    head = replace_first(head, "ITEM: NUMBER OF ENTRIES\n", "ITEM: NUMBER OF ENTRIES\n@");
    const auto at = head.find('@'), eol = head.find('\n', at);
    out << head.substr(0, at) << count << head.substr(eol) << rows;
  }
  return out.str();
}
}  // namespace

TEST_CASE("LIGGGHTS compute pair/gran/local columns (a hand-made dump in that format)", "[import][liggghts]") {
  // LIGGGHTS is not in Debian: the pairs of the LAMMPS sample are rewritten in the layout of
  // LIGGGHTS's `compute pair/gran/local id force force_normal force_tangential delta` (13 columns,
  // the importer's default for `import liggghts`), and of the compute's default keywords (pos vel id
  // force torque history contactArea: 25 columns with a 3-value history), mapped by --pair-columns.
  test::TempDir dir;
  imp::import_dump(sample_options(dir.file("lmp.h5")));
  formats::TrajectoryReader b(dir.file("lmp.h5"));
  const std::string lammps = read_gz(pairs_gz);
  write_gz(dir.file("lig.dump.gz"),
           liggghts_pairs(lammps, 2, b, {"id", "force", "force_normal", "force_tangential", "delta"}));
  write_gz(dir.file("lig_default.dump.gz"),
           liggghts_pairs(lammps, 2, b, {"pos", "vel", "id", "force", "torque", "history", "contactArea"}));
  const std::string skip12 = "-,-,-,-,-,-,-,-,-,-,-,-,";
  const std::string common = " --atoms " + atoms_gz + " --log " + log_file;
  for (const auto& args : {" --pairs " + dir.file("lig.dump.gz") + " -o " + dir.file("lig.h5"),
                           " --pairs " + dir.file("lig_default.dump.gz") + " --pair-columns " + skip12 +
                               "id1,id2,-,fx,fy,-,-,-,-,-,-,-,- -o " + dir.file("lig_default.h5")}) {
    const auto r = test::run_command(analyze_exe + " import liggghts" + common + args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  for (const auto& file : {dir.file("lig.h5"), dir.file("lig_default.h5")}) {
    formats::TrajectoryReader a(file);
    INFO(file);
    REQUIRE(a.frames() == b.frames());
    CHECK(std::get<std::string>(a.parameters().at("source_format")).find("LIGGGHTS") != std::string::npos);
    for (std::int64_t t = 0; t < a.frames(); ++t) {
      const auto ca = a.contacts(t), cb = b.contacts(t);
      REQUIRE(ca.size() == cb.size());  // positive normal force implies overlap: the same contacts
      CHECK(ca.pair == cb.pair);
      for (std::size_t k = 0; k < ca.size(); ++k)  // 17 digits written here against the dump's 12
        CHECK(ca.force_normal[k] == Approx(cb.force_normal[k]).epsilon(1e-12));
    }
  }
}

TEST_CASE("LIGGGHTS layout with friction (hand-made from the frictional LAMMPS sample)",
          "[import][liggghts][friction]") {
  // The tangential path of `import liggghts`: the force on atom 1 with its normal and tangential
  // parts as pair/gran/local decomposes them, from data-samples/lammps-friction (gran/hooke/history).
  const std::string fdir = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/lammps-friction";
  test::TempDir dir;
  imp::ImportOptions o;
  o.atoms = fdir + "/atoms.dump.gz";
  o.pairs = fdir + "/pairs.dump.gz";
  o.log = fdir + "/log.lammps";
  o.pair_columns = "id1,id2,dist,fnx,fny,ftx,fty";
  o.output = dir.file("lmp.h5");
  imp::import_dump(o);
  formats::TrajectoryReader b(o.output);
  REQUIRE(b.frictional());
  write_gz(dir.file("lig.dump.gz"),
           liggghts_pairs(read_gz(o.pairs), 4, b, {"id", "force", "force_normal", "force_tangential", "delta"}));
  // Without the total force columns the importer adds the normal and tangential parts.
  const auto r = test::run_command(
      analyze_exe + " import liggghts --atoms " + o.atoms + " --log " + o.log + " --pairs " + dir.file("lig.dump.gz") +
      " --pair-columns id1,id2,-,-,-,-,fnx,fny,-,ftx,fty,-,delta -o " + dir.file("lig.h5"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  formats::TrajectoryReader a(dir.file("lig.h5"));
  REQUIRE(a.frames() == b.frames());
  CHECK(a.require_parameter("friction") == 0.5);
  std::size_t nonzero = 0;
  for (std::int64_t t = 0; t < a.frames(); ++t) {
    const auto ca = a.contacts(t), cb = b.contacts(t);
    REQUIRE(ca.size() == cb.size());
    CHECK(ca.pair == cb.pair);
    REQUIRE(ca.force_tangential.size() == ca.size());
    for (std::size_t k = 0; k < ca.size(); ++k) {  // 17 digits written here against the dump's 12
      const double scale = cb.force_normal[k] + std::abs(cb.force_tangential[k]);
      CHECK(ca.force_normal[k] == Approx(cb.force_normal[k]).margin(1e-12 * scale).epsilon(0));
      CHECK(ca.force_tangential[k] == Approx(cb.force_tangential[k]).margin(1e-12 * scale).epsilon(0));
      nonzero += std::abs(cb.force_tangential[k]) > 1e-3 * cb.force_normal[k];
    }
  }
  CHECK(nonzero > 100);  // the tangential forces under test are there
}

TEST_CASE("info shows the provenance; corr, xi, aniso, forces, snapshot, batch run on an imported run",
          "[import][cli]") {
  test::TempDir dir;
  const auto run = dir.file("runs/lammps.h5");
  fs::create_directories(dir.file("runs"));
  auto r = run_import("--atoms " + atoms_gz + " --pairs " + pairs_gz + " --log " + log_file +
                      " --float32 --compression 4 -o " + run);
  INFO(r.out);
  REQUIRE(r.code == 0);
  auto c = test::run_command(analyze_exe + " info " + run);
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  CHECK(c.output.find("source_program") != std::string::npos);
  CHECK(c.output.find("LAMMPS (29 Sep 2021") != std::string::npos);
  CHECK(c.output.find("atoms.dump.gz") != std::string::npos);
  CHECK(c.output.find("mtime_ns") != std::string::npos);
  CHECK(c.output.find("import_options") != std::string::npos);
  const auto res = dir.file("res.h5");
  c = test::run_command(analyze_exe + " corr " + run + " --lmax 6 --ntheta 4 -q -o " + res);
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  c = test::run_command(analyze_exe + " xi " + res + " --bootstrap 20");
  INFO(c.output);
  CHECK(c.exit_code == 0);
  c = test::run_command(analyze_exe + " aniso " + res + " --bootstrap 20");
  INFO(c.output);
  CHECK(c.exit_code == 0);
  c = test::run_command(analyze_exe + " forces " + run + " --bootstrap 20");
  INFO(c.output);
  CHECK(c.exit_code == 0);
  CHECK(c.output.find("F_bc (Eq. 4) is an approximation") != std::string::npos);
  c = test::run_command(analyze_exe + " snapshot " + run + " -o " + dir.file("s.png"));
  INFO(c.output);
  CHECK(c.exit_code == 0);
  CHECK(fs::exists(dir.file("s.png")));
  c = test::run_command(analyze_exe + " batch " + run +
                        " --analyses corr,xi,aniso,forces --corr-args '--lmax 6 --ntheta 4' "
                        "--xi-args '--bootstrap 20' --aniso-args '--bootstrap 20' --forces-args '--bootstrap 20' -o " +
                        dir.file("t.h5") + " --json");
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  const auto j = nlohmann::json::parse(c.output.substr(c.output.find('{')));
  REQUIRE(j["runs"].size() == 1);
  CHECK(j["runs"][0]["status"] == "ok");
}

TEST_CASE("optional: lmp regenerates the sample dumps and they import to the same run", "[import][lammps][.lmp]") {
  // Hidden by default ([.lmp]) as it runs LAMMPS (~1 CPU-s, ~20 s on a shared machine).
  if (test::run_command("command -v lmp").exit_code != 0) {
    WARN("lmp not found: LAMMPS regeneration skipped");
    return;
  }
  test::TempDir dir;
  fs::copy_file(sample_dir + "/in.shear2d", dir.file("in.shear2d"));
  const auto r = test::run_command("cd " + dir.path().string() + " && lmp -in in.shear2d -log log.lammps -screen none");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(read_gz(dir.file("atoms.dump")) == read_gz(atoms_gz));
  CHECK(read_gz(dir.file("pairs.dump")) == read_gz(pairs_gz));
}

TEST_CASE("column renames (--columns) map unusual header names; the result equals the plain import", "[import][cli]") {
  test::TempDir dir;
  std::string atoms = read_gz(atoms_gz);
  for (std::size_t p = 0; (p = atoms.find(" fx fy ", p)) != std::string::npos;)
    atoms.replace(p, 7, " c_myforce[1] c_myforce[2] ");
  write_gz(dir.file("renamed.dump.gz"), atoms);
  const auto r = run_import("--atoms " + dir.file("renamed.dump.gz") + " --log " + log_file +
                            " --columns 'fx=c_myforce[1],fy=c_myforce[2]' -o " + dir.file("a.h5"));
  INFO(r.out);
  REQUIRE(r.code == 0);
  auto o = sample_options(dir.file("b.h5"));
  o.pairs.clear();
  imp::import_dump(o);
  formats::TrajectoryReader a(dir.file("a.h5")), b(dir.file("b.h5"));
  REQUIRE(a.frames() == b.frames());
  for (std::int64_t t = 0; t < a.frames(); ++t) CHECK(a.force(t) == b.force(t));
  const auto bad = run_import("--atoms " + dir.file("renamed.dump.gz") + " --log " + log_file +
                              " --columns 'fx=nothere' -o " + dir.file("c.h5"));
  CHECK(bad.code == 2);
  CHECK(bad.out.find("column 'nothere' (--columns fx=nothere) is not in the header") != std::string::npos);
}
