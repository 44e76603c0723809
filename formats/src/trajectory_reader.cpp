#include "grancorr/formats/trajectory_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "h5.hpp"
#include "layout.hpp"

namespace grancorr::formats {

namespace L = layout;
using h5::Handle;

namespace {
struct Dset {
  Handle h;
  std::string path;
  std::uint64_t rows = 0;
  [[nodiscard]] bool valid() const { return h.valid(); }
};
}  // namespace

struct TrajectoryReader::Impl {
  h5::Ctx ctx;
  std::string path;
  Handle file;
  std::int64_t n = 0;
  std::int64_t frames = 0;
  double Lx = 0, Ly = 0;
  std::vector<double> diameter, mass, offsets;
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  Parameters parameters;
  Dset position, velocity, force, angular_velocity;
  Dset c_pair, c_normal, c_fn, c_ft, c_vn, c_vt;
  std::vector<std::int64_t> c_offset;  // [frames + 1]
  std::int64_t total_contacts = 0;

  Dset open_opt(const std::string& p) {
    Dset d;
    if (!h5::exists(file, p)) return d;
    d.h = h5::open_dataset(ctx, file, p);
    d.path = p;
    return d;
  }
  Dset open_req(const std::string& p) {
    Dset d;
    d.h = h5::open_dataset(ctx, file, p);
    d.path = p;
    return d;
  }
  // Checks rank and trailing dimensions (0 in `trailing` means "any"), returns rows.
  std::uint64_t expect_shape(Dset& d, const std::vector<std::uint64_t>& trailing) {
    const auto s = h5::shape(ctx, d.h, d.path);
    if (s.size() != trailing.size() + 1) {
      ctx.fail(d.path, "rank " + std::to_string(s.size()) + ", expected " + std::to_string(trailing.size() + 1));
    }
    for (std::size_t i = 0; i < trailing.size(); ++i) {
      if (s[i + 1] != trailing[i]) {
        ctx.fail(d.path, "dimension " + std::to_string(i + 1) + " is " + std::to_string(s[i + 1]) + ", expected " +
                             std::to_string(trailing[i]));
      }
    }
    d.rows = s[0];
    return s[0];
  }
  // frame >= 0: the rows are those of one frame (contacts tables), for the message of a bad chunk.
  std::vector<double> read_doubles(const Dset& d, std::uint64_t first, std::uint64_t rows, std::uint64_t per_row,
                                   std::int64_t frame = -1) {
    std::vector<double> v(rows * per_row);
    h5::read_rows(ctx, d.h, d.path, H5T_NATIVE_DOUBLE, v.data(), first, rows, frame);
    return v;
  }
  void check_finite(const std::vector<double>& v, const std::string& p, std::int64_t frame,
                    std::size_t per_item) const {
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (!std::isfinite(v[k])) {
        ctx.fail(p, "non-finite value (" + std::to_string(v[k]) + ") at frame " + std::to_string(frame) + ", item " +
                        std::to_string(k / per_item));
      }
    }
  }
  void check_frame(std::int64_t t) const {
    if (t < 0 || t >= frames) {
      ctx.fail(L::position,
               "frame " + std::to_string(t) + " out of range (the file has " + std::to_string(frames) + " frames)");
    }
  }
  std::vector<double> per_grain(const Dset& d, const char* what, std::int64_t t, std::size_t comps) {
    if (!d.valid()) ctx.fail(what, "absent from this file");
    check_frame(t);
    auto v = read_doubles(d, static_cast<std::uint64_t>(t), 1, static_cast<std::uint64_t>(n) * comps);
    check_finite(v, d.path, t, comps);
    return v;
  }
  void validate();
};

void TrajectoryReader::Impl::validate() {
  // /h5md and its version
  {
    Handle g = h5::open_group(ctx, file, "/h5md");
    const auto v = h5::read_attr_ints(ctx, g, "/h5md", "version");
    if (v.size() != 2 || v[0] != 1 || v[1] < 1) {
      std::string got;
      for (auto x : v) got += (got.empty() ? "" : ".") + std::to_string(x);
      ctx.fail("/h5md", "H5MD version " + got + ", expected 1.1");
    }
  }
  h5::open_group(ctx, file, L::grains);
  position = open_req(std::string(L::position) + "/value");
  {
    const auto s = h5::shape(ctx, position.h, position.path);
    if (s.size() != 3 || s[2] != 2) ctx.fail(position.path, "expected shape [T][N][2] (dimension 2)");
    if (s[1] < 1) ctx.fail(position.path, "no grains");
    n = static_cast<std::int64_t>(s[1]);
    position.rows = s[0];
  }
  const auto N = static_cast<std::uint64_t>(n);
  for (auto [p, out] : {std::pair{L::diameter, &diameter}, std::pair{L::mass, &mass}}) {
    Dset d = open_req(p);
    const auto s = h5::shape(ctx, d.h, p);
    if (s.size() != 1 || s[0] != N) ctx.fail(p, "expected shape [" + std::to_string(N) + "] (one value per grain)");
    *out = read_doubles(d, 0, N, 1);
    for (std::size_t i = 0; i < out->size(); ++i) {
      if (!std::isfinite((*out)[i]) || (*out)[i] <= 0.0)
        ctx.fail(p, "grain " + std::to_string(i) + ": not a positive finite value");
    }
  }
  // Box: dimension 2, edges [T][2][2] with rows (Lx, 0) and (Δ, Ly).
  {
    Handle b = h5::open_group(ctx, file, L::box);
    const auto dim = h5::read_attr(ctx, b, L::box, "dimension");
    const auto* di = std::get_if<std::int64_t>(&dim);
    if (!di || *di != 2) ctx.fail(L::box, "attribute 'dimension' must be 2");
  }
  Dset edges = open_req(std::string(L::edges) + "/value");
  const auto T_edges = expect_shape(edges, {2, 2});
  if (T_edges == 0) ctx.fail(edges.path, "no frames");
  const auto e = read_doubles(edges, 0, T_edges, 4);
  Lx = e[0];
  Ly = e[3];
  if (!(Lx > 0) || !(Ly > 0) || !std::isfinite(Lx) || !std::isfinite(Ly) || e[1] != 0.0) {
    ctx.fail(edges.path, "frame 0: rows must be (Lx, 0) and (offset, Ly) with Lx, Ly > 0");
  }
  for (std::uint64_t t = 0; t < T_edges; ++t) {
    if (e[4 * t] != Lx || e[4 * t + 3] != Ly || e[4 * t + 1] != 0.0) {
      ctx.fail(edges.path, "frame " + std::to_string(t) + ": the box changes size (only the offset may change)");
    }
  }
  // Lees–Edwards offset: its own element when present, else the edges' second row.
  Dset off = open_opt(std::string(L::le_offset) + "/value");
  std::uint64_t T_off = T_edges;
  if (off.valid()) {
    T_off = expect_shape(off, {});
    offsets = read_doubles(off, 0, T_off, 1);
  } else {
    offsets.resize(T_edges);
    for (std::uint64_t t = 0; t < T_edges; ++t) offsets[t] = e[4 * t + 2];
  }
  // step and time
  Dset step = open_req(std::string(L::position) + "/step");
  Dset time = open_req(std::string(L::position) + "/time");
  const auto T_step = expect_shape(step, {});
  const auto T_time = expect_shape(time, {});
  steps.resize(T_step);
  h5::read_rows(ctx, step.h, step.path, H5T_NATIVE_INT64, steps.data(), 0, T_step);
  times = read_doubles(time, 0, T_time, 1);
  // A writer killed between flushes may leave trailing frames whose step was never written (fill
  // value): they are not part of the file. A step that does not increase elsewhere is an error.
  std::uint64_t T = std::min({position.rows, T_edges, T_off, T_step, T_time});
  std::uint64_t valid_steps = T;
  for (std::uint64_t t = 1; t < T; ++t) {
    if (steps[t] <= steps[t - 1]) {
      valid_steps = t;
      break;
    }
  }
  if (valid_steps < T) {
    for (std::uint64_t t = valid_steps; t < T; ++t) {
      if (steps[t] != -1) {
        ctx.fail(step.path, "steps not strictly increasing at frame " + std::to_string(valid_steps) + " (" +
                                std::to_string(steps[valid_steps - 1]) + " then " + std::to_string(steps[valid_steps]) +
                                ")");
      }
    }
    T = valid_steps;
  }
  if (T > 0 && steps[0] < 0) T = 0;
  // Optional per-grain elements
  auto opt_element = [&](Dset& d, const char* group, const std::vector<std::uint64_t>& trailing) {
    d = open_opt(std::string(group) + "/value");
    if (d.valid()) T = std::min(T, expect_shape(d, trailing));
  };
  opt_element(velocity, L::velocity, {N, 2});
  opt_element(force, L::force, {N, 2});
  opt_element(angular_velocity, L::angular_velocity, {N});
  // Contacts
  if (h5::exists(file, L::contacts)) {
    const std::string c = L::contacts;
    Dset o = open_req(c + "/offset");
    const auto rows = expect_shape(o, {});
    if (rows < 1) ctx.fail(o.path, "empty (needs frames + 1 entries starting at 0)");
    c_offset.resize(rows);
    h5::read_rows(ctx, o.h, o.path, H5T_NATIVE_INT64, c_offset.data(), 0, rows);
    T = std::min<std::uint64_t>(T, rows - 1);
    c_pair = open_req(c + "/pair");
    const auto K = expect_shape(c_pair, {2});
    {
      Handle t(H5Dget_type(c_pair.h));
      if (H5Tget_class(t) != H5T_INTEGER) ctx.fail(c_pair.path, "grain indices must be integers");
    }
    c_normal = open_req(c + "/normal");
    c_fn = open_req(c + "/force_normal");
    c_ft = open_opt(c + "/force_tangential");
    c_vn = open_opt(c + "/velocity_normal_pre");
    c_vt = open_opt(c + "/velocity_tangential_pre");
    if (c_vn.valid() != c_vt.valid())
      ctx.fail(c + "/velocity_tangential_pre", "present without its normal partner, or vice versa");
    // Columns are appended one after another, so a file being written (or killed) may hold more
    // rows in one than in another: the contacts usable are those present in every column, and a
    // frame that owns rows beyond them is not complete.
    std::uint64_t K_all = K;
    auto column = [&](Dset& d, const std::vector<std::uint64_t>& trailing) {
      if (d.valid()) K_all = std::min(K_all, expect_shape(d, trailing));
    };
    column(c_normal, {2});
    column(c_fn, {});
    column(c_ft, {});
    column(c_vn, {});
    column(c_vt, {});
    if (c_offset[0] != 0) ctx.fail(o.path, "must start at 0");
    for (std::uint64_t t = 0; t < T; ++t) {
      if (c_offset[t + 1] < c_offset[t]) ctx.fail(o.path, "decreases at frame " + std::to_string(t));
      if (static_cast<std::uint64_t>(c_offset[t + 1]) > K_all) {
        // Rows of a frame that was never completed (killed writer): the frame is not part of the file.
        T = t;
        break;
      }
    }
    c_offset.resize(T + 1);
    total_contacts = c_offset[T];
  }
  // Observables (optional) limit the complete frames too.
  if (h5::exists(file, L::observables)) {
    Dset st = open_opt(std::string(L::observables) + "/stress/value");
    if (st.valid()) T = std::min(T, expect_shape(st, {2, 2}));
  }
  frames = static_cast<std::int64_t>(T);
  steps.resize(T);
  times.resize(T);
  offsets.resize(T);
  for (std::uint64_t t = 0; t < T; ++t) {
    if (!std::isfinite(times[t])) ctx.fail(time.path, "non-finite time at frame " + std::to_string(t));
    if (!(offsets[t] >= 0.0) || !(offsets[t] <= Lx)) {
      ctx.fail(off.valid() ? off.path : edges.path,
               "frame " + std::to_string(t) + ": offset " + std::to_string(offsets[t]) + " outside [0, Lx)");
    }
  }
  if (c_offset.size() > T + 1) c_offset.resize(T + 1);
  // Parameters (optional group: a user's own file may not have one)
  if (h5::exists(file, L::parameters)) {
    Handle g = h5::open_group(ctx, file, L::parameters);
    for (const auto& name : h5::attr_names(g)) parameters[name] = h5::read_attr(ctx, g, L::parameters, name);
  }
}

TrajectoryReader::TrajectoryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  auto& m = *impl_;
  m.ctx.file = path;
  m.path = path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) m.ctx.fail("", "no such file");
  if (std::filesystem::is_directory(path, ec)) m.ctx.fail("", "is a directory, not a trajectory file");
  const htri_t is = H5Fis_hdf5(path.c_str());
  if (is == 0) m.ctx.fail("", "not an HDF5 file");
  if (is < 0) m.ctx.fail("", "cannot read the file: " + h5::last_error());
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    // A file being written (or whose SWMR writer was killed) opens only as an SWMR reader.
    H5Eclear2(H5E_DEFAULT);
    id = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
  }
  m.file = Handle(m.ctx.check(id, "", "cannot open (truncated or corrupted HDF5 file?)"));
  m.validate();
}

TrajectoryReader::~TrajectoryReader() = default;
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;

const std::string& TrajectoryReader::path() const noexcept { return impl_->path; }
std::int64_t TrajectoryReader::grains() const noexcept { return impl_->n; }
std::int64_t TrajectoryReader::frames() const noexcept { return impl_->frames; }
double TrajectoryReader::Lx() const noexcept { return impl_->Lx; }
double TrajectoryReader::Ly() const noexcept { return impl_->Ly; }
const std::vector<double>& TrajectoryReader::diameter() const noexcept { return impl_->diameter; }
const std::vector<double>& TrajectoryReader::mass() const noexcept { return impl_->mass; }
const Parameters& TrajectoryReader::parameters() const noexcept { return impl_->parameters; }
const std::vector<std::int64_t>& TrajectoryReader::steps() const noexcept { return impl_->steps; }
const std::vector<double>& TrajectoryReader::times() const noexcept { return impl_->times; }
std::int64_t TrajectoryReader::total_contacts() const noexcept { return impl_->total_contacts; }

bool TrajectoryReader::has(Element e) const noexcept {
  const auto& m = *impl_;
  switch (e) {
    case Element::velocity:
      return m.velocity.valid();
    case Element::force:
      return m.force.valid();
    case Element::angular_velocity:
      return m.angular_velocity.valid();
    case Element::contacts:
      return m.c_pair.valid();
    case Element::contact_velocities:
      return m.c_vn.valid();
    case Element::observables:
      return has_observable("temperature") || has_observable("stress");
  }
  return false;
}

bool TrajectoryReader::frictional() const noexcept { return impl_->angular_velocity.valid() || impl_->c_ft.valid(); }

std::optional<double> TrajectoryReader::parameter(const std::string& name) const {
  const auto it = impl_->parameters.find(name);
  if (it == impl_->parameters.end()) return std::nullopt;
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  impl_->ctx.fail(std::string(L::parameters) + "@" + name, "expected a number");
}

double TrajectoryReader::require_parameter(const std::string& name) const {
  const auto v = parameter(name);
  if (!v) impl_->ctx.fail(std::string(L::parameters) + "@" + name, "missing run parameter (needed by this analysis)");
  if (!std::isfinite(*v)) impl_->ctx.fail(std::string(L::parameters) + "@" + name, "not finite");
  return *v;
}

std::string TrajectoryReader::author() const {
  const auto& m = *impl_;
  if (!h5::exists(m.file, "/h5md/author")) return "";
  Handle g = h5::open_group(m.ctx, m.file, "/h5md/author");
  if (!h5::has_attr(g, "name")) return "";
  const auto v = h5::read_attr(m.ctx, g, "/h5md/author", "name");
  const auto* s = std::get_if<std::string>(&v);
  return s ? *s : "";
}

std::string TrajectoryReader::creator() const {
  const auto& m = *impl_;
  if (!h5::exists(m.file, "/h5md/creator")) return "";
  Handle g = h5::open_group(m.ctx, m.file, "/h5md/creator");
  std::string out;
  for (const char* a : {"name", "version"}) {
    if (!h5::has_attr(g, a)) continue;
    const auto v = h5::read_attr(m.ctx, g, "/h5md/creator", a);
    if (const auto* s = std::get_if<std::string>(&v)) out += (out.empty() ? "" : " ") + *s;
  }
  return out;
}

double TrajectoryReader::offset(std::int64_t frame) const {
  impl_->check_frame(frame);
  return impl_->offsets[static_cast<std::size_t>(frame)];
}

LeesEdwardsBox TrajectoryReader::box(std::int64_t frame) const {
  // An offset of exactly Lx (allowed on reading: another writer's rounding) means 0.
  double d = offset(frame);
  if (d >= impl_->Lx) d = 0.0;
  return {impl_->Lx, impl_->Ly, d};
}

std::vector<double> TrajectoryReader::position(std::int64_t frame) const {
  return impl_->per_grain(impl_->position, L::position, frame, 2);
}
std::vector<double> TrajectoryReader::velocity(std::int64_t frame) const {
  return impl_->per_grain(impl_->velocity, L::velocity, frame, 2);
}
std::vector<double> TrajectoryReader::force(std::int64_t frame) const {
  return impl_->per_grain(impl_->force, L::force, frame, 2);
}
std::vector<double> TrajectoryReader::angular_velocity(std::int64_t frame) const {
  return impl_->per_grain(impl_->angular_velocity, L::angular_velocity, frame, 1);
}

std::vector<double> TrajectoryReader::positions(std::int64_t first, std::int64_t count) const {
  auto& m = *impl_;
  if (count < 0 || first < 0 || first + count > m.frames) {
    m.ctx.fail(m.position.path, "frames " + std::to_string(first) + ":" + std::to_string(first + count) +
                                    " outside the file's " + std::to_string(m.frames));
  }
  auto v = m.read_doubles(m.position, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count),
                          2 * static_cast<std::uint64_t>(m.n));
  m.check_finite(v, m.position.path, first, 2 * static_cast<std::size_t>(m.n));
  return v;
}

std::int64_t TrajectoryReader::contact_count(std::int64_t frame) const {
  const auto& m = *impl_;
  if (!m.c_pair.valid()) m.ctx.fail(L::contacts, "absent from this file");
  m.check_frame(frame);
  const auto t = static_cast<std::size_t>(frame);
  return m.c_offset[t + 1] - m.c_offset[t];
}

FrameContacts TrajectoryReader::contacts(std::int64_t frame, bool with_velocities) const {
  auto& m = *impl_;
  const std::int64_t K = contact_count(frame);
  const auto first = static_cast<std::uint64_t>(m.c_offset[static_cast<std::size_t>(frame)]);
  const auto k = static_cast<std::uint64_t>(K);
  FrameContacts c;
  c.pair.resize(2 * k);
  h5::read_rows(m.ctx, m.c_pair.h, m.c_pair.path, H5T_NATIVE_INT32, c.pair.data(), first, k, frame);
  for (std::uint64_t r = 0; r < k; ++r) {
    const auto i = c.pair[2 * r], j = c.pair[2 * r + 1];
    if (i < 0 || j < 0 || i >= m.n || j >= m.n || i == j) {
      m.ctx.fail(m.c_pair.path, "frame " + std::to_string(frame) + ", contact " + std::to_string(r) + ": grain pair (" +
                                    std::to_string(i) + ", " + std::to_string(j) + ") invalid for " +
                                    std::to_string(m.n) + " grains");
    }
  }
  c.normal = m.read_doubles(m.c_normal, first, k, 2, frame);
  m.check_finite(c.normal, m.c_normal.path, frame, 2);
  c.force_normal = m.read_doubles(m.c_fn, first, k, 1, frame);
  m.check_finite(c.force_normal, m.c_fn.path, frame, 1);
  for (std::uint64_t r = 0; r < k; ++r) {
    if (c.force_normal[r] < 0.0) {
      m.ctx.fail(m.c_fn.path,
                 "frame " + std::to_string(frame) + ", contact " + std::to_string(r) + ": negative normal force");
    }
  }
  if (m.c_ft.valid()) {
    c.force_tangential = m.read_doubles(m.c_ft, first, k, 1, frame);
    m.check_finite(c.force_tangential, m.c_ft.path, frame, 1);
  }
  if (with_velocities) {
    if (!m.c_vn.valid()) m.ctx.fail(std::string(L::contacts) + "/velocity_normal_pre", "absent from this file");
    c.velocity_normal_pre = m.read_doubles(m.c_vn, first, k, 1, frame);
    m.check_finite(c.velocity_normal_pre, m.c_vn.path, frame, 1);
    c.velocity_tangential_pre = m.read_doubles(m.c_vt, first, k, 1, frame);
    m.check_finite(c.velocity_tangential_pre, m.c_vt.path, frame, 1);
  }
  return c;
}

bool TrajectoryReader::has_observable(const std::string& name) const {
  return h5::exists(impl_->file, std::string(L::observables) + "/" + name + "/value");
}

std::vector<double> TrajectoryReader::observable(const std::string& name, std::int64_t first,
                                                 std::int64_t count) const {
  auto& m = *impl_;
  const std::string p = std::string(L::observables) + "/" + name + "/value";
  Dset d = m.open_req(p);
  const auto s = h5::shape(m.ctx, d.h, p);
  if (s.size() != 1) m.ctx.fail(p, "expected a scalar series [T]");
  if (first < 0 || count < 0 || first + count > m.frames || static_cast<std::uint64_t>(first + count) > s[0]) {
    m.ctx.fail(p, "frames " + std::to_string(first) + ":" + std::to_string(first + count) + " outside the file's " +
                      std::to_string(m.frames));
  }
  auto v = m.read_doubles(d, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count), 1);
  m.check_finite(v, p, first, 1);
  return v;
}

std::vector<double> TrajectoryReader::stress(std::int64_t first, std::int64_t count) const {
  auto& m = *impl_;
  const std::string p = std::string(L::observables) + "/stress/value";
  Dset d = m.open_req(p);
  if (first < 0 || count < 0 || first + count > m.frames) {
    m.ctx.fail(p, "frames " + std::to_string(first) + ":" + std::to_string(first + count) + " outside the file's " +
                      std::to_string(m.frames));
  }
  auto v = m.read_doubles(d, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count), 4);
  m.check_finite(v, p, first, 4);
  return v;
}

std::vector<ElementInfo> TrajectoryReader::elements() const {
  struct Visit {
    std::vector<ElementInfo> out;
    const h5::Ctx* ctx;
  } visit{{}, &impl_->ctx};
  H5Ovisit2(
      impl_->file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t obj, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        auto* v = static_cast<Visit*>(data);
        if (info->type != H5O_TYPE_DATASET) return 0;
        Handle d(H5Dopen2(obj, name, H5P_DEFAULT));
        if (!d.valid()) return 0;
        ElementInfo e;
        e.path = std::string("/") + name;
        e.shape = h5::shape(*v->ctx, d, e.path);
        e.type = h5::type_name(d);
        e.storage_bytes = H5Dget_storage_size(d);
        v->out.push_back(std::move(e));
        return 0;
      },
      &visit, H5O_INFO_BASIC);
  return visit.out;
}

}  // namespace grancorr::formats
