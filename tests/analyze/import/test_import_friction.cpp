// grancorr-analyze import, the frictional pair path (issue 21): data-samples/lammps-friction, 320
// soft discs sheared by LAMMPS 29 Sep 2021 with gran/hooke/history, mu = 0.5 (its README). What the
// frictionless sample cannot test: tangential pair forces, their sign and Coulomb bound, torques,
// spins, and the spin part of the recorded tangential velocities.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/run_command.hpp"
#include "common/temp_dir.hpp"
#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/import/dump_import.hpp"
#include "grancorr/analyze/import/dump_reader.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory_reader.hpp"

using namespace grancorr;
namespace imp = grancorr::analyze::import;

namespace {
const std::string analyze_exe = GRANCORR_ANALYZE_EXE;
const std::string dir_f = std::string(GRANCORR_SOURCE_DIR) + "/data-samples/lammps-friction";
const std::string atoms_gz = dir_f + "/atoms.dump.gz";
const std::string pairs_gz = dir_f + "/pairs.dump.gz";
const std::string log_file = dir_f + "/log.lammps";
// pair/local of gran/hooke/history: dist, fx fy = the normal force on atom 1 (single() returns only
// the normal part), p1 p2 = the tangential force on atom 1 (the style's extra quantities).
const std::string pair_columns = "id1,id2,dist,fnx,fny,ftx,fty";
constexpr double mu = 0.5;

imp::ImportOptions options(const std::string& out) {
  imp::ImportOptions o;
  o.atoms = atoms_gz;
  o.pairs = pairs_gz;
  o.log = log_file;
  o.pair_columns = pair_columns;
  o.output = out;
  return o;
}

// Every frame of a dump, the named columns (all rows).
std::vector<std::vector<std::vector<double>>> read_all(const std::string& path, const std::string& option,
                                                       const std::vector<std::string>& names, bool by_position) {
  imp::DumpStream s(path, option);
  imp::DumpHeader h;
  std::vector<std::vector<std::vector<double>>> frames;
  while (s.next_header(h)) {
    std::vector<int> wanted;
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (by_position) {
        wanted.push_back(static_cast<int>(k));
        continue;
      }
      const auto it = std::find(h.columns.begin(), h.columns.end(), names[k]);
      REQUIRE(it != h.columns.end());
      wanted.push_back(static_cast<int>(it - h.columns.begin()));
    }
    frames.emplace_back();
    s.read_rows(wanted, names, frames.back());
  }
  return frames;
}
}  // namespace

TEST_CASE("frictional LAMMPS sample: tangential pair forces along t, within Coulomb, signed as FORMAT.md",
          "[import][lammps][friction]") {
  test::TempDir dir;
  const auto rep = imp::import_dump(options(dir.file("run.h5")));
  formats::TrajectoryReader r(dir.file("run.h5"));
  REQUIRE(r.frames() == 6);
  REQUIRE(r.grains() == 320);
  CHECK(r.frictional());
  CHECK(r.require_parameter("friction") == mu);  // from the log's gran/hooke/history xmu
  const auto pairs = read_all(pairs_gz, "--pairs", {"id1", "id2", "dist", "fnx", "fny", "ftx", "fty"}, true);
  const auto atoms = read_all(atoms_gz, "--atoms", {"id"}, false);
  REQUIRE(pairs.size() == 6);
  // Grain index = rank of the atom id (dump_import).
  std::vector<double> ids = atoms[0][0];
  std::sort(ids.begin(), ids.end());
  const auto index_of = [&](double id) {
    return static_cast<std::int32_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  };
  std::int64_t sliding = 0, sticking = 0, stored = 0, turned = 0;
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto c = r.contacts(t);
    REQUIRE(c.force_tangential.size() == c.size());
    const auto p = r.position(t);
    const formats::LeesEdwardsBox le{r.Lx(), r.Ly(), r.offset(t)};
    const auto& col = pairs[static_cast<std::size_t>(t)];
    std::size_t k = 0;  // the next stored contact: rows with a positive normal force, in row order
    for (std::size_t row = 0; row < col[0].size(); ++row) {
      const auto i = index_of(col[0][row]), j = index_of(col[1][row]);
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      const auto d = le.minimum_image(p[2 * b] - p[2 * a], p[2 * b + 1] - p[2 * a + 1]);
      const double dist = std::hypot(d.x, d.y), nx = d.x / dist, ny = d.y / dist;
      const double fnx = col[3][row], fny = col[4][row], ftx = col[5][row], fty = col[6][row];
      const double fn_mag = std::hypot(fnx, fny), ft_mag = std::hypot(ftx, fty);
      // 12 significant digits of positions (~10) and forces (~100) in the dump: n and the
      // components are good to ~1e-10 relative. 1e-7 of the force scale allowed.
      const double scale = fn_mag + ft_mag + 1e-9;
      INFO("frame " << t << " row " << row << " ids " << col[0][row] << " " << col[1][row]);
      CHECK(std::abs(fnx * ny - fny * nx) < 1e-7 * scale);  // the normal columns lie along n
      // The tangential columns lie along t, except at a run's first step (frame 0 here, the setup
      // of the log's second run): there gran/hooke/history neither updates nor rotates its shear
      // history, so F_t of a pair across the sheared boundary stays perpendicular to the normal of
      // the previous step's tilt, turned by up to gamma_dot Ly dt / dist = 1.85e-3 / 0.9.
      const bool run_start = t == 0;
      CHECK(std::abs(ftx * nx + fty * ny) < (run_start ? 2.5e-3 * ft_mag + 1e-7 * scale : 1e-7 * scale));
      if (run_start && std::abs(ftx * nx + fty * ny) > 1e-7 * scale) ++turned;
      // Coulomb: single() rescales |F_t| to mu |F_n| (its F_n: elastic + damping, these columns),
      // for attractive (damping-dominated) pairs too; round-off of 12 digits: 1e-9 relative.
      CHECK(ft_mag <= mu * fn_mag * (1 + 1e-9) + 1e-12);
      // FORMAT.md: the stored parts are the total pair force, on j, along n and t = (-n_y, n_x)
      const double Fx = fnx + ftx, Fy = fny + fty;
      const double fn = -(Fx * nx + Fy * ny), ft = -(-Fx * ny + Fy * nx);
      if (!(fn > 0)) continue;
      REQUIRE(k < c.size());
      CHECK(c.pair[2 * k] == i);
      CHECK(c.pair[2 * k + 1] == j);
      CHECK(c.force_normal[k] == Approx(fn).epsilon(1e-9));
      CHECK(c.force_tangential[k] == Approx(ft).margin(1e-9 * scale).epsilon(0));
      CHECK(std::abs(c.force_tangential[k]) <= mu * c.force_normal[k] * (1 + 3e-3) + 1e-12);  // run start: as above
      if (std::abs(c.force_tangential[k]) > (1 - 1e-6) * mu * c.force_normal[k])
        ++sliding;
      else if (std::abs(c.force_tangential[k]) > 0)
        ++sticking;
      ++k;
      ++stored;
    }
    CHECK(k == c.size());
  }
  INFO("contacts " << stored << ", sliding " << sliding << ", sticking " << sticking);
  CHECK(stored == rep.contacts);
  // The cases under test occur: contacts at the Coulomb limit and contacts inside the cone.
  CHECK(sliding > 10);
  CHECK(sticking > 10);
  INFO("frame-0 pairs with F_t turned off t: " << turned);
  CHECK(turned > 0);  // the run-start artefact is there (cross-boundary contacts exist in frame 0)
}

TEST_CASE("frictional LAMMPS sample: summed pair forces and torques match the per-atom fx fy tqz",
          "[import][lammps][friction]") {
  test::TempDir dir;
  const auto rep = imp::import_dump(options(dir.file("run.h5")));
  INFO("largest deviation of summed pair forces from per-atom forces: " << rep.max_force_deviation);
  // Pitfall 2 (pair/local re-evaluates the damping, normal and tangential, with half-step ghost
  // velocities): 1.4 % measured on this sample (docs/measurements/import.md). Bound: 10 %.
  CHECK(rep.max_force_deviation < 0.10);
  CHECK(rep.max_force_deviation > 0.0);
  // Without the tangential columns the sums miss the friction: the check must see it. Measured
  // 1.53; bound: 10 times the full import's bound.
  auto o = options(dir.file("normal_only.h5"));
  o.pair_columns = "id1,id2,dist,fnx,fny,-,-";
  const auto normal_only = imp::import_dump(o);
  CHECK(normal_only.max_force_deviation > 0.5);
  // pair/local fx fy taken as the total force, as for other pair styles (for gran/* styles they are
  // the normal force only) on a frictional run: the same miss, and the import says what to do.
  o.pair_columns = "id1,id2,dist,fx,fy,-,-";
  o.output = dir.file("default_columns.h5");
  const auto defaults = imp::import_dump(o);
  CHECK(defaults.max_force_deviation > 0.5);
  REQUIRE(defaults.notes.size() == 1);
  CHECK(defaults.notes[0].find("no tangential force column") != std::string::npos);
  CHECK(rep.notes.empty());

  formats::TrajectoryReader r(dir.file("run.h5"));
  const auto tq = read_all(atoms_gz, "--atoms", {"id", "tqz", "omegaz"}, false);
  std::vector<double> ids = tq[0][0];
  std::sort(ids.begin(), ids.end());
  const auto& diam = r.diameter();
  const std::size_t N = diam.size();
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto c = r.contacts(t);
    // Per-grain forces from the stored contacts, with their tangential parts.
    const auto f_c = analyze::forces_from_contacts(N, c.pair, c.normal, c.force_normal, c.force_tangential);
    const auto f = r.force(t);
    double num = 0, den = 0;
    for (std::size_t q = 0; q < f.size(); ++q) {
      num += (f_c[q] - f[q]) * (f_c[q] - f[q]);
      den += f[q] * f[q];
    }
    INFO("frame " << t << ": forces from /contacts vs per-atom, " << std::sqrt(num / den));
    CHECK(std::sqrt(num / den) < 0.15);  // pitfall 2 plus the dropped attractive overlaps
    // Torques: LAMMPS applies -r_i (n x F_t,i) with the radius as arm; with F_t on j = ft t,
    // torque on i and on j is -r ft (n x t = 1).
    std::vector<double> torque(N, 0.0);
    for (std::size_t k = 0; k < c.size(); ++k) {
      const auto i = static_cast<std::size_t>(c.pair[2 * k]), j = static_cast<std::size_t>(c.pair[2 * k + 1]);
      torque[i] -= 0.5 * diam[i] * c.force_tangential[k];
      torque[j] -= 0.5 * diam[j] * c.force_tangential[k];
    }
    const auto w = r.angular_velocity(t);
    REQUIRE(w.size() == N);
    const auto& col = tq[static_cast<std::size_t>(t)];
    double tnum = 0, tden = 0, wmax = 0;
    for (std::size_t a = 0; a < col[0].size(); ++a) {
      const auto g = static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), col[0][a]) - ids.begin());
      tnum += (torque[g] - col[1][a]) * (torque[g] - col[1][a]);
      tden += col[1][a] * col[1][a];
      CHECK(w[g] == col[2][a]);  // omegaz stored as dumped
      wmax = std::max(wmax, std::abs(w[g]));
    }
    INFO("frame " << t << ": torques from /contacts vs tqz, " << std::sqrt(tnum / tden));
    // A wrong sign of ft would give ~2; the same two causes as the forces. Bound: 15 %.
    CHECK(std::sqrt(tnum / tden) < 0.15);
    CHECK(wmax > 0.1);  // friction spins the grains (about gamma_dot/2 = 0.5)
  }
}

TEST_CASE("frictional import: tangential velocities at the contact point, spins included, as grancorr-sim",
          "[import][lammps][friction]") {
  test::TempDir dir;
  imp::import_dump(options(dir.file("run.h5")));
  formats::TrajectoryReader r(dir.file("run.h5"));
  const double rate = r.require_parameter("shear_rate");
  const auto& diam = r.diameter();
  double spin_part = 0;
  for (std::int64_t t = 0; t < r.frames(); ++t) {
    const auto c = r.contacts(t, true);
    REQUIRE(c.velocity_tangential_pre.size() == c.size());
    const auto p = r.position(t), v = r.velocity(t), w = r.angular_velocity(t);
    const formats::LeesEdwardsBox le{r.Lx(), r.Ly(), r.offset(t)};
    for (std::size_t k = 0; k < c.size(); ++k) {
      const auto i = static_cast<std::size_t>(c.pair[2 * k]), j = static_cast<std::size_t>(c.pair[2 * k + 1]);
      const double dy0 = p[2 * j + 1] - p[2 * i + 1];
      const auto d = le.minimum_image(p[2 * j] - p[2 * i], dy0);
      const double dist = std::hypot(d.x, d.y), nx = d.x / dist, ny = d.y / dist;
      // j's image across the sheared boundary moves with -k gamma_dot Ly.
      const double dvx = v[2 * j] - le.image_y(dy0) * rate * r.Ly() - v[2 * i], dvy = v[2 * j + 1] - v[2 * i + 1];
      // contact point at arm_i = dist r_i / (r_i + r_j) from i (sim/src/detect/build_contacts.cpp)
      const double arm_i = dist * diam[i] / (diam[i] + diam[j]);
      const double spin = w[i] * arm_i + w[j] * (dist - arm_i);
      const double want = -dvx * ny + dvy * nx - spin;
      CHECK(c.velocity_tangential_pre[k] == Approx(want).margin(1e-9 * (std::abs(want) + 1)).epsilon(0));
      CHECK(c.velocity_normal_pre[k] ==
            Approx(dvx * nx + dvy * ny).margin(1e-9 * (std::abs(dvx) + std::abs(dvy) + 1)).epsilon(0));
      spin_part = std::max(spin_part, std::abs(spin));
    }
  }
  CHECK(spin_part > 0.05);  // the spin term is not negligible on this sample
}

TEST_CASE("frictional import: forces and corr run on it, the frictional statistics included",
          "[import][cli][friction]") {
  test::TempDir dir;
  const auto run = dir.file("fric.h5");
  auto c = test::run_command(analyze_exe + " import lammps --atoms " + atoms_gz + " --pairs " + pairs_gz + " --log " +
                             log_file + " --pair-columns " + pair_columns + " --quiet -o " + run);
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  const auto res = dir.file("res.h5");
  c = test::run_command(analyze_exe + " forces " + run + " --bootstrap 20 -o " + res);
  INFO(c.output);
  CHECK(c.exit_code == 0);
  CHECK(c.output.find("F_bc (Eq. 4) is an approximation") != std::string::npos);
  CHECK(c.output.find("friction: sliding") != std::string::npos);  // the frictional statistics ran
  CHECK(c.output.find("Coulomb violations 0.000 %") != std::string::npos);
  c = test::run_command(analyze_exe + " corr " + run + " --lmax 5 --ntheta 4 -q -o " + res);
  INFO(c.output);
  CHECK(c.exit_code == 0);
  c = test::run_command(analyze_exe + " xi " + res + " --bootstrap 20");
  INFO(c.output);
  CHECK(c.exit_code == 0);
}

TEST_CASE("optional: lmp regenerates the frictional sample byte for byte", "[import][lammps][friction][.lmp]") {
  // Hidden by default ([.lmp]) as it runs LAMMPS (~1 CPU-s).
  if (test::run_command("command -v lmp").exit_code != 0) {
    WARN("lmp not found: LAMMPS regeneration skipped");
    return;
  }
  test::TempDir dir;
  const std::string d = dir.path().string();
  auto r = test::run_command("cp " + dir_f + "/in.shear2d-friction " + d + " && cd " + d +
                             " && lmp -in in.shear2d-friction -log log.lammps -screen none");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  r = test::run_command("zcat " + atoms_gz + " | cmp - " + d + "/atoms.dump && zcat " + pairs_gz + " | cmp - " + d +
                        "/pairs.dump");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}
