#include "grancorr/analyze/import/dump_import.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <limits>
#include <optional>

#include "grancorr/analyze/import/dump_reader.hpp"
#include "grancorr/analyze/import/lammps_log.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/formats/trajectory_writer.hpp"
#include "grancorr/formats/version.hpp"

namespace grancorr::analyze::import {

namespace fs = std::filesystem;
using formats::Element;

std::string default_pair_columns(DumpSource source) {
  return source == DumpSource::lammps ? "id1,id2,dist,fx,fy" : "id1,id2,-,fx,fy,-,fnx,fny,-,ftx,fty,-,delta";
}

namespace {

const char* const atom_names[] = {"id", "type", "diameter", "radius", "mass", "x",  "y",     "z",
                                  "vx", "vy",   "vz",       "fx",     "fy",   "fz", "omegaz"};
const char* const pair_names[] = {"id1", "id2", "fx", "fy", "fnx", "fny", "ftx", "fty", "dist", "delta", "-"};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// --columns NAME=HEADER,...: our name → the dump's header name.
std::map<std::string, std::string> parse_column_map(const std::string& s) {
  std::map<std::string, std::string> m;
  if (s.empty()) return m;
  for (const auto& item : split_list(s)) {
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw ImportError("--columns: '" + item + "' is not NAME=HEADER");
    if (std::find(std::begin(atom_names), std::end(atom_names), name) == std::end(atom_names))
      throw ImportError("--columns: '" + name +
                        "' is not one of id, type, diameter, radius, mass, x, y, z, vx, vy, vz, fx, fy, fz, omegaz");
    m[name] = item.substr(eq + 1);
  }
  return m;
}

std::vector<std::string> parse_pair_columns(const std::string& s) {
  auto v = split_list(s);
  for (const auto& n : v)
    if (std::find(std::begin(pair_names), std::end(pair_names), n) == std::end(pair_names))
      throw ImportError("--pair-columns: '" + n +
                        "' is not one of id1, id2, fx, fy, fnx, fny, ftx, fty, dist, delta, -");
  for (const char* need : {"id1", "id2"})
    if (std::count(v.begin(), v.end(), need) != 1)
      throw ImportError(std::string("--pair-columns: needs '") + need + "' once");
  return v;
}

std::string file_identity(const std::vector<std::string>& files) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : files) {
    struct stat st {};
    if (::stat(f.c_str(), &st) != 0) throw ImportError(f + ": cannot stat");
    a.push_back({{"path", fs::absolute(f).lexically_normal().string()},
                 {"size", static_cast<std::int64_t>(st.st_size)},
                 {"mtime_ns", static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec}});
  }
  return a.dump();
}

// Circular distance of a and b modulo L.
double mod_distance(double a, double b, double L) {
  double d = std::fmod(a - b, L);
  if (d < 0) d += L;
  return std::min(d, L - d);
}

struct AtomColumns {
  std::vector<int> index;          // into the header's columns
  std::vector<std::string> names;  // ours, for messages
  int of(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};

AtomColumns resolve_atom_columns(const DumpHeader& h, const std::map<std::string, std::string>& map,
                                 const std::string& where) {
  AtomColumns c;
  auto find = [&](const std::string& name) -> int {
    const auto m = map.find(name);
    const std::string header = m == map.end() ? name : m->second;
    const auto it = std::find(h.columns.begin(), h.columns.end(), header);
    if (it == h.columns.end()) {
      if (m != map.end())
        throw ImportError(where + ": column '" + header + "' (--columns " + name + "=" + header +
                          ") is not in the header");
      return -1;
    }
    return static_cast<int>(it - h.columns.begin());
  };
  std::string header_text;
  for (const auto& col : h.columns) header_text += (header_text.empty() ? "" : " ") + col;
  auto need = [&](const std::string& name) {
    if (find(name) < 0)
      throw ImportError(where + ": missing column '" + name + "' in 'ITEM: ATOMS " + header_text +
                        "' (name another with --columns " + name + "=HEADER)");
  };
  for (const char* n : {"id", "x", "y"}) need(n);
  if (find("diameter") < 0 && find("radius") < 0)
    throw ImportError(where + ": missing column 'diameter' or 'radius' in 'ITEM: ATOMS " + header_text + "'");
  for (const char* pair : {"v", "f"}) {
    const bool x = find(std::string(pair) + "x") >= 0, y = find(std::string(pair) + "y") >= 0;
    if (x != y) need(std::string(pair) + (x ? "y" : "x"));
  }
  for (const char* n : atom_names) {
    const int k = find(n);
    if (k < 0) continue;
    if (std::string(n) == "radius" && find("diameter") >= 0) continue;
    c.index.push_back(k);
    c.names.emplace_back(n);
  }
  return c;
}

struct PairColumns {
  std::vector<int> index;
  std::vector<std::string> names;
  int of(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};

void print_progress(const std::string& text) {
  std::fprintf(stderr, "\r%s\033[K", text.c_str());
  std::fflush(stderr);
}

}  // namespace

ImportReport import_dump(const ImportOptions& o) {
  ImportReport rep;
  const char* program = o.source == DumpSource::lammps ? "LAMMPS" : "LIGGGHTS";
  const auto column_map = parse_column_map(o.columns);
  const auto pair_meaning =
      parse_pair_columns(o.pair_columns.empty() ? default_pair_columns(o.source) : o.pair_columns);

  std::optional<LammpsLog> log;
  if (!o.log.empty()) log = read_lammps_log(o.log);
  double rate = o.shear_rate, dt = o.time_step;
  if (std::isnan(rate) && log) rate = log->shear_rate;
  if (std::isnan(dt) && log) dt = log->time_step;
  if (std::isnan(rate))
    throw ImportError(o.log.empty()
                          ? "no shear rate: give --shear-rate, or --log with the 'fix ... deform ... xy erate G' line"
                          : o.log + ": no 'fix ... deform ... xy erate G' line: give --shear-rate");
  if (std::isnan(dt))
    throw ImportError(o.log.empty() ? "no time step: give --dt, or --log with the 'timestep' line"
                                    : o.log + ": no 'timestep' line: give --dt");
  if (!(rate > 0)) throw ImportError(fmt::format("shear rate {}: must be > 0 (a sheared run)", rate));
  if (!(dt > 0)) throw ImportError(fmt::format("time step {}: must be > 0", dt));
  if (log && log->dimension == 3)
    throw ImportError(o.log + ": 'dimension 3': a 3D run; grancorr is 2D (dimension 2, fix enforce2d)");
  double friction = o.friction;
  if (std::isnan(friction) && log && !std::isnan(log->friction)) friction = log->friction;
  const bool has_tangential = std::count(pair_meaning.begin(), pair_meaning.end(), "ftx") > 0;
  if (std::isnan(friction)) friction = 0.0;
  const bool frictional = friction > 0 || (has_tangential && !o.pairs.empty());

  DumpStream atoms(o.atoms, "--atoms");
  std::optional<DumpStream> pairs;
  if (!o.pairs.empty()) pairs.emplace(o.pairs, "--pairs");

  const std::string part = o.output + ".part";
  std::unique_ptr<formats::TrajectoryWriter> writer;
  auto cleanup = [&] {
    writer.reset();
    std::error_code ec;
    fs::remove(part, ec);
  };
  try {
    DumpHeader h, ph;
    if (!atoms.next_header(h)) throw ImportError(atoms.files().front() + ": no frame");
    const std::string where0 = atoms.where();
    if (h.item != "ATOMS") throw ImportError(where0 + ": 'ITEM: " + h.item + "': not a per-atom dump (dump custom)");
    const AtomColumns ac = resolve_atom_columns(h, column_map, where0);
    const int c_id = ac.of("id"), c_x = ac.of("x"), c_y = ac.of("y"), c_z = ac.of("z"), c_vx = ac.of("vx"),
              c_vy = ac.of("vy"), c_fx = ac.of("fx"), c_fy = ac.of("fy"), c_w = ac.of("omegaz"),
              c_d = ac.of("diameter"), c_r = ac.of("radius"), c_m = ac.of("mass");
    if (c_m < 0 && std::isnan(o.density))
      throw ImportError(where0 + ": no column 'mass' and no --density (2D discs: m = density*pi*d^2/4)");
    const bool has_v = c_vx >= 0, has_f = c_fx >= 0;
    const DumpBox box0 = h.box;
    const double Lx = box0.Lx(), Ly = box0.Ly();
    if (!(Lx > 0) || !(Ly > 0)) throw ImportError(where0 + ": box of size " + fmt::format("{} x {}", Lx, Ly));
    const double x0 = box0.xlo + 0.5 * Lx, y0 = box0.ylo + 0.5 * Ly;
    const double lag = rate * Ly * dt;  // the tilt change of one step (pitfall 1)

    std::vector<std::vector<double>> col, pcol;
    atoms.read_rows(ac.index, ac.names, col);
    const auto N = static_cast<std::size_t>(h.rows);
    if (N == 0) throw ImportError(where0 + ": no atoms");
    // ids → grain index: ascending id order.
    std::vector<std::int64_t> ids(N);
    for (std::size_t a = 0; a < N; ++a) {
      const double v = col[static_cast<std::size_t>(c_id)][a];
      if (v != std::floor(v) || v < 1 || v > 9e15)
        throw ImportError(where0 + ", column 'id': not a positive integer id");
      ids[a] = static_cast<std::int64_t>(v);
    }
    std::vector<std::int64_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      throw ImportError(where0 + ", column 'id': an id appears twice");
    const bool dense = sorted.back() <= static_cast<std::int64_t>(16 * N + 1024);
    std::vector<std::int32_t> dense_index;
    if (dense) {
      dense_index.assign(static_cast<std::size_t>(sorted.back() + 1), -1);
      for (std::size_t k = 0; k < N; ++k)
        dense_index[static_cast<std::size_t>(sorted[k])] = static_cast<std::int32_t>(k);
    }
    auto index_of = [&](double idv) -> std::int32_t {
      if (!(idv >= 1) || idv != std::floor(idv) || idv > 9e15) return -1;
      const auto id = static_cast<std::int64_t>(idv);
      if (dense)
        return id < static_cast<std::int64_t>(dense_index.size()) ? dense_index[static_cast<std::size_t>(id)] : -1;
      const auto it = std::lower_bound(sorted.begin(), sorted.end(), id);
      return it != sorted.end() && *it == id ? static_cast<std::int32_t>(it - sorted.begin()) : -1;
    };

    formats::RunDescription run;
    run.Lx = Lx;
    run.Ly = Ly;
    run.diameter.assign(N, 0.0);
    run.mass.assign(N, 0.0);
    for (std::size_t a = 0; a < N; ++a) {
      const auto g = static_cast<std::size_t>(index_of(static_cast<double>(ids[a])));
      const double d = c_d >= 0 ? col[static_cast<std::size_t>(c_d)][a] : 2.0 * col[static_cast<std::size_t>(c_r)][a];
      if (!(d > 0))
        throw ImportError(where0 + ", column '" + std::string(c_d >= 0 ? "diameter" : "radius") + "': not positive");
      run.diameter[g] = d;
      run.mass[g] =
          !std::isnan(o.density) ? o.density * std::numbers::pi * d * d / 4.0 : col[static_cast<std::size_t>(c_m)][a];
      if (!(run.mass[g] > 0)) throw ImportError(where0 + ", column 'mass': not positive");
    }
    double dsum = 0, dmin = run.diameter[0], dmax = dmin, area = 0;
    for (double d : run.diameter) {
      dsum += d;
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
      area += std::numbers::pi * d * d / 4.0;
    }

    formats::Parameters& P = run.parameters;
    P["grain_count"] = static_cast<std::int64_t>(N);
    P["packing_fraction"] = area / (Lx * Ly);
    P["shear_rate"] = rate;
    P["time_step"] = dt;
    P["friction"] = friction;
    if (!std::isnan(o.restitution)) {
      P["restitution_normal"] = o.restitution;
      P["restitution_normal_source"] = std::string("--restitution");
    } else if (log && log->stiffness > 0 && log->damping >= 0) {
      // Hooke contact with viscous damping m_eff gamma_n v_n: e = exp(-pi gamma_n / sqrt(4 kn/m_eff - gamma_n^2)),
      // for two grains of the mean mass (m_eff = m/2); the restitution varies with the pair's masses.
      double msum = 0;
      for (double mg : run.mass) msum += mg;
      const double meff = 0.5 * msum / static_cast<double>(N);
      const double disc = 4.0 * log->stiffness / meff - log->damping * log->damping;
      if (disc > 0) {
        P["restitution_normal"] = std::exp(-std::numbers::pi * log->damping / std::sqrt(disc));
        P["restitution_normal_source"] = fmt::format(
            "log: {} (Hooke kn {:g}, gamma_n {:g}, two grains of the mean mass; varies with the pair's masses)",
            log->pair_style, log->stiffness, log->damping);
      }
    }
    P["diameter_mean"] = dsum / static_cast<double>(N);
    P["diameter_halfwidth"] = 0.5 * (dmax - dmin);
    P["command_line"] = o.command_line;
    P["grancorr_version"] = std::string(formats::version());
    P["grancorr_revision"] = std::string(formats::source_revision());
    P["source_program"] = log && !log->version.empty() ? log->version : std::string(program);
    P["source_format"] =
        std::string(program) + " text dumps: dump custom (atoms)" +
        (o.pairs.empty() ? ""
                         : " + dump local (pairs: " +
                               (o.pair_columns.empty() ? default_pair_columns(o.source) : o.pair_columns) + ")");
    P["import_options"] = o.options_json;
    P["import_atoms_files"] = file_identity(atoms.files());
    if (pairs) P["import_pairs_files"] = file_identity(pairs->files());
    if (!o.log.empty()) P["import_log_file"] = file_identity({o.log});
    P["import_shear_rate_source"] =
        std::string(!std::isnan(o.shear_rate) ? "--shear-rate" : "log: " + log->deform_line);
    P["import_time_step_source"] = std::string(!std::isnan(o.time_step) ? "--dt" : "log: timestep");
    P["lees_edwards_offset_definition"] = std::string(
        "force tilt: dump header xy - shear_rate*Ly*time_step, modulo Lx (LAMMPS fix deform changes the tilt "
        "after the force call: the forces of step n were computed with the tilt of step n-1)");
    P["lees_edwards_force_tilt_lag"] = lag;
    P["import_origin"] = fmt::format("positions moved by ({:.17g}, {:.17g}): the cell centre", -x0, -y0);
    if (pairs) {
      P["contact_velocity_definition"] = std::string(
          "at_recorded_step: soft-sphere relative velocities (v_j - v_i).n, .t at the dumped step, "
          "not before a collision; F_bc (Eq. 4) from them is an approximation");
      P["contact_force_definition"] =
          std::string("pairs of the local dump with a positive normal force -F_1.n (F_1: force on atom 1 from atom 2)");
    }
    // The first step of each `run` (from step 0, no reset_timestep): its forces come from the run's
    // setup, computed with the header tilt (pitfall 3), not one step behind it.
    std::vector<std::int64_t> run_starts;
    if (log) {
      std::int64_t s0 = 0;
      for (auto n : log->run_steps) {
        run_starts.push_back(s0);
        s0 += n;
      }
    }
    std::int64_t run_start_frames = 0, first_step = -1;

    formats::WriterOptions wo;
    wo.single_precision = o.single_precision;
    wo.compression = o.compression;
    wo.frictional = frictional;
    wo.author = "grancorr-analyze import " + std::string(o.source == DumpSource::lammps ? "lammps" : "liggghts");
    formats::ElementMask m = 0;
    if (has_v) m |= static_cast<unsigned>(Element::velocity);
    if (has_f) m |= static_cast<unsigned>(Element::force);
    if (frictional && c_w >= 0) m |= static_cast<unsigned>(Element::angular_velocity);
    if (pairs) m |= static_cast<unsigned>(Element::contacts);
    if (pairs && has_v)
      m |= static_cast<unsigned>(Element::contact_velocities) | static_cast<unsigned>(Element::observables);
    wo.elements = m;
    {
      std::error_code ec;
      fs::remove(part, ec);
    }
    writer = std::make_unique<formats::TrajectoryWriter>(part, run, wo);

    PairColumns pc;
    std::vector<double> pair_force_sum;
    std::int64_t last_step = -1, duplicates = 0;
    double last_tilt = 0;
    auto t_start = std::chrono::steady_clock::now(), t_last = t_start;
    std::int64_t frame_no = 0;
    std::vector<std::size_t> order(N);
    for (;;) {
      const std::string where = atoms.where();
      // --- the atoms frame: h is read, col holds its rows
      if (static_cast<std::size_t>(h.rows) != N)
        throw ImportError(fmt::format("{}: {} atoms, frame 0 has {}", where, h.rows, N));
      if (std::abs(h.box.Lx() - Lx) > 1e-9 * Lx || std::abs(h.box.Ly() - Ly) > 1e-9 * Ly ||
          std::abs(h.box.xlo - box0.xlo) > 1e-9 * Lx || std::abs(h.box.ylo - box0.ylo) > 1e-9 * Ly)
        throw ImportError(
            where +
            ": the box changes size or position: only simple shear at constant Lx, Ly (fix deform xy) is imported");
      if (h.box.xz != 0 || h.box.yz != 0) throw ImportError(where + ": tilt xz or yz is not 0: a 3D run");
      if (!h.box.triclinic)
        throw ImportError(
            fmt::format("{}: orthogonal box (no xy tilt in 'ITEM: BOX BOUNDS') but the shear rate is {}: "
                        "not a sheared run (fix deform xy erate ... remap v)",
                        where, rate));
      const bool duplicate = h.step == last_step;  // the first step of a later `run`
      if (!duplicate && h.step < last_step)
        throw ImportError(fmt::format("{}: step {} after step {}: steps must increase", where, h.step, last_step));
      if (frame_no > 0 && !duplicate) {
        const double expect = last_tilt + lag * static_cast<double>(h.step - last_step);
        if (mod_distance(h.box.xy, expect, Lx) > 1e-6 * Lx + 1e-9 * std::abs(expect - last_tilt))
          throw ImportError(fmt::format(
              "{}: tilt xy = {:.10g} where shear rate {} and time step {} give {:.10g} (mod Lx "
              "= {:.10g}) from the previous frame: {}",
              where, h.box.xy, rate, dt, std::fmod(expect, Lx), Lx,
              std::abs(h.box.xy - last_tilt) < 1e-12 * Lx ? "the box is not sheared"
                                                          : "the shear rate or time step does not match the box"));
      }
      if (c_z >= 0) {
        const auto& z = col[static_cast<std::size_t>(c_z)];
        const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
        if (*hi - *lo > 1e-9 * Ly)
          throw ImportError(fmt::format(
              "{}, column 'z': spread {:.3g}: a 3D run; grancorr imports 2D runs (dimension 2, fix enforce2d)", where,
              *hi - *lo));
      }
      formats::FrameData f;
      formats::LeesEdwardsBox le{Lx, Ly, 0.0};
      const bool at_run_start = std::find(run_starts.begin(), run_starts.end(), h.step) != run_starts.end();
      le.offset = le.wrap_offset(at_run_start ? h.box.xy : h.box.xy - lag);
      f.step = h.step;
      f.time = std::isnan(h.time) ? static_cast<double>(h.step) * dt : h.time;
      f.offset = le.offset;
      f.position.assign(2 * N, 0.0);
      if (has_v) f.velocity.assign(2 * N, 0.0);
      if (has_f) f.force.assign(2 * N, 0.0);
      if (has(m, Element::angular_velocity)) f.angular_velocity.assign(N, 0.0);
      std::vector<char> seen(N, 0);
      for (std::size_t a = 0; a < N; ++a) {
        const std::int32_t g = index_of(col[static_cast<std::size_t>(c_id)][a]);
        if (g < 0 || seen[static_cast<std::size_t>(g)])
          throw ImportError(fmt::format("{}, column 'id': atom id {} {}", where, col[static_cast<std::size_t>(c_id)][a],
                                        g < 0 ? "is not among the ids of frame 0" : "appears twice"));
        const auto gi = static_cast<std::size_t>(g);
        seen[gi] = 1;
        double x = col[static_cast<std::size_t>(c_x)][a] - x0, y = col[static_cast<std::size_t>(c_y)][a] - y0;
        const int k = le.wrap(x, y);
        f.position[2 * gi] = x;
        f.position[2 * gi + 1] = y;
        if (has_v) {
          // A grain moved down k images: its lab velocity loses k shear_rate Ly (remap v).
          f.velocity[2 * gi] = col[static_cast<std::size_t>(c_vx)][a] - k * rate * Ly;
          f.velocity[2 * gi + 1] = col[static_cast<std::size_t>(c_vy)][a];
        }
        if (has_f) {
          f.force[2 * gi] = col[static_cast<std::size_t>(c_fx)][a];
          f.force[2 * gi + 1] = col[static_cast<std::size_t>(c_fy)][a];
        }
        if (!f.angular_velocity.empty()) f.angular_velocity[gi] = col[static_cast<std::size_t>(c_w)][a];
        const double d = c_d >= 0 ? col[static_cast<std::size_t>(c_d)][a] : 2.0 * col[static_cast<std::size_t>(c_r)][a];
        if (std::abs(d - run.diameter[gi]) > 1e-9 * d)
          throw ImportError(fmt::format("{}, column '{}': atom {} changes size: a trajectory has fixed diameters",
                                        where, c_d >= 0 ? "diameter" : "radius", ids[a]));
      }

      // --- the pairs frame at the same step
      bool pairs_ok = false;
      if (pairs) {
        bool got = false;
        try {
          got = pairs->next_header(ph);
        } catch (const TruncatedFrame& e) {
          rep.notes.push_back(std::string(e.what()) + fmt::format(": imported the {} complete frames", rep.frames));
          break;
        }
        if (!got) {
          rep.notes.push_back(fmt::format("{}: ends after {} frames, {} has more: imported the {} frames of both",
                                          pairs->files().back(), pairs->frame(), o.atoms, rep.frames));
          break;
        }
        const std::string pwhere = pairs->where();
        if (ph.step != h.step)
          throw ImportError(
              fmt::format("{}: step {}, but frame {} of the atoms dump ({}) is step {}: the two dumps must be "
                          "written at the same steps",
                          pwhere, ph.step, atoms.frame(), atoms.files().front(), h.step));
        if (ph.item != "ENTRIES")
          throw ImportError(pwhere + ": 'ITEM: " + ph.item + "': not a local dump (dump local)");
        if (ph.columns.size() != pair_meaning.size())
          throw ImportError(fmt::format("{}: {} columns, --pair-columns '{}' names {}", pwhere, ph.columns.size(),
                                        o.pair_columns.empty() ? default_pair_columns(o.source) : o.pair_columns,
                                        pair_meaning.size()));
        pc = {};
        for (std::size_t k = 0; k < pair_meaning.size(); ++k) {
          if (pair_meaning[k] == "-") continue;
          pc.index.push_back(static_cast<int>(k));
          pc.names.push_back(pair_meaning[k] + " (" + ph.columns[k] + ")");
        }
        try {
          pairs->read_rows(pc.index, pc.names, pcol);
        } catch (const TruncatedFrame& e) {
          rep.notes.push_back(std::string(e.what()) + fmt::format(": imported the {} complete frames", rep.frames));
          break;
        }
        for (auto& n : pc.names) n = n.substr(0, n.find(' '));
        pairs_ok = true;
      }
      if (duplicate) {
        ++duplicates;
      } else {
        if (pairs_ok) {
          const int p1 = pc.of("id1"), p2 = pc.of("id2"), pfx = pc.of("fx"), pfy = pc.of("fy"), pnx = pc.of("fnx"),
                    pny = pc.of("fny"), ptx = pc.of("ftx"), pty = pc.of("fty"), pdist = pc.of("dist");
          const auto K = static_cast<std::size_t>(ph.rows);
          pair_force_sum.assign(2 * N, 0.0);
          double max_overlap = 0, stress[2][2] = {{0, 0}, {0, 0}};
          std::vector<char> touched(N, 0);
          const std::string pwhere = pairs->where();
          for (std::size_t r = 0; r < K; ++r) {
            const std::int32_t i = index_of(pcol[static_cast<std::size_t>(p1)][r]);
            const std::int32_t j = index_of(pcol[static_cast<std::size_t>(p2)][r]);
            if (i < 0 || j < 0 || i == j)
              throw ImportError(fmt::format("{}, row {}, column '{}': atom id {} {}", pwhere, r, i < 0 ? "id1" : "id2",
                                            pcol[static_cast<std::size_t>(i < 0 ? p1 : p2)][r],
                                            i == j ? "paired with itself" : "is not in the atoms dump"));
            const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
            double F1x = 0, F1y = 0;
            if (pfx >= 0) {
              F1x = pcol[static_cast<std::size_t>(pfx)][r];
              F1y = pcol[static_cast<std::size_t>(pfy)][r];
            } else {
              if (pnx >= 0) {
                F1x += pcol[static_cast<std::size_t>(pnx)][r];
                F1y += pcol[static_cast<std::size_t>(pny)][r];
              }
              if (ptx >= 0) {
                F1x += pcol[static_cast<std::size_t>(ptx)][r];
                F1y += pcol[static_cast<std::size_t>(pty)][r];
              }
            }
            pair_force_sum[2 * a] += F1x;
            pair_force_sum[2 * a + 1] += F1y;
            pair_force_sum[2 * b] -= F1x;
            pair_force_sum[2 * b + 1] -= F1y;
            const double dxr = f.position[2 * b] - f.position[2 * a],
                         dyr = f.position[2 * b + 1] - f.position[2 * a + 1];
            const formats::Vec2 dv = le.minimum_image(dxr, dyr);
            const double dist = std::hypot(dv.x, dv.y);
            if (!(dist > 0))
              throw ImportError(
                  fmt::format("{}, row {}: atoms {} and {} at the same place", pwhere, r, sorted[a], sorted[b]));
            if (pdist >= 0) {  // LAMMPS's own distance: checks the offset that pairs forces and positions
              const double e = std::abs(dist - pcol[static_cast<std::size_t>(pdist)][r]);
              if (e > rep.max_distance_deviation) rep.max_distance_deviation = e;
            }
            const double nx = dv.x / dist, ny = dv.y / dist;
            const double fn = -(F1x * nx + F1y * ny), ft = -(-F1x * ny + F1y * nx);
            const double overlap = 0.5 * (run.diameter[a] + run.diameter[b]) - dist;
            if (!(fn > 0)) {
              if (overlap > 0) ++rep.overlapping_without_force;
              continue;
            }
            max_overlap = std::max(max_overlap, overlap);
            touched[a] = touched[b] = 1;
            f.pair.push_back(i);
            f.pair.push_back(j);
            f.normal.push_back(nx);
            f.normal.push_back(ny);
            f.force_normal.push_back(fn);
            if (frictional) f.force_tangential.push_back(ft);
            // the force on j is fn n + ft t, its arm from i is dv
            const double Fx = fn * nx - ft * ny, Fy = fn * ny + ft * nx;
            stress[0][0] += dv.x * Fx;
            stress[0][1] += dv.x * Fy;
            stress[1][0] += dv.y * Fx;
            stress[1][1] += dv.y * Fy;
            if (has_v) {
              const double k = le.image_y(dyr);
              const double rvx = f.velocity[2 * b] - k * rate * Ly - f.velocity[2 * a];
              const double rvy = f.velocity[2 * b + 1] - f.velocity[2 * a + 1];
              f.velocity_normal_pre.push_back(rvx * nx + rvy * ny);
              // at the contact point, as grancorr-sim records it: each spin acts on its arm, the
              // centre distance split in proportion to the radii
              double spin_t = 0;
              if (!f.angular_velocity.empty()) {
                const double arm_a = dist * run.diameter[a] / (run.diameter[a] + run.diameter[b]);
                spin_t = f.angular_velocity[a] * arm_a + f.angular_velocity[b] * (dist - arm_a);
              }
              f.velocity_tangential_pre.push_back(-rvx * ny + rvy * nx - spin_t);
            }
          }
          if (has_f) {  // pitfall 2: pair forces against per-atom forces
            double num = 0, den = 0;
            for (std::size_t q = 0; q < 2 * N; ++q) {
              num += (pair_force_sum[q] - f.force[q]) * (pair_force_sum[q] - f.force[q]);
              den += f.force[q] * f.force[q];
            }
            const double dev =
                den > 0 ? std::sqrt(num / den) : (num > 0 ? std::numeric_limits<double>::infinity() : 0.0);
            if (std::isnan(rep.max_force_deviation) || dev > rep.max_force_deviation) {
              rep.max_force_deviation = dev;
              rep.max_force_deviation_frame = rep.frames;
            }
          }
          if (has_v) {
            double msum = 0, kin = 0, spin = 0, cm[2][2] = {{0, 0}, {0, 0}};
            for (std::size_t g = 0; g < N; ++g) {
              const double cx = f.velocity[2 * g] - rate * f.position[2 * g + 1], cy = f.velocity[2 * g + 1];
              const double mg = run.mass[g];
              msum += mg;
              cm[0][0] += mg * cx * cx;
              cm[0][1] += mg * cx * cy;
              cm[1][0] += mg * cy * cx;
              cm[1][1] += mg * cy * cy;
              kin += 0.5 * mg * (cx * cx + cy * cy);
              if (!f.angular_velocity.empty())
                spin += 0.5 * (mg * run.diameter[g] * run.diameter[g] / 8.0) * f.angular_velocity[g] *
                        f.angular_velocity[g];
            }
            const double A = Lx * Ly;
            for (int p = 0; p < 2; ++p)
              for (int q = 0; q < 2; ++q) f.stress[p][q] = (cm[p][q] + stress[p][q]) / A;
            std::size_t contacting = 0;
            for (char t : touched) contacting += t != 0;
            const double kc = static_cast<double>(f.force_normal.size());
            f.scalars[0] = kin / msum;  // Σ m c² / (2 Σ m)
            f.scalars[1] = kin + spin;
            f.scalars[2] = kc;
            f.scalars[3] = contacting ? 2.0 * kc / static_cast<double>(contacting) : 0.0;
            f.scalars[6] = max_overlap;
            f.scalars[8] = static_cast<double>(K);
          }
          rep.contacts += static_cast<std::int64_t>(f.force_normal.size());
        }
        writer->append(f);
        if (at_run_start) ++run_start_frames;
        if (first_step < 0) first_step = h.step;
        ++rep.frames;
        last_step = h.step;
        last_tilt = h.box.xy;
      }
      ++frame_no;
      if (o.progress) {
        const auto now = std::chrono::steady_clock::now();
        if (now - t_last > std::chrono::milliseconds(500)) {
          t_last = now;
          const double s = std::chrono::duration<double>(now - t_start).count();
          const double mb = static_cast<double>(atoms.bytes() + (pairs ? pairs->bytes() : 0)) / 1e6;
          print_progress(fmt::format("import: {} frames, {:.0f} MB of text, {:.0f} MB/s", rep.frames, mb, mb / s));
        }
      }
      // --- the next atoms frame
      try {
        if (!atoms.next_header(h)) break;
        if (h.item != "ATOMS" ||
            h.columns.size() <= static_cast<std::size_t>(*std::max_element(ac.index.begin(), ac.index.end())))
          throw ImportError(atoms.where() + ": its columns differ from frame 0's");
        atoms.read_rows(ac.index, ac.names, col);
      } catch (const TruncatedFrame& e) {
        rep.notes.push_back(std::string(e.what()) + fmt::format(": imported the {} complete frames", rep.frames));
        break;
      }
    }
    if (o.progress) print_progress("");
    if (o.progress) std::fprintf(stderr, "\r");
    if (duplicates > 0)
      rep.notes.push_back(
          fmt::format("{}: {} steps dumped twice (the dump spans {} 'run' commands): kept the first copy "
                      "of each; a later run recomputes forces with the header tilt",
                      o.atoms, duplicates, duplicates + 1));
    if (rep.frames == 0) throw ImportError(o.atoms + ": no complete frame");
    for (auto b : run_starts)
      if (b > first_step && b <= last_step)
        rep.notes.push_back(
            fmt::format("{}: the dump spans several 'run' commands (one starts at step {}): the forces "
                        "of a run's first step are computed with the header tilt, so overlaps across "
                        "the sheared boundary shift by shear_rate*Ly*dt = {:.3g} there",
                        o.atoms, b, lag));
    // gran/* single() gives pair/local only the normal force: friction needs its p1 p2 columns too
    if (o.source == DumpSource::lammps && pairs && friction > 0 && !has_tangential)
      rep.notes.push_back(fmt::format(
          "{}: friction {} but no tangential force column: for the LAMMPS gran/* styles pair/local fx fy are "
          "the normal force only; dump the tangential force too (pair/local p1 p2) and give --pair-columns "
          "id1,id2,dist,fnx,fny,ftx,fty",
          o.pairs, friction));
    writer->close();
    writer.reset();
    formats::Parameters after;
    after["import_frames"] = rep.frames;
    after["import_duplicate_steps_skipped"] = duplicates;
    std::string notes;
    for (const auto& n : rep.notes) notes += (notes.empty() ? "" : "\n") + n;
    after["import_notes"] = notes;
    after["import_run_start_frames"] = run_start_frames;
    if (run_start_frames > 0)
      after["import_run_start_definition"] = std::string(
          "frames at the first step of a 'run' (from the log) use the header tilt as offset: their forces "
          "come from the run's setup");
    if (pairs) {
      after["import_overlapping_without_force"] = rep.overlapping_without_force;
      if (!std::isnan(rep.max_force_deviation)) {
        after["import_force_check_max_relative_deviation"] = rep.max_force_deviation;
        after["import_force_check_frame"] = rep.max_force_deviation_frame;
        if (rep.max_distance_deviation >= 0) after["import_pair_distance_max_deviation"] = rep.max_distance_deviation;
        after["import_force_check_definition"] = std::string(
            "per frame |sum over pairs of the pair forces - per-atom forces| / |per-atom forces| (2-norms "
            "over grains); LAMMPS compute pair/local mixes full-step local and half-step ghost velocities");
      }
    }
    formats::add_parameters(part, after);
    rep.grains = static_cast<std::int64_t>(N);
    rep.text_bytes = atoms.bytes() + (pairs ? pairs->bytes() : 0);
    fs::rename(part, o.output);
  } catch (...) {
    cleanup();
    throw;
  }
  return rep;
}

}  // namespace grancorr::analyze::import
