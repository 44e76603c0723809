#include "grancorr/sim/checkpoint.hpp"

#include "detect/cell_list.hpp"
#include "test_kill.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace grancorr::sim {

namespace {
// 02: the run's recording options were added (a 01 checkpoint is refused as not a checkpoint).
constexpr char magic[8] = {'G', 'R', 'C', 'K', 'P', 'T', '0', '3'};  // 03: contacting_fraction

struct Out {
  std::ofstream f;
  template <class T>
  void pod(const T& v) {
    f.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
};

struct In {
  std::ifstream f;
  std::string path;
  void check() {
    if (!f) throw std::runtime_error(path + ": truncated or unreadable checkpoint");
  }
  template <class T>
  T pod() {
    T v{};
    f.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > (1ull << 36)) throw std::runtime_error(path + ": corrupt checkpoint (array size)");
    std::vector<T> v(n);
    f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    check();
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > (1ull << 30)) throw std::runtime_error(path + ": corrupt checkpoint (string size)");
    std::string s(n, '\0');
    f.read(s.data(), static_cast<std::streamsize>(n));
    check();
    return s;
  }
};
}  // namespace

void write_checkpoint(const std::string& path, const Simulation& sim, const RunProgress& progress) {
  const std::string tmp = path + ".tmp";
  {
    Out o{std::ofstream(tmp, std::ios::binary | std::ios::trunc)};
    if (!o.f) throw std::runtime_error(tmp + ": cannot write checkpoint");
    o.f.write(magic, sizeof magic);
    o.str(scene_to_toml(sim.scene()));
    const Grains& g = sim.grains();
    for (const auto* v : {&g.x, &g.y, &g.cx, &g.cy, &g.omega, &g.radius, &g.px, &g.py}) o.vec(*v);
    o.pod(sim.box().Lx);
    o.pod(sim.box().Ly);
    o.pod(sim.box().offset);
    const NeighbourList& nl = sim.neighbours();
    o.vec(nl.pairs.i);
    o.vec(nl.pairs.j);
    o.vec(nl.warm_n);
    o.vec(nl.warm_t);
    o.pod(nl.skin);
    o.pod(nl.built_skin);
    o.pod(nl.strain_since_build);
    o.pod(nl.builds);
    o.pod(sim.step_count());
    o.pod(sim.capped_total());
    o.pod(sim.capped_steps_since_record());
    o.pod(progress.frames_recorded);
    o.vec(progress.temperature);
    o.vec(progress.pressure);
    o.vec(progress.shear_stress);
    o.vec(progress.coordination);
    o.vec(progress.contacting_fraction);
    o.pod(progress.iterations_sum);
    o.pod(progress.iterations_max);
    o.pod(progress.max_overlap);
    o.str(progress.output_part);
    o.pod(static_cast<std::uint64_t>(progress.recording.size()));
    for (const auto& [option, value] : progress.recording) {
      o.str(option);
      o.str(value);
    }
    o.f.write(magic, sizeof magic);  // trailer: a complete file ends with the magic again
    o.f.flush();
    if (!o.f) {
      // E.g. a full disk: the previous checkpoint stays; no half-written temporary is left.
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error(tmp + ": cannot write checkpoint (disk full?)");
    }
  }
  test_kill_point("checkpoint", sim.step_count());
  std::filesystem::rename(tmp, path);
}

Simulation read_checkpoint(const std::string& path, RunProgress& progress) {
  In in{std::ifstream(path, std::ios::binary), path};
  if (!in.f) throw std::runtime_error(path + ": cannot open checkpoint");
  char m[8];
  in.f.read(m, sizeof m);
  in.check();
  if (!std::equal(m, m + 8, magic)) {
    // An older build's checkpoint (GRCKPT01/02) says so, rather than "not a checkpoint": the user
    // then knows to finish the run with that build or to start it again.
    if (std::equal(m, m + 6, magic))
      throw std::runtime_error(
          fmt::format("{}: checkpoint format {} of an older grancorr; this build reads {} "
                      "(finish the run with the build that began it, or start it again)",
                      path, std::string(m, 8), std::string(magic, 8)));
    throw std::runtime_error(path + ": not a grancorr checkpoint");
  }
  const std::string scene_text = in.str();
  Scene scene = scene_from_toml(scene_text);
  // Written before [solver] method existed, i.e. by the pgs solver: a resumed run keeps it.
  if (scene_text.find("\nmethod = ") == std::string::npos) scene.solver.method = SolverMethod::pgs;
  Grains g;
  const auto x = in.vec<double>(), y = in.vec<double>(), cx = in.vec<double>(), cy = in.vec<double>(),
             om = in.vec<double>(), r = in.vec<double>(), px = in.vec<double>(), py = in.vec<double>();
  std::vector<double> d(r.size());
  for (std::size_t a = 0; a < r.size(); ++a) d[a] = 2.0 * r[a];  // exact: the masses come out identical
  g.resize_from_diameters(d);
  g.x = x;
  g.y = y;
  g.cx = cx;
  g.cy = cy;
  g.omega = om;
  g.px = px;
  g.py = py;
  formats::LeesEdwardsBox box;
  box.Lx = in.pod<double>();
  box.Ly = in.pod<double>();
  box.offset = in.pod<double>();
  Simulation sim(scene, std::move(g), box);
  NeighbourList& nl = sim.neighbours();
  nl.pairs.i = in.vec<std::int32_t>();
  nl.pairs.j = in.vec<std::int32_t>();
  nl.warm_n = in.vec<double>();
  nl.warm_t = in.vec<double>();
  nl.skin = in.pod<double>();
  nl.built_skin = in.pod<double>();
  nl.strain_since_build = in.pod<double>();
  nl.builds = in.pod<std::int64_t>();
  const auto step = in.pod<std::int64_t>();
  const auto capped = in.pod<std::int64_t>();
  const auto capped_since_record = in.pod<std::int64_t>();
  sim.restore_counters(step, capped, capped_since_record);
  progress.frames_recorded = in.pod<std::int64_t>();
  progress.temperature = in.vec<double>();
  progress.pressure = in.vec<double>();
  progress.shear_stress = in.vec<double>();
  progress.coordination = in.vec<double>();
  progress.contacting_fraction = in.vec<double>();
  progress.iterations_sum = in.pod<std::int64_t>();
  progress.iterations_max = in.pod<std::int64_t>();
  progress.max_overlap = in.pod<double>();
  progress.output_part = in.str();
  const auto n_recording = in.pod<std::uint64_t>();
  if (n_recording > 64) throw std::runtime_error(path + ": corrupt checkpoint (recording options)");
  progress.recording.clear();
  for (std::uint64_t k = 0; k < n_recording; ++k) {
    std::string option = in.str();
    progress.recording.emplace_back(std::move(option), in.str());
  }
  in.f.read(m, sizeof m);
  in.check();
  if (!std::equal(m, m + 8, magic)) throw std::runtime_error(path + ": incomplete checkpoint");
  if (nl.pairs.i.size() != nl.pairs.j.size() || nl.warm_n.size() != nl.pairs.i.size() ||
      nl.warm_t.size() != nl.pairs.i.size() || x.size() != r.size())
    throw std::runtime_error(path + ": inconsistent checkpoint");
  return sim;
}

}  // namespace grancorr::sim
